/*
 * firmware/setup/derive.h: the arithmetic that turns an oriented triangle (vertices, D > 0, the
 * bbox origin) into the rasterizer's edge functions and attribute planes, i.e. into the words of
 * a TRI command (hal/rast_cmd.h). Static inline, compiled into two places that must agree bit for
 * bit: the software setup (firmware/setup/setup.c) and the setup unit of the rasterizer model
 * (model/rast_setup.c, the TRI_V command of interface 1.2: model/README.md "The setup unit" states
 * it as the FPGA's contract). Integer only.
 *
 * D ~= d32 * 2^(k - 32) with d32 = D normalized to [2^31, 2^32) and
 * recip ~= 2^63 / d32 (recip32: one 32-bit divu and a Newton step), so
 *     N * 2^(4 + F) / D ~= (N * recip) >> (k + 27 - F)
 * for a result with F fraction bits (4: the subpixels per pixel). The relative error of recip is
 * below 2^-29: under 1 LSB for any gradient that fits int32 except extreme slivers, whose
 * output is clamped anyway (tests/raster/test_coverage.c bounds the colour error at 1 level).
 */
#ifndef FIRMWARE_SETUP_DERIVE_H
#define FIRMWARE_SETUP_DERIVE_H

#include <stdint.h>

#include "firmware/fixed/q.h"
#include "firmware/setup/setup.h"
#include "hal/rast_cmd.h"

#define RAST_Z_HALF (1u << (RAST_Z_FRAC - 1)) /* half an LSB of Q24.7: truncation rounds */

/* floor(m * u / 2^32) for signed m, unsigned u: one mulhsu on rv32 */
static inline int32_t
mulhsu32(int32_t m, uint32_t u)
{
#if defined(__riscv) && __riscv_xlen == 32
    int32_t h;

    /* GCC does not find mulhsu in the C below (it builds the whole 64-bit product) */
    __asm__("mulhsu %0, %1, %2" : "=r"(h) : "r"(m), "r"(u));
    return h;
#else
    return (int32_t)(((int64_t)m * (int64_t)(uint64_t)u) >> 32);
#endif
}

/* (n * recip + round) >> sh, modulo 2^32, for any int64 n (96-bit intermediate). */
static inline int32_t
mul_recip_wide(int64_t n, uint32_t recip, unsigned sh)
{
    int neg = n < 0;
    uint64_t m = neg ? 0 - (uint64_t)n : (uint64_t)n;
    uint64_t lo = (uint64_t)(uint32_t)m * recip;
    uint64_t hi = (m >> 32) * recip;
    uint64_t s = lo + ((uint64_t)1 << (sh - 1));
    uint64_t h = hi + (s >> 32) + (s < lo ? (uint64_t)1 << 32 : 0);
    uint32_t r;

    if (sh >= 32) {
        r = (uint32_t)(h >> (sh - 32));
    } else {
        r = (uint32_t)(h << (32 - sh)) + (uint32_t)((uint32_t)s >> sh);
    }
    return (int32_t)(neg ? 0u - r : r);
}

/*
 * ~(2^63 - 1) / d32 for d32 in [2^31, 2^32), without a 64-bit division: a 16-bit estimate by
 * one 32-bit divu (relative error < 2^-15, always from above), then one Newton step
 * r += r (2^63 - d32 r) / 2^63, which squares the error (< 2^-29 with the truncations).
 */
static __attribute__((unused)) uint32_t
recip32(uint32_t d32)
{
    uint64_t r = (uint64_t)(0xffffffffu / (d32 >> 16)) << 15;
    int64_t e = (int64_t)(((uint64_t)1 << 63) - (uint64_t)d32 * r); /* <= 0, |e| < 2^49 */
    int64_t step = ((int64_t)r * (int32_t)(e >> 18)) >> 45;

    r = (uint64_t)((int64_t)r + step);
    return r > 0xffffffffu ? 0xffffffffu : (uint32_t)r;
}

/*
 * One gradient n * 2^(4 + F) / D = (n * recip) >> sh. Sets *wrapped when the result does not
 * fit int32 (a sliver), or might not (a wide numerator): the caller then computes the start
 * value from the exact numerators.
 */
