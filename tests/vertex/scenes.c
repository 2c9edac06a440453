/*
 * tests/vertex/scenes.c - the integer scenes shared by the host and rv32 vertex tests
 * (scenes.h).
 */
#include "tests/vertex/scenes.h"

#include <stdio.h>

#include "firmware/fixed/fxmath.h"

static int32_t pos[VS_NVERT][3];
static int16_t nrm[VS_NVERT][3];
static uint16_t idx[VS_NTRI * 3];
static uint16_t idx_rev[VS_NTRI * 3];

static void
build(void)
{
    static int built;
    int n = 0;

    if (built) {
        return;
    }
    for (int j = 0; j <= VS_SEG / 2; j++) {
        q2_30_t sv, cv;

        fx_sincos((angle_t)((uint32_t)j * (0x80000000u / (VS_SEG / 2))), &sv, &cv);
        for (int i = 0; i <= VS_SEG; i++) {
            q2_30_t su, cu;
            int k = j * (VS_SEG + 1) + i;
            int32_t u[3];

            fx_sincos((angle_t)((uint32_t)i * (0xffffffffu / VS_SEG + 1)), &su, &cu);
            /* y up from the north pole (v = 0) down; around the y axis */
            u[0] = q30_mul(sv, su);
            u[1] = cv;
            u[2] = q30_mul(sv, cu);
            for (int c = 0; c < 3; c++) {
                pos[k][c] = (int32_t)(((int64_t)u[c] * VS_RADIUS) >> 30);
                nrm[k][c] = (int16_t)((u[c] + (1 << 15)) >> 16);
            }
        }
    }
    for (int j = 0; j < VS_SEG / 2; j++) {
        for (int i = 0; i < VS_SEG; i++) {
            uint16_t a = (uint16_t)(j * (VS_SEG + 1) + i), b = (uint16_t)(a + 1);
            uint16_t c = (uint16_t)(a + VS_SEG + 1), d = (uint16_t)(c + 1);

            /* counter-clockwise from outside (host-tools/tristream/shapes.c's order) */
            if (j != 0) {
                idx[n++] = a, idx[n++] = c, idx[n++] = b;
            }
            if (j != VS_SEG / 2 - 1) {
                idx[n++] = b, idx[n++] = c, idx[n++] = d;
            }
        }
    }
    for (int t = 0; t < VS_NTRI; t++) {
        idx_rev[3 * t] = idx[3 * t];
        idx_rev[3 * t + 1] = idx[3 * t + 2];
        idx_rev[3 * t + 2] = idx[3 * t + 1];
    }
    built = 1;
}

static void
mesh(struct vx_mesh *m, const uint16_t *ix)
{
    uint32_t bad;

    build();
    *m = (struct vx_mesh){.nvert = VS_NVERT, .ntri = VS_NTRI, .pos = pos, .nrm = nrm,
                          .idx = ix, .idx_bits = 16};
    (void)vx_mesh_check(m, &bad);
}

void
vs_sphere(struct vx_mesh *m)
{
    mesh(m, idx);
}

void
vs_sphere_inside_out(struct vx_mesh *m)
{
    mesh(m, idx_rev);
}

static const struct {
    const char *name;
    uint32_t yaw, pitch; /* turns, 2^32 = 360 degrees */
    int32_t dist;        /* eye distance in radii, Q16.16 */
} views[VS_VIEWS] = {
    {"front", 0, 0, 3 << 16},
    {"turned", 0x15555555u, 0x0e38e38eu, 3 << 16},    /* 30 and 20 degrees */
    {"close", 0x0b60b60bu, 0xf8e38e39u, 0x14000},     /* 16 and -10 degrees, 1.25 radii */
    {"near-cut", 0x2aaaaaabu, 0x05b05b06u, 0x10800},  /* 1.03 radii: the near plane cuts */
    {"inside", 0x40000000u, 0, 0},                    /* the eye at the centre */
};

