/*
 * tests/vertex/test_target.c (qemu-virt) - the vertex stage compiled for rv32imac:
 *  1. prints "crc VIEW HASH ..." for the scenes of tests/vertex/scenes.c (crc-match.sh checks
 *     them against the host build: bit-identical records);
 *  2. measures retired instructions under -icount shift=0 (timer_instret64 around the loops,
 *     the counter's own cost subtracted):
 *     - a vertex: the per-frame array's pass over the sphere (vx_cache_fill_all: transform,
 *       normal, projection, into its slot), and its parts alone;
 *     - a culled back face with its vertices transformed: one back face repeated 4096 times
 *       (3 transforms), per-frame array and direct-mapped cache;
 *     - whole draws of the sphere: per triangle and per vertex, both cache kinds;
 *     and checks the goals: <= 250 a vertex, <= 40 a culled back face.
 */
#include <stdio.h>

#include "firmware/vertex/stage.h"
#include "hal/timer.h"
#include "tests/target/check.h"
#include "tests/vertex/scenes.h"

#define BACK_TRIS 4096
#define SMALL     256

static struct vx_vert slots[VS_SLOTS];
static uint16_t back_idx[3 * BACK_TRIS];

static int
count_emit(void *ctx, const struct msg_tri *t)
{
    (void)t;
    ++*(uint32_t *)ctx;
    return 0;
}

/* instructions of one timer_instret64() pair */
static uint64_t
counter_cost(void)
{
    uint64_t a = timer_instret64();
    uint64_t b = timer_instret64();

    return b - a;
}

static uint64_t k_counter;

/* instructions of one vx_draw of m under view `view` with a cache of nslots; *st its counts */
static uint64_t
draw_cost(const struct vx_mesh *m, int view, uint32_t nslots, struct vx_stats *st)
{
    struct vx_view v;
    struct vx_cache c;
    uint32_t n = 0;
    uint64_t t0, t1;

    (void)vs_view(view, m, &v);
    (void)vx_cache_init(&c, slots, nslots);
    t0 = timer_instret64();
    (void)vx_draw(m, &v, &c, count_emit, &n, st);
    t1 = timer_instret64();
    return t1 - t0 - k_counter;
}

static void
measure_parts(const struct vx_mesh *m, const struct vx_view *v)
{
    int32_t vv[3];
    int16_t nn[3], x, y;
    uint32_t z, a, b, d;
    uint64_t t0;

    t0 = timer_instret64();
    for (uint32_t i = 0; i < m->nvert; i++) {
        vx_transform_pos(v, m->pos[i], vv);
        __asm__ volatile("" : : "r"(vv) : "memory");
    }
    a = (uint32_t)((timer_instret64() - t0) / m->nvert);
    t0 = timer_instret64();
    for (uint32_t i = 0; i < m->nvert; i++) {
        vx_transform_nrm(v, m->nrm[i], nn);
        __asm__ volatile("" : : "r"(nn) : "memory");
    }
    b = (uint32_t)((timer_instret64() - t0) / m->nvert);
    t0 = timer_instret64();
    for (uint32_t i = 0; i < m->nvert; i++) {
        (void)vx_project(v, slots[i].v, &x, &y, &z);
        __asm__ volatile("" : : "r"(x), "r"(y), "r"(z) : "memory");
    }
    d = (uint32_t)((timer_instret64() - t0) / m->nvert);
    printf("instr vertex parts (each in its own loop): position %u, normal %u, projection %u\n",
           (unsigned)a, (unsigned)b, (unsigned)d);
}

int
main(void)
{
    struct vx_mesh m, back;
    struct vx_view v;
    struct vx_cache c;
    struct vx_stats st;
    uint64_t t0, t1, cost;
    uint32_t per_vertex, per_back, bad;

    k_counter = counter_cost();
    CHECK(vs_print_crcs(slots) == 0, "every view drew");

    /* a vertex: vx_cache_fill over the whole sphere, view "turned" */
    vs_sphere(&m);
    (void)vs_view(1, &m, &v);
    (void)vx_cache_init(&c, slots, VS_SLOTS);
    t0 = timer_instret64();
    vx_cache_fill_all(&c, &m, &v);
    t1 = timer_instret64();
    per_vertex = (uint32_t)((t1 - t0 - k_counter) / m.nvert);
    printf("instr vertex: %u per vertex (transform, normal, projection, slot; %u vertices)\n",
           (unsigned)per_vertex, (unsigned)m.nvert);
    CHECK(per_vertex <= 250, "a vertex costs %u instructions (goal <= 250)", (unsigned)per_vertex);
    measure_parts(&m, &v);

    /* culled back faces: sphere vertices 1072, 1137, 1073 (the far side of the equator, facing
     * away in view "front"), 4096 times */
    for (int t = 0; t < BACK_TRIS; t++) {
        back_idx[3 * t] = 16 * (VS_SEG + 1) + 32;
        back_idx[3 * t + 1] = 17 * (VS_SEG + 1) + 32;
        back_idx[3 * t + 2] = 16 * (VS_SEG + 1) + 33;
    }
    back = m;
    back.idx = back_idx;
    back.ntri = BACK_TRIS;
    CHECK(vx_mesh_check(&back, &bad) == 0, "the back-face mesh checks");
    for (int small = 0; small < 2; small++) {
        uint32_t nslots = small ? SMALL : VS_SLOTS;

        cost = draw_cost(&back, 0, nslots, &st);
        per_back = (uint32_t)((cost - (uint64_t)st.transformed * per_vertex) / BACK_TRIS);
        CHECK(st.culled == BACK_TRIS && st.emitted == 0,
              "4096 copies of one back face: %u culled, %u transforms", (unsigned)st.culled,
              (unsigned)st.transformed);
        printf("instr culled back face (%s): %u per triangle beyond its vertices' transforms\n",
               small ? "direct-mapped, 256 slots" : "per-frame array", (unsigned)per_back);
        /* the goal is the per-frame array's, the stage's default; the direct-mapped cache's
         * three lookups cost more (README.md) */
        CHECK(small || per_back <= 40, "%s: a culled back face costs %u instructions%s",
              small ? "direct-mapped" : "per-frame array", (unsigned)per_back,
              small ? "" : " (goal <= 40)");
    }

    /* whole draws of the sphere, view "turned", both kinds of cache */
    for (int small = 0; small < 2; small++) {
        uint32_t nslots = small ? SMALL : VS_SLOTS;

        cost = draw_cost(&m, 1, nslots, &st);
        printf("instr sphere draw (%s): %u per triangle, %u per mesh vertex all in; %u "
               "transforms for %u vertices, %u triangles, %u emitted, %u culled\n",
               small ? "direct-mapped, 256 slots" : "per-frame array",
               (unsigned)(cost / st.tris), (unsigned)(cost / m.nvert),
               (unsigned)st.transformed, (unsigned)m.nvert, (unsigned)st.tris,
               (unsigned)st.emitted, (unsigned)st.culled);
        CHECK(st.emitted + st.culled == st.tris && (small || st.transformed == m.nvert),
              "the sphere draw: every triangle emitted or culled, %u transforms",
              (unsigned)st.transformed);
    }
    return check_done();
}