static inline int32_t
grad(int64_t n, uint32_t recip, unsigned sh, int *wrapped)
{
#ifndef SETUP_WIDE_ONLY
    /*
     * 32-bit fast paths, bit-identical to the 64-bit floor below (tests/raster/setup32.sh
     * compares the commands of both builds on 20000 triangles, H3 range limits included).
     * mulhsu(m, recip) = floor(m * recip / 2^32) exactly (signed m, unsigned recip), so:
     *   sh >= 32: floor(floor(n recip / 2^32) / 2^(sh-32)) = floor(n recip / 2^sh), and
     *             |result| < 2^31 * 2^32 / 2^32: it fits int32, as the 64-bit path finds too;
     *   sh < 32:  with s = 32 - sh and n * 2^s still an int32 (n >> (31 - s) is 0 or -1),
     *             mulhsu(n 2^s, recip) = floor(n recip 2^s / 2^32) = floor(n recip / 2^sh),
     *             again within int32. Otherwise (a numerator too wide) the 64-bit path runs.
     */
    if (n == (int32_t)n) {
        int32_t n32 = (int32_t)n;

        if (sh >= 32) {
            return mulhsu32(n32, recip) >> (sh - 32);
        }
        if ((uint32_t)((n32 >> (sh - 1)) + 1) <= 1u) {
            return mulhsu32((int32_t)((uint32_t)n32 << (32 - sh)), recip);
        }
    }
#endif
    if (n == (int32_t)n) {
        int64_t g = ((int64_t)(int32_t)n * (int64_t)recip) >> sh; /* floor: <= 1 LSB low */

        *wrapped |= g != (int32_t)g;
        return (int32_t)g;
    }
    *wrapped = 1;
    return mul_recip_wide(n, recip, sh);
}

/* Sets edge e from (x0, y0) to (x1, y1) at the centre (cx, cy); returns its TL flag bit. */
static inline __attribute__((always_inline)) uint32_t
edge(struct setup_tri *t, int e, int32_t x0, int32_t y0, int32_t x1, int32_t y1, int32_t cx,
     int32_t cy, int small)
{
    int32_t dx = x1 - x0, dy = y1 - y0;
    int tl = dy < 0 || (dy == 0 && dx > 0);

    t->a[e] = -16 * dy;
    t->b[e] = 16 * dx;
    t->c[e] = small ? (int64_t)(dx * (cy - y0) - dy * (cx - x0))
                    : (int64_t)dx * (cy - y0) - (int64_t)dy * (cx - x0);
    t->bias[e] = tl - 1;
    return (uint32_t)tl << (8 + e);
}

/*
 * The edges (A, B, C at the centre of the bbox origin, top-left bits and biases) and the
 * reciprocal of D of t, from its oriented vertices t->v (D = t->d > 0) and t->bx0, t->by0.
 * small: every coordinate difference below 2^15 subpixels (setup.c's SMALL_EXTENT, with the
 * bbox origin inside the vertices' extent): C in int32, the same values as the int64 path.
 */
static inline __attribute__((always_inline)) void
setup_derive_edges(struct setup_tri *t, int small)
{
    const struct setup_vertex *p0 = t->v[0], *p1 = t->v[1], *p2 = t->v[2];
    int32_t cx = 16 * t->bx0 + 8, cy = 16 * t->by0 + 8;
    uint32_t hi = (uint32_t)((uint64_t)t->d >> 32), lo = (uint32_t)t->d;
    uint32_t k, d32;

    /* Edge k from v_k to v_(k+1): E = dx (py - y_k) - dy (px - x_k) at centres (px, py). */
    t->tl = edge(t, 0, p0->x, p0->y, p1->x, p1->y, cx, cy, small) |
            edge(t, 1, p1->x, p1->y, p2->x, p2->y, cx, cy, small) |
            edge(t, 2, p2->x, p2->y, p0->x, p0->y, cx, cy, small);
    /* One reciprocal of D (see the top of the file). */
    if (hi != 0) {
        k = 64u - (uint32_t)__builtin_clz(hi);
        d32 = hi << (64u - k) | lo >> (k - 32u);
    } else {
        k = 32u - (uint32_t)__builtin_clz(lo);
        d32 = lo << (32u - k);
    }
    t->recip = recip32(d32);
    t->rshift = k + 27;
}

/* What every plane of a triangle shares: vertex differences and the first centre's offset. */
struct geom {
    int32_t a0x, a0y;          /* v0 */
    int32_t dx1, dy1, dx2, dy2; /* v1 - v0, v2 - v0 */
    int32_t ox, oy;            /* centre of (bx0, by0) - v0, subpixels */
    uint32_t recip;
    unsigned rshift;
};

