/*
 * firmware/shade/light_cache.c - the gouraud method's table of lit vertex colours
 * (light_cache.h): its key, its state check and its fill.
 */
#include "firmware/shade/light_cache.h"

#include "firmware/shade/tri_job.h"

#define LIGHT_CACHE_SIZE (1u << LIGHT_CACHE_BITS)

/* k1 carries the generation in its top half: light_cache_clear() moves to the next one, so the
 * entries of an older one never match (the whole table is wiped only when the 16-bit
 * generation wraps; 0 is never current, and zeroed entries are empty). */
struct entry {
    uint32_t k0, k1; /* n[0] | n[1] << 16, n[2] | generation << 16 (each as uint16) */
    uint8_t rgb[4];
};

/* What the colours were computed under: everything shade_eval_unit reads. */
struct state {
    const struct shade_material *m;
    enum shade_brdf brdf;
    struct shade_material_params p;
    struct shade_light lt;
};

static struct {
    struct state st;
    uint32_t gen; /* current generation << 16 */
    struct entry e[LIGHT_CACHE_SIZE];
} cache = {.gen = 1u << 16};

void
light_cache_clear(void)
{
    cache.gen += 1u << 16;
    if (cache.gen == 0) {
        for (uint32_t i = 0; i < LIGHT_CACHE_SIZE; i++) {
            cache.e[i].k1 = 0;
        }
        cache.gen = 1u << 16;
    }
}

/* The material's parameters and the light, field by field (no struct padding compared). */
static int
same_state(const struct state *s, const struct shade_env *env)
{
    const struct shade_material_params *p = &env->m->p;
    uint32_t diff = (uint32_t)(s->m != env->m) | (uint32_t)(s->brdf != env->brdf) |
                    (uint32_t)(s->p.rgb[0] ^ p->rgb[0]) | (uint32_t)(s->p.rgb[1] ^ p->rgb[1]) |
                    (uint32_t)(s->p.rgb[2] ^ p->rgb[2]) | (uint32_t)(s->p.ka ^ p->ka) |
                    (uint32_t)(s->p.kd ^ p->kd) | (uint32_t)(s->p.ks ^ p->ks) |
                    (uint32_t)(s->p.n ^ p->n);

    for (int c = 0; c < 3; c++) {
        diff |= (uint32_t)(s->lt.l[c] ^ env->lt->l[c]) | (uint32_t)(s->lt.h[c] ^ env->lt->h[c]);
    }
    return diff == 0;
}

static __attribute__((noinline)) void
restart(const struct shade_env *env)
{
    cache.st.m = env->m;
    cache.st.brdf = env->brdf;
    cache.st.p = env->m->p;
    cache.st.lt = *env->lt;
    light_cache_clear();
}

/* The uncached path: tri_unit_normals' normalization, then the model, as colours_draw had it. */
static __attribute__((noinline)) void
light(struct shade_env *env, const q1_14_t n16[3], uint8_t rgb[4])
{
    int32_t n[3] = {n16[0], n16[1], n16[2]};
    int32_t nu[3];
    q8_16_t lit[3];

    if (fx_normalize3(n, nu) != 0) {
        nu[0] = 0;
        nu[1] = 0;
        nu[2] = -Q30_ONE; /* a zero normal faces the viewer */
    }
    (void)shade_eval_unit(env, nu, lit);
    tri_to_u8(lit, rgb);
}

void
light_cache_rgb3(struct shade_env *env, const struct shade_vertex v[3], uint8_t rgb[3][3])
{
    if (!same_state(&cache.st, env)) {
        restart(env);
    }
    for (int k = 0; k < 3; k++) {
        const q1_14_t *n = v[k].n;
        uint32_t k0 = (uint32_t)(uint16_t)n[0] | (uint32_t)(uint16_t)n[1] << 16;
        uint32_t k1 = (uint32_t)(uint16_t)n[2] | cache.gen;
        /* multiplicative hash of the 48 key bits, top bits */
        uint32_t h = k0 * 0x9e3779b1u ^ k1 * 0x85ebca6bu;
        struct entry *e;

        h = (h ^ (h >> 15)) * 0x2c1b3c6du;
        e = &cache.e[h >> (32 - LIGHT_CACHE_BITS)];
        if (e->k0 != k0 || e->k1 != k1) {
            light(env, n, e->rgb);
            e->k0 = k0;
            e->k1 = k1;
        }
        rgb[k][0] = e->rgb[0];
        rgb[k][1] = e->rgb[1];
        rgb[k][2] = e->rgb[2];
    }
}
