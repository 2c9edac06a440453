/*
 * firmware/setup/setup.c: triangle setup (edge functions, top-left rule, bbox, one reciprocal
 * of twice the area, plane gradients) and the TRI/PIXELS writers. See setup.h for the formats.
 *
 * Overflow budget (vertices Q12.4 in int16, so coordinate differences < 2^16 subpixels; the
 * _Static_asserts under COORD_SPAN and SMALL_EXTENT below check it against hal/rast_cmd.h):
 *   D, edge constants   |d|x|d| < 2^33: int64 (int32 when the extent is < 2^15 subpixels)
 *   A = -16 dy, B = 16 dx             < 2^21: int32
 *   colour numerators  255 * 2^16 * 2  < 2^25: int32;  general/z numerators < 2^42: int64
 * No 64-bit division in setup_triangle/setup_emit_tri (setup_span_begin does six, once per
 * triangle, to seed its exact per-row stepping: 32-bit ones when the numerators fit).
 * D ~= d32 * 2^(k - 32) with d32 = D normalized to [2^31, 2^32) and
 * recip ~= 2^63 / d32 (recip32: one 32-bit divu and a Newton step), so
 *     N * 2^(4 + F) / D ~= (N * recip) >> (k + 27 - F)
 * for a result with F fraction bits (4: the subpixels per pixel). The relative error of recip is
 * below 2^-29: under 1 LSB for any gradient that fits int32 except extreme slivers, whose
 * output is clamped anyway (tests/raster/test_coverage.c bounds the colour error at 1 level).
 */
#include "firmware/setup/setup.h"

#include <errno.h>
#include <stddef.h>

#include "firmware/fixed/q.h"
#include "hal/rast.h"

#define RAST_Z_HALF (1u << (RAST_Z_FRAC - 1)) /* half an LSB of Q24.7: truncation rounds */

/*
 * The limits setup works within, derived from the rasterizer's contract (hal/rast_cmd.h), and the
 * overflow budget above proven at compile time (llvmpipe's MAX_FIXED_LENGTH32 pattern).
 *
 * COORD_SPAN: the largest difference of two vertex coordinates, subpixels. Range check of a
 * vertex: (uint32_t)(x - RAST_VERTEX_MIN) <= COORD_SPAN, six of them as one compare of their OR,
 * which is exact because COORD_SPAN + 1 is a power of two.
 */
#define COORD_SPAN ((uint32_t)(RAST_VERTEX_MAX - RAST_VERTEX_MIN))
_Static_assert((COORD_SPAN & (COORD_SPAN + 1u)) == 0, "the OR'd range check needs 2^k - 1");
/* The bbox of any accepted triangle, (v + 7) >> 4 .. ((v - 8) >> 4) + 1 pixels, is in the band. */
_Static_assert((RAST_VERTEX_MIN >> RAST_VERTEX_FRAC) >= -RAST_GUARD_PX &&
                   (RAST_VERTEX_MAX >> RAST_VERTEX_FRAC) + 1 <= RAST_GUARD_PX,
               "setup's bbox coordinates stay inside the guard band");
/* A = -16 dy, B = 16 dx: within the band for every difference of accepted vertices. */
_Static_assert(((int64_t)COORD_SPAN << RAST_VERTEX_FRAC) <= RAST_GUARD_AB,
               "edge slopes stay inside the guard band");
/* C = dx (cy - y0) - dy (cx - x0), the bbox origin's centre inside the vertices' extent. */
_Static_assert(2 * (int64_t)COORD_SPAN * COORD_SPAN < RAST_GUARD_C,
               "edge constants stay inside the guard band");
/*
 * SMALL_EXTENT: below this extent (subpixels) in x and in y, D and the edge constants, each a
 * difference of two products of coordinate differences, fit int32: half of int32's bits for each
 * factor, less the sign (MAX_FIXED_LENGTH32). 2^15 subpixels = 2048 px: every triangle of a
 * normal screen.
 */
#define SMALL_EXTENT (1 << (32 / 2 - 1))
_Static_assert(2 * (int64_t)(SMALL_EXTENT - 1) * (SMALL_EXTENT - 1) <= INT32_MAX,
               "D and C of a small triangle fit int32");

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
static int32_t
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
static uint32_t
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