static inline void
geom_of(const struct setup_tri *t, struct geom *g)
{
    const struct setup_vertex *const *v = t->v;

    g->dx1 = v[1]->x - v[0]->x;
    g->dy1 = v[1]->y - v[0]->y;
    g->dx2 = v[2]->x - v[0]->x;
    g->dy2 = v[2]->y - v[0]->y;
    g->ox = 16 * t->bx0 + 8 - v[0]->x;
    g->oy = 16 * t->by0 + 8 - v[0]->y;
    g->recip = t->recip;
    g->rshift = t->rshift;
}

/*
 * The low 32 bits of (dx ox + dy oy + 8) >> 4 (the 64-bit sum) from the 32-bit halves of the
 * products (mul, mulh) and the carries: the same bits as the int64 expression, which GCC builds
 * from four multiplies per product on rv32.
 */
static inline uint32_t
start_shr4(int32_t dx, int32_t ox, int32_t dy, int32_t oy)
{
    uint32_t l1 = (uint32_t)dx * (uint32_t)ox, l2 = (uint32_t)dy * (uint32_t)oy;
    uint32_t lo = l1 + l2, lo8 = lo + 8;
    uint32_t hi = (uint32_t)q_mulh(dx, ox) + (uint32_t)q_mulh(dy, oy) + (lo < l1) + (lo8 < lo);

    return lo8 >> 4 | hi << 28;
}

/*
 * The plane through a0, a1, a2 at the vertices with F fraction bits added, at the centre of
 * (bx0, by0). narrow (PLANE_NARROW): the numerators fit int32: |a| < 2^8 (colours, < 2^25), or
 * |a| < 2^16 and every vertex difference |d| < 2^14 (Q9.6 colours on a piece: < 2^31).
 * PLANE_MULH: the start value by start_shr4() (the Q9.6 path only: the same bits; plain
 * Gouraud keeps its code, the baseline of the bench).
 */
#define PLANE_NARROW 1
#ifndef SETUP_WIDE_ONLY
#define PLANE_MULH 2
#else
#define PLANE_MULH 0 /* the reference build: the int64 start value */
#endif
static inline __attribute__((always_inline)) void
plane(const struct geom *g, int32_t a0, int32_t a1, int32_t a2, unsigned frac, int narrow,
      struct setup_plane *p)
{
    int32_t da1 = a1 - a0, da2 = a2 - a0;
    unsigned sh = g->rshift - frac;
    int64_t nx = (narrow & PLANE_NARROW) ? (int64_t)(da1 * g->dy2 - da2 * g->dy1)
                                         : (int64_t)da1 * g->dy2 - (int64_t)da2 * g->dy1;
    int64_t ny = (narrow & PLANE_NARROW) ? (int64_t)(da2 * g->dx1 - da1 * g->dx2)
                                         : (int64_t)da2 * g->dx1 - (int64_t)da1 * g->dx2;
    int wrapped = 0;

    p->dx = grad(nx, g->recip, sh, &wrapped);
    p->dy = grad(ny, g->recip, sh, &wrapped);
    /*
     * The start value: from the gradients when they fit (their rounding, <= 1 LSB, grows by
     * the distance from v0: <= 2^12 LSB = 0.06 level of Q8.16 at 4096 px), else from the exact
     * numerators: a sliver's gradient may wrap int32, and only the exact offset keeps the start
     * right modulo 2^32.
     */
    if (!wrapped && (narrow & PLANE_MULH)) {
        p->at0 = (int32_t)((uint32_t)a0 * (1u << frac) + start_shr4(p->dx, g->ox, p->dy, g->oy));
    } else if (!wrapped) {
        p->at0 = (int32_t)((uint32_t)a0 * (1u << frac) +
                           (uint32_t)(((int64_t)p->dx * g->ox + (int64_t)p->dy * g->oy + 8) >> 4));
    } else {
        p->at0 = (int32_t)((uint32_t)a0 * (1u << frac) +
                           (uint32_t)mul_recip_wide(nx * g->ox + ny * g->oy, g->recip, sh + 4));
    }
}

/*
 * The depth plane as the device gets it (Q24.7, half an LSB added so its truncation rounds).
 * setup_triangle() keeps it in t->z for setup_emit_pixels_tri(), the TRI writer computes it
 * again: one function, so TRI and z-tested PIXELS of a triangle carry bit-identical depths.
 */
