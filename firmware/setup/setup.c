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
 * triangle, to seed its exact per-row stepping: 32-bit ones when the numerators fit). The edge
 * and plane arithmetic is firmware/setup/derive.h, shared with the rasterizer model's setup unit
 * (TRI_V): setup_draw() sends TRI_V instead of TRI when the device has one (CAPS.SETUP).
 */
#include "firmware/setup/setup.h"

#include <errno.h>
#include <stddef.h>

#include "firmware/setup/derive.h"
#include "hal/gen/rast_regs.h"
#include "hal/rast.h"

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

/*
 * The CPU's part of setup, the same with or without a setup unit: the checks, facing, culling,
 * orientation (t->v, t->d, t->swapped) and the clipped bbox (possibly empty). *small:
 * setup_derive_edges() may take its int32 path (SMALL_EXTENT).
 */
static inline __attribute__((always_inline)) int
triangle_bbox(struct setup_tri *t, const struct setup_vertex v[3], const struct setup_cfg *cfg,
              int *small)
{
    const struct setup_vertex *p0 = &v[0], *p1 = &v[1], *p2 = &v[2];
    int64_t d;
    int32_t xmin, xmax, ymin, ymax;
    int is_small;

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
    is_small = xmax - xmin < SMALL_EXTENT && ymax - ymin < SMALL_EXTENT;
    if (is_small) {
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
    *small = is_small;
    return 0;
}

/* setup_triangle()'s geometry: the bbox, then (unless it is empty) edges and reciprocal. */
static inline __attribute__((always_inline)) int
triangle(struct setup_tri *t, const struct setup_vertex v[3], const struct setup_cfg *cfg)
{
    int small;
    int err = triangle_bbox(t, v, cfg, &small);

    if (err != 0) {
        return err;
    }
    if (t->bx0 < t->bx1 && t->by0 < t->by1) {
        setup_derive_edges(t, small);
    } else {
        /* Nothing visible: a harmless empty triangle (its bbox origin may be far outside). */
        for (int e = 0; e < 3; e++) {
            t->a[e] = t->b[e] = t->bias[e] = 0;
            t->c[e] = 0;
        }
        t->tl = 0;
        t->recip = 0x80000000u;
        t->rshift = 32;
    }
    return 0;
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


static inline __attribute__((always_inline)) int
emit_tri(struct rast_dev *dev, const struct setup_tri *t, const int16_t (*q6)[3])
{
    struct setup_plane pl[RAST_ATTRS];
    struct geom g;
    uint32_t *w;
    int err;

    /* All planes first, into locals: stores into the ring could alias t and the vertices. */
    geom_of(t, &g);
    if (q6 == NULL) {
        setup_gouraud_planes(t, &g, pl);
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
        setup_tri_zplane(t, &g, PLANE_MULH, &pl[RAST_ATTR_Z]);
    }
    err = rast_reserve(dev, RAST_TRI_WORDS, &w);
    if (err < 0) {
        return err;
    }
    setup_tri_words(w, t, pl);
    rast_commit(dev, RAST_TRI_WORDS);
    return 0;
}

/* The scan's edge values fit int32 below vertex extents of SCAN_EXTENT subpixels: |E| <=
 * |dx| |cy - py| + |dy| |cx - px| + 1 with the differences below the extent and the centres
 * (one step past the bbox included) within 32 subpixels of it. Any bbox, scissored to at most
 * max_box centres, is scanned; the facing in int32 needs only 2 extent^2 < 2^31. */
#define SCAN_EXTENT ((1 << 15) - 32)
_Static_assert(2 * (int64_t)SCAN_EXTENT * (SCAN_EXTENT + 32) + 1 <= INT32_MAX,
               "the scan's edge values in int32");

/* The top-left rule's edge function of p -> q at centre (cx, cy) for a triangle with D > 0:
 * >= 0 iff covered (edge() and the rasterizer's rule). */
static inline int32_t
cover_edge(int32_t px, int32_t py, int32_t qx, int32_t qy, int32_t cx, int32_t cy)
{
    int32_t dx = qx - px, dy = qy - py;
    int tl = dy < 0 || (dy == 0 && dx > 0);

    return dx * (cy - py) - dy * (cx - px) + tl - 1;
}

/* 1 when a centre of the bbox of w x h centres from corner (bx0, by0) (subpixel centre
 * 16 i + 8) is covered, the vertices ordered with D > 0: three edge values stepped by their x
 * and y increments. Out of line: the exits before it (culled, large) then save no registers. */
static __attribute__((noinline)) int
cover_scan(const int32_t x[3], const int32_t y[3], int bx0, int by0, int w, int h)
{
    int32_t cx = 16 * bx0 + 8, cy = 16 * by0 + 8;
    int32_t e0 = cover_edge(x[0], y[0], x[1], y[1], cx, cy);
    int32_t e1 = cover_edge(x[1], y[1], x[2], y[2], cx, cy);
    int32_t e2 = cover_edge(x[2], y[2], x[0], y[0], cx, cy);
    int32_t a0 = 16 * (y[0] - y[1]), a1 = 16 * (y[1] - y[2]), a2 = 16 * (y[2] - y[0]);
    int32_t b0 = 16 * (x[1] - x[0]), b1 = 16 * (x[2] - x[1]), b2 = 16 * (x[0] - x[2]);
    int i, j;

    for (j = 0; j < h; j++) {
        int32_t f0 = e0, f1 = e1, f2 = e2;

        for (i = 0; i < w; i++) {
            if ((f0 | f1 | f2) >= 0) {
                return 1;
            }
            f0 += a0;
            f1 += a1;
            f2 += a2;
        }
        e0 += b0;
        e1 += b1;
        e2 += b2;
    }
    return 0;
}

int
setup_draws_nothing(const int32_t xv[3], const int32_t yv[3], const struct setup_cfg *cfg,
                    int max_box)
{
    int32_t x[3] = {xv[0], xv[1], xv[2]};
    int32_t y[3] = {yv[0], yv[1], yv[2]};
    int32_t xmin, xmax, ymin, ymax, d, t;
    int bx0, bx1, by0, by1;

    xmin = x[0] < x[1] ? x[0] : x[1];
    xmin = x[2] < xmin ? x[2] : xmin;
    xmax = x[0] > x[1] ? x[0] : x[1];
    xmax = x[2] > xmax ? x[2] : xmax;
    ymin = y[0] < y[1] ? y[0] : y[1];
    ymin = y[2] < ymin ? y[2] : ymin;
    ymax = y[0] > y[1] ? y[0] : y[1];
    ymax = y[2] > ymax ? y[2] : ymax;
    if (cfg->mode > RAST_MODE_SIERP || (cfg->zflags & ~(RAST_DRAW_ZTEST | RAST_DRAW_ZWRITE)) ||
        xmin < RAST_VERTEX_MIN || xmax > RAST_VERTEX_MAX || ymin < RAST_VERTEX_MIN ||
        ymax > RAST_VERTEX_MAX) {
        return 0; /* an error: setup reports it */
    }
    /* setup's bbox (candidate centres 16 i + 8 in [min, max]) after the scissor: empty draws
     * nothing whatever the size and facing (off-screen triangles) */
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
    if (xmax - xmin >= SCAN_EXTENT || ymax - ymin >= SCAN_EXTENT) {
        /* beyond the int32 scan (2048 px): the facing alone, in int64 */
        int64_t dw = (int64_t)(x[1] - x[0]) * (y[2] - y[0]) - (int64_t)(x[2] - x[0]) * (y[1] - y[0]);

        return dw == 0 || (dw > 0 && cfg->cull == SETUP_CULL_BACK);
    }
    /* setup's facing rule (int32 below the scan's extent) */
    d = (x[1] - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (y[1] - y[0]);
    if (d == 0 || (d > 0 && cfg->cull == SETUP_CULL_BACK)) {
        return 1;
    }
    if ((bx1 - bx0) * (by1 - by0) > max_box) {
        return 0;
    }
    if (d < 0) {
        /* setup's swap: the rasterizer's edges run with D > 0 */
        t = x[1], x[1] = x[2], x[2] = t;
        t = y[1], y[1] = y[2], y[2] = t;
    }
    return !cover_scan(x, y, bx0, by0, bx1 - bx0, by1 - by0);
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

/*
 * The TRI_V of t (a device with a setup unit, CAPS.SETUP): the bbox, flags and vertices in
 * rasterizer order; the device derives from them the TRI that emit_tri(dev, t, NULL) would
 * write (firmware/setup/derive.h on both sides; tests/raster/test_setup_unit.c compares them).
 */
static inline __attribute__((always_inline)) int
emit_tri_v(struct rast_dev *dev, const struct setup_tri *t)
{
    uint32_t *w;
    int err = rast_reserve(dev, RAST_TRI_V_WORDS, &w);

    if (err < 0) {
        return err;
    }
    w[0] = RAST_CMD_HDR(RAST_OP_TRI_V, RAST_TRI_V_WORDS);
    w[RAST_TRI_V_BBOX_X] = RAST_PACK16(t->bx0, t->bx1);
    w[RAST_TRI_V_BBOX_Y] = RAST_PACK16(t->by0, t->by1);
    w[RAST_TRI_V_FLAGS] = t->mode | t->zflags;
    for (int k = 0; k < 3; k++) {
        const struct setup_vertex *v = t->v[k];

        w[RAST_TRI_V_XY + k] = RAST_PACK16(v->x, v->y);
        w[RAST_TRI_V_Z + k] = v->z;
        w[RAST_TRI_V_RGB + k] = setup_pixel_word(v->r, v->g, v->b);
    }
    rast_commit(dev, RAST_TRI_V_WORDS);
    return 0;
}

/* The software setup of setup_draw(), setup and emission inlined: one prologue, no reloads
 * across calls. Out of line: the TRI_V path does not pay its twelve saved registers. */
static __attribute__((noinline)) int
draw_tri(struct rast_dev *dev, const struct setup_vertex v[3], const struct setup_cfg *cfg)
{
    struct setup_tri t;
    int small;
    int err = triangle_bbox(&t, v, cfg, &small);

    if (err != 0) {
        return err;
    }
    if (t.bx0 >= t.bx1 || t.by0 >= t.by1) {
        return SETUP_CULLED;
    }
    setup_derive_edges(&t, small);
    return emit_tri(dev, &t, NULL);
}

/* With a setup unit (CAPS.SETUP) the device takes the edges, reciprocal and planes: the CPU
 * checks, culls, orients and clips the bbox, then writes 13 words. Same frame either way. */
int
setup_draw(struct rast_dev *dev, const struct setup_vertex v[3], const struct setup_cfg *cfg)
{
    struct setup_tri t;
    int small;
    int err;

    if (!(dev->caps & RAST_CAPS_SETUP)) {
        return draw_tri(dev, v, cfg);
    }
    err = triangle_bbox(&t, v, cfg, &small);
    if (err != 0) {
        return err;
    }
    if (t.bx0 >= t.bx1 || t.by0 >= t.by1) {
        return SETUP_CULLED;
    }
    return emit_tri_v(dev, &t);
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