static inline __attribute__((always_inline)) int
triangle(struct setup_tri *t, const struct setup_vertex v[3], const struct setup_cfg *cfg)
{
    const struct setup_vertex *p0 = &v[0], *p1 = &v[1], *p2 = &v[2];
    int32_t xs[3], ys[3];
    int64_t d;
    int32_t xmin, xmax, ymin, ymax;
    uint32_t k, d32;
    int small;

    if (cfg->mode > RAST_MODE_SIERP || (cfg->zflags & ~(RAST_DRAW_ZTEST | RAST_DRAW_ZWRITE))) {
        return -EINVAL;
    }
    /* every coordinate in [RAST_VERTEX_MIN, RAST_VERTEX_MAX]: one compare (see COORD_SPAN) */
    if (((uint32_t)(v[0].x - RAST_VERTEX_MIN) | (uint32_t)(v[0].y - RAST_VERTEX_MIN) |
         (uint32_t)(v[1].x - RAST_VERTEX_MIN) | (uint32_t)(v[1].y - RAST_VERTEX_MIN) |
         (uint32_t)(v[2].x - RAST_VERTEX_MIN) | (uint32_t)(v[2].y - RAST_VERTEX_MIN)) > COORD_SPAN) {
        return -ERANGE;
    }
    /* Pixel i is a candidate iff its centre 16 i + 8 lies in [min, max]. */
    xmin = v[0].x < v[1].x ? v[0].x : v[1].x;
    xmin = v[2].x < xmin ? v[2].x : xmin;
    xmax = v[0].x > v[1].x ? v[0].x : v[1].x;
    xmax = v[2].x > xmax ? v[2].x : xmax;
    ymin = v[0].y < v[1].y ? v[0].y : v[1].y;
    ymin = v[2].y < ymin ? v[2].y : ymin;
    ymax = v[0].y > v[1].y ? v[0].y : v[1].y;
    ymax = v[2].y > ymax ? v[2].y : ymax;
    /* D and the edge constants (from a bbox origin inside the extent) fit int32: SMALL_EXTENT */
    small = xmax - xmin < SMALL_EXTENT && ymax - ymin < SMALL_EXTENT;
    if (small) {
        d = (p1->x - p0->x) * (p2->y - p0->y) - (p2->x - p0->x) * (p1->y - p0->y);
    } else {
        d = (int64_t)(p1->x - p0->x) * (p2->y - p0->y) - (int64_t)(p2->x - p0->x) * (p1->y - p0->y);
    }
    if (d == 0 || (d > 0 && cfg->cull == SETUP_CULL_BACK)) {
        return SETUP_CULLED;
    }
    t->swapped = d < 0;
    if (d < 0) {
        const struct setup_vertex *tmp = p1;

        p1 = p2;
        p2 = tmp;
        d = -d;
    }
    t->v[0] = p0;
    t->v[1] = p1;
    t->v[2] = p2;
    t->d = d;
    xs[0] = p0->x, xs[1] = p1->x, xs[2] = p2->x;
    ys[0] = p0->y, ys[1] = p1->y, ys[2] = p2->y;
    xmin = (xmin + 7) >> 4;
    xmax = ((xmax - 8) >> 4) + 1;
    ymin = (ymin + 7) >> 4;
    ymax = ((ymax - 8) >> 4) + 1;
    t->bx0 = (int16_t)(xmin > cfg->scissor.x0 ? xmin : cfg->scissor.x0);
    t->bx1 = (int16_t)(xmax < cfg->scissor.x1 ? xmax : cfg->scissor.x1);
    t->by0 = (int16_t)(ymin > cfg->scissor.y0 ? ymin : cfg->scissor.y0);
    t->by1 = (int16_t)(ymax < cfg->scissor.y1 ? ymax : cfg->scissor.y1);
    t->mode = cfg->mode;
    t->zflags = cfg->zflags;
    if (t->bx0 >= t->bx1 || t->by0 >= t->by1) {
        /* Nothing visible: a harmless empty triangle (its bbox origin may be far outside). */
        for (int e = 0; e < 3; e++) {
            t->a[e] = t->b[e] = t->bias[e] = 0;
            t->c[e] = 0;
        }
        t->tl = 0;
        t->recip = 0x80000000u;
        t->rshift = 32;
        return 0;
    }

    /* Edge k from v_k to v_(k+1): E = dx (py - y_k) - dy (px - x_k) at centres (px, py). */
    {
        int32_t cx = 16 * t->bx0 + 8, cy = 16 * t->by0 + 8;

        t->tl = edge(t, 0, xs[0], ys[0], xs[1], ys[1], cx, cy, small) |
                edge(t, 1, xs[1], ys[1], xs[2], ys[2], cx, cy, small) |
                edge(t, 2, xs[2], ys[2], xs[0], ys[0], cx, cy, small);
    }

    /* One reciprocal of d (see the top of the file). */
    {
        uint32_t hi = (uint32_t)((uint64_t)d >> 32), lo = (uint32_t)d;

        if (hi != 0) {
            k = 64u - (uint32_t)__builtin_clz(hi);
            d32 = hi << (64u - k) | lo >> (k - 32u);
        } else {
            k = 32u - (uint32_t)__builtin_clz(lo);
            d32 = lo << (32u - k);
        }
    }
    t->recip = recip32(d32);
    t->rshift = k + 27;
    return 0;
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

void
setup_plane(const struct setup_tri *t, int32_t a0, int32_t a1, int32_t a2, struct setup_plane *p)
{
    struct geom g;

    geom_of(t, &g);
    plane(&g, a0, a1, a2, 16, 0, p);
}

void
setup_planes3_orig(const struct setup_tri *t, const int32_t a0[3], const int32_t a1[3],
                   const int32_t a2[3], struct setup_plane p[3])
{
    const int32_t *b1 = t->swapped ? a2 : a1, *b2 = t->swapped ? a1 : a2;
    struct geom g;

    geom_of(t, &g);
    for (int c = 0; c < 3; c++) {
        plane(&g, a0[c], b1[c], b2[c], 16, 0, &p[c]);
    }
}

void
setup_plane_orig(const struct setup_tri *t, const int32_t a_orig[3], struct setup_plane *p)
{
    if (t->swapped) {
        setup_plane(t, a_orig[0], a_orig[2], a_orig[1], p);
    } else {
        setup_plane(t, a_orig[0], a_orig[1], a_orig[2], p);
    }
}

/*
 * floor(n / den) and the remainder in [0, den), den > 0. A numerator that fits int32 (every
 * edge of a triangle under ~2^11 px, and every step) takes one 32-bit div and rem instead of
 * the 64-bit library division (~100 instructions each on rv32); same quotient and remainder.
 */
static inline void
floor_div(int64_t n, int32_t den, int64_t *q, int32_t *r)
{
#ifndef SETUP_WIDE_ONLY
    if (n == (int32_t)n) {
        int32_t qq = (int32_t)n / den, rr = (int32_t)n % den;

        if (rr < 0) {
            rr += den;
            qq--;
        }
        *q = qq;
        *r = rr;
        return;
    }
#endif
    {
        int64_t qq = n / den, rr = n % den;

        if (rr < 0) {
            rr += den;
            qq--;
        }
        *q = qq;
        *r = (int32_t)rr;
    }
}

/* t's coverage test of pixel (x, y): its edge functions, top-left bias. */
static bool
setup_covers(const struct setup_tri *t, int x, int y)
{
    for (int k = 0; k < 3; k++) {
        if (t->c[k] + (int64_t)t->a[k] * (x - t->bx0) + (int64_t)t->b[k] * (y - t->by0) +
                t->bias[k] < 0) {
            return false;
        }
    }
    return true;
}

bool
setup_clip_run(const struct setup_tri *t, int y, int *x, int *w)
{
    int x0 = *x;
    int x1 = *x + *w;

    if (y < t->by0 || y >= t->by1) {
        return false;
    }
    while (x0 < x1 && !setup_covers(t, x0, y)) {
        x0++;
    }
    while (x1 > x0 && !setup_covers(t, x1 - 1, y)) {
        x1--;
    }
    *x = x0;
    *w = x1 - x0;
    return *w > 0;
}

void
setup_span_begin(struct setup_span_iter *it, const struct setup_tri *t)
{
    int32_t h = t->by1 - t->by0;
    int32_t j0 = 0, j1 = h; /* rows relative to by0 */
    int64_t q;
    int32_t r;

    it->bx0 = t->bx0;
    it->w = t->bx1 - t->bx0;
    /* Horizontal edges (a = 0, b != 0: e + b j >= 0) limit the rows. */
    for (int k = 0; k < 3 && h > 0; k++) {
        int64_t e = t->c[k] + t->bias[k]; /* biased value at the centre of (bx0, by0) */
        int32_t b = t->b[k];

        if (t->a[k] != 0) {
            continue;
        }
        if (b > 0) {
            /* rows j >= ceil(-e / b) */
            floor_div(b - 1 - e, b, &q, &r);
            j0 = q > j0 ? (q < h ? (int32_t)q : h) : j0;
        } else if (b < 0) {
            /* rows j <= floor(e / -b) */
            floor_div(e, -b, &q, &r);
            j1 = q + 1 < j1 ? (q + 1 > 0 ? (int32_t)(q + 1) : 0) : j1;
        } else if (e < 0) {
            j1 = 0; /* degenerate: nothing (setup culls zero area) */
        }
    }
    it->y = t->by0 + j0;
    it->y1 = t->by0 + (j1 > j0 ? j1 : j0);
    for (int k = 0; k < 3; k++) {
        int32_t a = t->a[k], b = t->b[k];
        int64_t e = t->c[k] + t->bias[k]; /* biased, first row */
        int64_t sq;

        if (j0 != 0) {
            e += (int64_t)b * j0;
        }

        it->edge[k].upper = a < 0;
        if (a > 0) {
            /* covered for i >= ceil(-e / a) = floor((a - 1 - e) / a); stepping e by b */
            it->edge[k].den = a;
            floor_div(a - 1 - e, a, &q, &it->edge[k].r);
            floor_div(-(int64_t)b, a, &sq, &it->edge[k].sr);
        } else if (a < 0) {
            /* covered for i <= floor(e / -a) */
            it->edge[k].den = -a;
            floor_div(e, -a, &q, &it->edge[k].r);
            floor_div(b, -a, &sq, &it->edge[k].sr);
        } else {
            /* applied to the rows above: a lower bound of 0 that never moves */
            it->edge[k].den = 1;
            it->edge[k].r = it->edge[k].sr = 0;
            q = sq = 0;
        }
        it->edge[k].q = (int32_t)q;
        it->edge[k].sq = (int32_t)sq;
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

static inline __attribute__((always_inline)) int
emit_tri(struct rast_dev *dev, const struct setup_tri *t, const int16_t (*q6)[3])
{
    const struct setup_vertex *v0 = t->v[0], *v1 = t->v[1], *v2 = t->v[2];
    struct setup_plane pl[RAST_ATTRS];
    struct geom g;
    uint32_t *w;
    int err;
    int zmulh = q6 != NULL ? PLANE_MULH : 0; /* constant in each caller */

    /* All planes first, into locals: stores into the ring could alias t and the vertices. */
    geom_of(t, &g);
    if (q6 == NULL) {
        plane(&g, v0->r, v1->r, v2->r, RAST_COLOR_FRAC, PLANE_NARROW, &pl[RAST_ATTR_R]);
        plane(&g, v0->g, v1->g, v2->g, RAST_COLOR_FRAC, PLANE_NARROW, &pl[RAST_ATTR_G]);
        plane(&g, v0->b, v1->b, v2->b, RAST_COLOR_FRAC, PLANE_NARROW, &pl[RAST_ATTR_B]);
    } else {
        /* caller's order: undo the facing swap; 6 of the 16 fraction bits are the input's */
        const int16_t *c1 = q6[t->swapped ? 2 : 1], *c2 = q6[t->swapped ? 1 : 2];
        /* every vertex difference within +-16383 subpixels (< 1024 px: every piece): int16
         * values (|da| < 2^16) keep the numerators in int32 (< 2^31), the same values */
        int fit = ((uint32_t)(g.dx1 + 16383) | (uint32_t)(g.dy1 + 16383) |
                   (uint32_t)(g.dx2 + 16383) | (uint32_t)(g.dy2 + 16383)) < 0x7fffu;

#ifdef SETUP_WIDE_ONLY
        fit = 0; /* the reference build: int64 numerators (setup32.sh compares the two) */
#endif

        if (fit) {
            for (int c = 0; c < 3; c++) {
                plane(&g, q6[0][c], c1[c], c2[c], RAST_COLOR_FRAC - 6, PLANE_NARROW | PLANE_MULH,
                      &pl[RAST_ATTR_R + c]);
            }
        } else {
            for (int c = 0; c < 3; c++) {
                plane(&g, q6[0][c], c1[c], c2[c], RAST_COLOR_FRAC - 6, PLANE_MULH,
                      &pl[RAST_ATTR_R + c]);
            }
        }
    }
    if (t->zflags != 0) {
        /* recomputed rather than read from t->z (cheaper here, measured): zplane() without
         * its half LSB, which the loop below adds, so the same bits */
        plane(&g, (int32_t)(v0->z & RAST_Z_MAX), (int32_t)(v1->z & RAST_Z_MAX),
              (int32_t)(v2->z & RAST_Z_MAX), RAST_Z_FRAC, zmulh, &pl[RAST_ATTR_Z]);
    } else {
        /* No z test or write: the device ignores depth, so the plane is not computed. */
        pl[RAST_ATTR_Z] = (struct setup_plane){0, 0, 0};
    }
    err = rast_reserve(dev, RAST_TRI_WORDS, &w);
    if (err < 0) {
        return err;
    }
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
    rast_commit(dev, RAST_TRI_WORDS);
    return 0;
}

/* Edge function of (x0, y0) -> (x1, y1) at the centre (cx, cy) plus its top-left bias: >= 0
 * iff the centre is on the covered side (edge() and the rasterizer's rule; int32: SMALL_EXTENT). */
static inline int32_t
edge_at(int32_t x0, int32_t y0, int32_t x1, int32_t y1, int32_t cx, int32_t cy)
{
    int32_t dx = x1 - x0, dy = y1 - y0;
    int tl = dy < 0 || (dy == 0 && dx > 0);

    return dx * (cy - y0) - dy * (cx - x0) + tl - 1;
}

/* 1 when a centre of the bbox [bx0, bx1) x [by0, by1) is covered by the triangle with D > 0.
 * Out of line: the common path of setup_draws_nothing() then needs no saved registers. */
static __attribute__((noinline)) int
covers_a_centre(int32_t x0, int32_t y0, int32_t x1, int32_t y1, int32_t x2, int32_t y2,
                int32_t bx0, int32_t by0, int32_t bx1, int32_t by1)
{
    for (int32_t cy = 16 * by0 + 8; cy < 16 * by1; cy += 16) {
        for (int32_t cx = 16 * bx0 + 8; cx < 16 * bx1; cx += 16) {
            if ((edge_at(x0, y0, x1, y1, cx, cy) | edge_at(x1, y1, x2, y2, cx, cy) |
                 edge_at(x2, y2, x0, y0, cx, cy)) >= 0) {
                return 1;
            }
        }
    }
    return 0;
}

int
setup_draws_nothing(int32_t x0, int32_t y0, int32_t x1, int32_t y1, int32_t x2, int32_t y2,
                    const struct setup_cfg *cfg)
{
    int32_t xmin, xmax, ymin, ymax, bx0, bx1, by0, by1, d;

    if (cfg->mode > RAST_MODE_SIERP || (cfg->zflags & ~(RAST_DRAW_ZTEST | RAST_DRAW_ZWRITE)) ||
        ((uint32_t)(x0 - RAST_VERTEX_MIN) | (uint32_t)(y0 - RAST_VERTEX_MIN) |
         (uint32_t)(x1 - RAST_VERTEX_MIN) | (uint32_t)(y1 - RAST_VERTEX_MIN) |
         (uint32_t)(x2 - RAST_VERTEX_MIN) | (uint32_t)(y2 - RAST_VERTEX_MIN)) > COORD_SPAN) {
        return 0; /* an error: setup_triangle() reports it */
    }
    xmin = x0 < x1 ? x0 : x1;
    xmin = x2 < xmin ? x2 : xmin;
    xmax = x0 > x1 ? x0 : x1;
    xmax = x2 > xmax ? x2 : xmax;
    ymin = y0 < y1 ? y0 : y1;
    ymin = y2 < ymin ? y2 : ymin;
    ymax = y0 > y1 ? y0 : y1;
    ymax = y2 > ymax ? y2 : ymax;
    if (xmax - xmin >= SMALL_EXTENT || ymax - ymin >= SMALL_EXTENT) {
        int64_t dw = (int64_t)(x1 - x0) * (y2 - y0) - (int64_t)(x2 - x0) * (y1 - y0);

        return dw == 0 || (dw > 0 && cfg->cull == SETUP_CULL_BACK);
    }
    /* triangle()'s facing rule and bbox (candidate centres 16 i + 8 in [min, max]) */
    d = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0);
    if (d == 0 || (d > 0 && cfg->cull == SETUP_CULL_BACK)) {
        return 1;
    }
    bx0 = (xmin + 7) >> 4;
    bx1 = ((xmax - 8) >> 4) + 1;
    by0 = (ymin + 7) >> 4;
    by1 = ((ymax - 8) >> 4) + 1;
    bx0 = bx0 > cfg->scissor.x0 ? bx0 : cfg->scissor.x0;
    bx1 = bx1 < cfg->scissor.x1 ? bx1 : cfg->scissor.x1;
    by0 = by0 > cfg->scissor.y0 ? by0 : cfg->scissor.y0;
    by1 = by1 < cfg->scissor.y1 ? by1 : cfg->scissor.y1;
    if (bx0 >= bx1 || by0 >= by1) {
        return 1;
    }
    if ((bx1 - bx0) * (by1 - by0) > SETUP_SCAN_BOX) {
        return 0;
    }
    /* triangle()'s swap: the rasterizer's edges run with D > 0 */
    return d > 0 ? !covers_a_centre(x0, y0, x1, y1, x2, y2, bx0, by0, bx1, by1)
                 : !covers_a_centre(x0, y0, x2, y2, x1, y1, bx0, by0, bx1, by1);
}

int
setup_triangle(struct setup_tri *t, const struct setup_vertex v[3], const struct setup_cfg *cfg)
{
    int err = triangle(t, v, cfg);

    t->z = (struct setup_plane){0, 0, 0};
    if (err == 0 && t->zflags != 0 && t->bx0 < t->bx1 && t->by0 < t->by1) {
        struct geom g;

        geom_of(t, &g);
        zplane(t, &g, &t->z);
    }
    return err;
}

int
setup_triangle_tri(struct setup_tri *t, const struct setup_vertex v[3], const struct setup_cfg *cfg)
{
    int err = triangle(t, v, cfg);

    t->z = (struct setup_plane){0, 0, 0};
    return err;
}

int
setup_emit_tri(struct rast_dev *dev, const struct setup_tri *t)
{
    return emit_tri(dev, t, NULL);
}

int
setup_emit_tri_q6(struct rast_dev *dev, const struct setup_tri *t, const int16_t q6[3][3])
{
    return emit_tri(dev, t, q6);
}

/* One function with setup and emission inlined: one prologue, no reloads across calls. */
int
setup_draw(struct rast_dev *dev, const struct setup_vertex v[3], const struct setup_cfg *cfg)
{
    struct setup_tri t;
    int err = triangle(&t, v, cfg);

    if (err != 0) {
        return err;
    }
    if (t.bx0 >= t.bx1 || t.by0 >= t.by1) {
        return SETUP_CULLED;
    }
    return emit_tri(dev, &t, NULL);
}

/* The general PIXELS writer (setup.h: setup_emit_pixels_tri() inlines the one-command case). */
int
setup_emit_pixels_chunks(struct rast_dev *dev, const struct setup_tri *t, int y, int x0, int n,
                         const uint8_t *rgb)
{
    uint32_t zf = t != NULL ? t->zflags : 0;
    uint32_t hdr = RAST_PIXELS_HDR_LEN(zf);
    uint32_t chunk_max = dev->ring_words / 2 - 1 - hdr;
    uint32_t zs = 0;

    if (n < 0 || y < 0 || (uint32_t)y >= dev->fb.height || x0 < 0 ||
        (uint32_t)x0 + (uint32_t)n > dev->fb.width) {
        return -EINVAL;
    }
    if (zf != 0) {
        /* the TRI's depth at (x0, y): the same wrapping plane arithmetic, so bit-identical */
        zs = (uint32_t)setup_plane_at(&t->z, x0 - t->bx0, y - t->by0);
    }
    while (n > 0) {
        uint32_t c = (uint32_t)n < chunk_max ? (uint32_t)n : chunk_max;
        uint32_t *w, *px;
        int err = rast_reserve(dev, hdr + c, &w);

        if (err < 0) {
            return err;
        }
        w[0] = RAST_CMD_HDR(RAST_OP_PIXELS, hdr + c);
        w[RAST_PIXELS_XY] = RAST_PACK16(x0, y);
        w[RAST_PIXELS_COUNT] = c | RAST_SPAN_FLAGS(zf);
        if (zf != 0) {
            w[RAST_PIXELS_ZS] = zs;
            w[RAST_PIXELS_ZDX] = (uint32_t)t->z.dx;
            zs += c * (uint32_t)t->z.dx;
        }
        px = w + hdr;
        for (uint32_t i = 0; i < c; i++, rgb += 3) {
            px[i] = setup_pixel_word(rgb[0], rgb[1], rgb[2]);
        }
        rast_commit(dev, hdr + c);
        x0 += (int)c;
        n -= (int)c;
    }
    return 0;
}

int
setup_emit_pixels(struct rast_dev *dev, int y, int x0, int n, const uint8_t *rgb)
{
    return setup_emit_pixels_tri(dev, NULL, y, x0, n, rgb);
}