static inline __attribute__((always_inline)) void
zplane(const struct setup_tri *t, const struct geom *g, struct setup_plane *z)
{
    const struct setup_vertex *const *v = t->v;

    plane(g, (int32_t)(v[0]->z & RAST_Z_MAX), (int32_t)(v[1]->z & RAST_Z_MAX),
          (int32_t)(v[2]->z & RAST_Z_MAX), RAST_Z_FRAC, 0, z);
    z->at0 = (int32_t)((uint32_t)z->at0 + RAST_Z_HALF);
}

/*
 * The depth plane of a TRI (without the half LSB, which setup_tri_words() adds): zero when
 * t->zflags is 0 (the device ignores depth). mulh: PLANE_MULH or 0, the same bits either way.
 */
static inline __attribute__((always_inline)) void
setup_tri_zplane(const struct setup_tri *t, const struct geom *g, int mulh, struct setup_plane *z)
{
    const struct setup_vertex *const *v = t->v;

    if (t->zflags != 0) {
        /* recomputed rather than read from t->z (cheaper in the TRI writer, measured) */
        plane(g, (int32_t)(v[0]->z & RAST_Z_MAX), (int32_t)(v[1]->z & RAST_Z_MAX),
              (int32_t)(v[2]->z & RAST_Z_MAX), RAST_Z_FRAC, mulh, z);
    } else {
        *z = (struct setup_plane){0, 0, 0};
    }
}

/* The four planes of a Gouraud TRI: t's 8-bit vertex colours (Q8.16) and depth (Q24.7). */
static inline __attribute__((always_inline)) void
setup_gouraud_planes(const struct setup_tri *t, const struct geom *g,
                     struct setup_plane pl[RAST_ATTRS])
{
    const struct setup_vertex *v0 = t->v[0], *v1 = t->v[1], *v2 = t->v[2];

    plane(g, v0->r, v1->r, v2->r, RAST_COLOR_FRAC, PLANE_NARROW, &pl[RAST_ATTR_R]);
    plane(g, v0->g, v1->g, v2->g, RAST_COLOR_FRAC, PLANE_NARROW, &pl[RAST_ATTR_G]);
    plane(g, v0->b, v1->b, v2->b, RAST_COLOR_FRAC, PLANE_NARROW, &pl[RAST_ATTR_B]);
    setup_tri_zplane(t, g, 0, &pl[RAST_ATTR_Z]);
}

/* The RAST_TRI_WORDS words of the TRI of t with planes pl, at w. */
static inline __attribute__((always_inline)) void
setup_tri_words(uint32_t *w, const struct setup_tri *t, const struct setup_plane pl[RAST_ATTRS])
{
    const struct setup_vertex *v0 = t->v[0], *v1 = t->v[1], *v2 = t->v[2];

    w[0] = RAST_CMD_HDR(RAST_OP_TRI, RAST_TRI_WORDS);
    w[RAST_TRI_BBOX_X] = RAST_PACK16(t->bx0, t->bx1);
    w[RAST_TRI_BBOX_Y] = RAST_PACK16(t->by0, t->by1);
    w[RAST_TRI_FLAGS] = t->mode | t->zflags | t->tl;
    for (int k = 0; k < 3; k++) {
        uint32_t *e = &w[RAST_TRI_EDGE + 4 * k];

        e[0] = (uint32_t)t->a[k];
        e[1] = (uint32_t)t->b[k];
        e[2] = (uint32_t)(uint64_t)t->c[k];
        e[3] = (uint32_t)((uint64_t)t->c[k] >> 32);
    }
    w[RAST_TRI_VERT + 0] = RAST_PACK16(v0->x, v0->y);
    w[RAST_TRI_VERT + 1] = RAST_PACK16(v1->x, v1->y);
    w[RAST_TRI_VERT + 2] = RAST_PACK16(v2->x, v2->y);
    /* Colours Q8.16 and depth Q24.7, with half an LSB added so the device's truncation rounds. */
    for (int a = 0; a < RAST_ATTRS; a++) {
        uint32_t half = a == RAST_ATTR_Z ? RAST_Z_HALF : 1u << (RAST_COLOR_FRAC - 1);

        w[RAST_TRI_ATTR + 3 * a] = (uint32_t)pl[a].at0 + half;
        w[RAST_TRI_ATTR + 3 * a + 1] = (uint32_t)pl[a].dx;
        w[RAST_TRI_ATTR + 3 * a + 2] = (uint32_t)pl[a].dy;
    }
}

#endif /* FIRMWARE_SETUP_DERIVE_H */