const char *
vs_view(int k, const struct vx_mesh *m, struct vx_view *v)
{
    q2_30_t sy, cy, sp, cp;
    struct vx_modelview mv;
    /* focal 120 / tan(20 degrees) = 329.7 px */
    struct vx_projection pr = {.focal = 21607948u, .width = 320, .height = 240};
    int64_t dist = ((int64_t)views[k].dist * VS_RADIUS) >> 16;

    fx_sincos(views[k].yaw, &sy, &cy);
    fx_sincos(views[k].pitch, &sp, &cp);
    /* view = Rx(pitch) Ry(yaw) p, then y flipped (y down) and the sphere moved to z = dist */
    mv.m[0][0] = cy, mv.m[0][1] = 0, mv.m[0][2] = sy;
    mv.m[1][0] = -q30_mul(sp, sy), mv.m[1][1] = -cp, mv.m[1][2] = q30_mul(sp, cy);
    mv.m[2][0] = -q30_mul(cp, sy), mv.m[2][1] = sp, mv.m[2][2] = q30_mul(cp, cy);
    /* z forward: the sphere's +z faces the eye, so flip z too (a rotation about x by pi) */
    for (int j = 0; j < 3; j++) {
        mv.m[2][j] = -mv.m[2][j];
    }
    mv.t[0] = mv.t[1] = 0;
    mv.t[2] = (int32_t)dist;
    pr.far = (int32_t)dist + VS_RADIUS + VS_RADIUS / 50;
    pr.near = dist > VS_RADIUS ? (int32_t)(dist - VS_RADIUS - VS_RADIUS / 50) : VS_RADIUS / 1000;
    if (pr.near < pr.far / 10000) {
        pr.near = pr.far / 10000;
    }
    if (views[k].dist < 0x10c00) {
        pr.near = VS_RADIUS / 64; /* 1.03 radii: the near plane cuts the visible cap */
    }
    return vx_view_prepare(v, m, &mv, &pr) == 0 ? views[k].name : NULL;
}

static uint32_t
fnv(uint32_t h, uint32_t v, int bytes)
{
    for (int i = 0; i < bytes; i++) {
        h = (h ^ ((v >> (8 * i)) & 0xffu)) * 16777619u;
    }
    return h;
}

uint32_t
vs_record_hash(uint32_t h, const struct msg_tri *t)
{
    h = fnv(h, t->format, 1);
    h = fnv(h, t->material, 2);
    for (int k = 0; k < 3; k++) {
        h = fnv(h, (uint16_t)t->v[k].x, 2);
        h = fnv(h, (uint16_t)t->v[k].y, 2);
        h = fnv(h, t->v[k].z, 4);
        for (int i = 0; i < 3; i++) {
            h = fnv(h, (uint16_t)t->v[k].n[i], 2);
        }
    }
    return h;
}

static int
hash_emit(void *ctx, const struct msg_tri *t)
{
    uint32_t *h = ctx;

    *h = vs_record_hash(*h, t);
    return 0;
}

int
vs_print_crcs(struct vx_vert *slots)
{
    struct vx_mesh m;
    struct vx_cache c;
    int failed = 0;

    for (int k = 0; k < VS_VIEWS; k++) {
        struct vx_view v;
        struct vx_stats st;
        const char *name;
        uint32_t h = 2166136261u;

        /* from inside, the faces turned round are the front ones */
        if (k == VS_VIEWS - 1) {
            vs_sphere_inside_out(&m);
        } else {
            vs_sphere(&m);
        }
        name = vs_view(k, &m, &v);

        if (name == NULL || vx_cache_init(&c, slots, VS_SLOTS) != 0 ||
            vx_draw(&m, &v, &c, hash_emit, &h, &st) != 0) {
            printf("crc view%d failed\n", k);
            failed++;
            continue;
        }
        printf("crc %s %08x emitted %u culled %u clipped %u outside %u\n", name, (unsigned)h,
               (unsigned)st.emitted, (unsigned)st.culled, (unsigned)st.clipped,
               (unsigned)st.outside);
    }
    return failed;
}
