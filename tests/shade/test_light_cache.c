/*
 * tests/shade/test_light_cache.c (host): the gouraud method's table of lit vertex colours
 * (firmware/shade/light_cache.h) gives the colours of the uncached path, bit for bit.
 *
 * Proves: (1) 200000 lookups of random Q1.14 normals (unit-ish, short, zero, at the int16
 * limits; a pool small enough that most lookups hit and colliding entries are replaced) return
 * what fx_normalize3 + shade_eval_unit + tri_to_u8 give, in every BRDF; (2) a change of state
 * that keeps the pointers (the light set again in place, the material prepared again with
 * another parameter in place, another BRDF) is seen: the colours are the new state's; (3) when
 * the 16-bit generation wraps (the table is wiped) no entry of an older state matches.
 */
#include <string.h>

#include "firmware/shade/light_cache.h"
#include "firmware/shade/tri_job.h"
#include "tests/target/check.h"
#include "tests/target/rng.h"

#define POOL 3000

static q1_14_t pool[POOL][3];

/* The uncached path of every other method: tri_unit_normals (a zero normal faces the viewer),
 * shade_eval_unit, tri_to_u8. */
static void
reference(struct shade_env *env, const q1_14_t n16[3], uint8_t rgb[3])
{
    struct shade_vertex v[3] = {{0}};
    struct tri_job j = {.v = v};
    q8_16_t lit[3];

    memcpy(v[0].n, n16, sizeof(v[0].n));
    tri_unit_normals(&j);
    (void)shade_eval_unit(env, j.nu[0], lit);
    tri_to_u8(lit, rgb);
}

static void
fill_pool(struct rng *r)
{
    for (int i = 0; i < POOL; i++) {
        uint32_t kind = rng_u32(r) % 8u;

        for (int c = 0; c < 3; c++) {
            int32_t v = (int32_t)(rng_u32(r) % 32769u) - 16384; /* ~unit components */

            if (kind == 5) {
                v /= 64; /* short */
            } else if (kind == 6) {
                v = (rng_u32(r) & 1) ? INT16_MAX : INT16_MIN;
            } else if (kind == 7 && i % 16 == 0) {
                v = 0;
            }
            pool[i][c] = (q1_14_t)v;
        }
    }
}

/* n lookups from the pool under env; returns how many differ from the reference. */
static int
lookups(struct rng *r, struct shade_env *env, int n)
{
    int bad = 0;

    for (int i = 0; i < n; i++) {
        const q1_14_t *nv = pool[rng_below(r, POOL)];
        uint8_t got[3], want[3];

        light_cache_check(env);
        light_cache_rgb(env, nv, got);
        reference(env, nv, want);
        bad += memcmp(got, want, 3) != 0;
    }
    return bad;
}

int
main(void)
{
    struct rng r;
    struct shade_material m;
    struct shade_material_params p = {{200, 150, 90}, Q16_C(0.1), Q16_C(0.4), Q16_C(0.5),
                                      Q16_C(40)};
    struct shade_light lt;
    const int32_t dir[3] = {-16384, -16384, -32768};
    struct shade_env env;
    int bad;

    rng_init(&r, "test_light_cache", 0x11c4c3e0);
    fill_pool(&r);
    CHECK(shade_material_prepare(&m, &p) == 0 && shade_light_set(&lt, dir) == 0, "state");
    env = (struct shade_env){&m, SHADE_BRDF_TABLE, &lt, 0, 0};
    for (int b = 0; b < SHADE_BRDF_COUNT; b++) {
        env.brdf = (enum shade_brdf)b;
        bad = lookups(&r, &env, 200000 / SHADE_BRDF_COUNT);
        CHECK(bad == 0, "BRDF %d: cached colours = uncached (%d of %d differ)", b, bad,
              200000 / SHADE_BRDF_COUNT);
    }
    env.brdf = SHADE_BRDF_TABLE;
    (void)lookups(&r, &env, 20000); /* the table full of this state's colours */
    {
        const int32_t dir2[3] = {16384, -8192, -32768};

        CHECK(shade_light_set(&lt, dir2) == 0, "the light set again, in place");
        bad = lookups(&r, &env, 20000);
        CHECK(bad == 0, "a new light is seen (%d differ)", bad);
    }
    p.ks = Q16_C(0.8);
    CHECK(shade_material_prepare(&m, &p) == 0, "the material prepared again, in place");
    bad = lookups(&r, &env, 20000);
    CHECK(bad == 0, "a new material parameter is seen (%d differ)", bad);
    p.rgb[1] = 151;
    CHECK(shade_material_prepare(&m, &p) == 0, "one colour channel changed");
    bad = lookups(&r, &env, 20000);
    CHECK(bad == 0, "a new material colour is seen (%d differ)", bad);
    {
        /* The generation wraps: the table full of one state's colours (generation G), a new
         * state (its restart moves to G + 1), then 65534 clears: the 16-bit generation, which
         * skips 0, is G again. Without the wipe at the wrap the old state's entries would
         * match. */
        (void)lookups(&r, &env, 20000);
        p.n = Q16_C(200);
        CHECK(shade_material_prepare(&m, &p) == 0, "n changed");
        (void)lookups(&r, &env, 1);
        for (int i = 0; i < 65534; i++) {
            light_cache_clear();
        }
        bad = lookups(&r, &env, 20000);
        CHECK(bad == 0, "after the generation wraps no stale colour (%d differ)", bad);
    }
    return check_done();
}
