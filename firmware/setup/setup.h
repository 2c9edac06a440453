/*
 * firmware/setup/setup.h: triangle setup, from a screen-space triangle to rasterizer commands,
 * and the coverage/plane API that per-pixel shading kernels (firmware/shade) build on.
 *
 * Integer only (rv32imac). Conventions (identical to the rasterizer, hal/rast_cmd.h):
 *   - x right, y down, origin at the framebuffer's top-left corner; pixel (i, j) has its centre
 *     at (i + 0.5, j + 0.5). Vertex x, y are Q12.4 (1/16 px), in [-2048, 2048) px.
 *   - Coverage: top-left fill rule on the exact integer edge functions (a centre on an edge
 *     belongs to the triangle only if the edge is a top edge (horizontal, interior below) or a
 *     left edge (interior to its right)). Shared edges are covered exactly once.
 *   - Facing: D = (x1-x0)(y2-y0) - (x2-x0)(y1-y0) in the y-down frame. D == 0 is always culled.
 *     D < 0 (counter-clockwise as seen on the screen, the OpenGL default) is FRONT; with
 *     SETUP_CULL_BACK a triangle with D > 0 is culled. Otherwise setup swaps v1 and v2 so that
 *     the rasterizer always sees D > 0 (that swap does not change coverage or colours).
 *   - Every span iterator and plane below uses exactly the rasterizer's rule and the scissor
 *     given to setup_triangle(), so a kernel that writes PIXELS for setup_span_next()'s runs
 *     covers the same pixels, bit for bit, as a TRI for the same triangle would.
 *
 * Typical use by a per-pixel kernel:
 *
 *     struct setup_tri t;
 *     if (setup_triangle(&t, v, &cfg) != 0) return;          // culled or rejected
 *     struct setup_plane nx;
 *     setup_plane(&t, n0x, n1x, n2x, &nx);                  // any attribute, e.g. Q1.14 normal x
 *     struct setup_span_iter it;
 *     struct setup_span s;
 *     setup_span_begin(&it, &t);
 *     while (setup_span_next(&it, &s)) {
 *         int32_t a = setup_plane_at(&nx, s.x0 - t.bx0, s.y - t.by0); // at the first centre
 *         for (int x = s.x0; x < s.x1; x++, a += nx.dx) ...  // shade, fill rgb[]
 *         setup_emit_pixels_tri(dev, &t, s.y, s.x0, s.x1 - s.x0, rgb); // z-tested like TRI
 *     }
 */
#ifndef FIRMWARE_SETUP_SETUP_H
#define FIRMWARE_SETUP_SETUP_H

#include <stdbool.h>
#include <stdint.h>

#include "hal/bits.h"
#include "hal/rast.h"

struct rast_dev;

/* A screen-space vertex. */
struct setup_vertex {
    int32_t x, y;      /* Q12.4 px; in [RAST_VERTEX_MIN, RAST_VERTEX_MAX] (else -ERANGE) */
    uint32_t z;        /* depth, 24-bit (0 nearest .. 0xffffff farthest) */
    uint8_t r, g, b;   /* vertex colour, Gouraud-interpolated by TRI */
};

/* Clip rectangle in pixels, half-open: [x0, x1) x [y0, y1). Must lie within the framebuffer. */
struct setup_rect {
    int16_t x0, y0, x1, y1;
};

enum setup_cull {
    SETUP_CULL_NONE = 0, /* draw both facings (D == 0 is still culled) */
    SETUP_CULL_BACK = 1, /* drop D > 0 (clockwise as seen on screen) */
};

struct setup_cfg {
    struct setup_rect scissor; /* normally the whole framebuffer */
    enum setup_cull cull;
    uint32_t mode;             /* RAST_MODE_SERIAL / _EVENODD / _SIERP (hal/rast_cmd.h) */
    uint32_t zflags;           /* 0, or RAST_DRAW_ZTEST | RAST_DRAW_ZWRITE */
};

/*
 * An affine attribute plane: value(i, j) = at0 + dx * (i - bx0) + dy * (j - by0), at pixel
 * centres, in int32 with wrapping adds. The value is the vertex attribute scaled by 2^16
 * (so 8-bit colours become Q8.16 and Q1.14 normals become Q1.30). Vertex values must satisfy
 * |a| < 2^15. Rounding: dx, dy are within 1 LSB of the exact gradient; at0 is the rounded
 * exact plane value at the centre of (bx0, by0), without any bias.
 */
struct setup_plane {
    int32_t at0, dx, dy;
};

/*
 * A set-up triangle. Edge k runs from v[k] to v[k+1] after the orientation swap; its function,
 * in (1/16 px)^2, at the centre of pixel (i, j) is  c[k] + a[k] * (i - bx0) + b[k] * (j - by0),
 * and the pixel is covered iff that + bias[k] >= 0 for all k (bias = 0 on top/left edges, else
 * -1). The bbox [bx0, bx1) x [by0, by1) is already clipped to the scissor; it is empty
 * (bx0 >= bx1 or by0 >= by1) when nothing is visible.
 */
struct setup_tri {
    int32_t a[3], b[3];
    int64_t c[3];
    int32_t bias[3];
    int16_t bx0, by0, bx1, by1;
    int64_t d;                       /* twice the signed area in (1/16 px)^2, > 0 */
    const struct setup_vertex *v[3]; /* the caller's vertices in rasterizer order (after any swap):
                                      * t refers to them, keep them alive while t is used */
    uint32_t swapped;                /* 1 when v1 and v2 were swapped (D < 0 on input) */
    /* Internal: recip ~= 2^63 / (d normalized to 32 bits); N * 2^(4+F) / d ~= (N * recip) >>
     * (rshift - F) for a result with F fraction bits (see setup.c). */
    uint32_t recip;
    uint32_t rshift;
    uint32_t mode, zflags;
    uint32_t tl;                     /* RAST_DRAW_TL bits */
    /* The depth plane as sent to the device (Q24.7 with half an LSB added; zero when zflags is
     * 0): TRI and setup_emit_pixels_tri() both take it from here, so their depths are equal. */
    struct setup_plane z;
};

/*
 * Sets up t from v[3] under cfg. Returns 0 (drawable, possibly with an empty clipped bbox),
 * SETUP_CULLED (> 0: zero area or back-facing) or a negative errno: -ERANGE for a vertex
 * outside Q12.4, -EINVAL for a bad cfg. Uses int64 for D and the plane numerators.
 */
#define SETUP_CULLED 1
int setup_triangle(struct setup_tri *t, const struct setup_vertex v[3],
                   const struct setup_cfg *cfg) HAL_MUST_CHECK;

/*
 * 1 when the rasterizer would draw nothing of the triangle (x_k, y_k) under cfg, decided from
 * its vertices before any setup, normal or light: zero area, back-facing under
 * SETUP_CULL_BACK, a bbox empty after the scissor, or (in a scissored bbox of at most max_box
 * pixels, max_box <= SETUP_SCAN_BOX) no pixel centre covered by the top-left rule: exactly
 * setup_triangle()'s decisions and the rasterizer's coverage, without the setup. 0 when it may
 * draw something, and for a vertex out of range or a bad cfg (setup_triangle() then reports
 * the error). shade_triangle() calls it first for every method but adaptive (whose setup
 * stops as early); tests/raster/test_coverage.c checks it against the setup and the
 * rasterizer model pixel for pixel, tests/shade/test_plan.c against setup's span iterator.
 */
#define SETUP_SCAN_BOX 32 /* the largest max_box: the centre-free triangles of a mesh are < 16 px */
int setup_draws_nothing(const int32_t x[3], const int32_t y[3], const struct setup_cfg *cfg,
                        int max_box);

/*
 * setup_triangle() without the kept depth plane (t->z is zero): for a triangle that only a TRI
 * writer (setup_emit_tri*) draws, which computes its depth plane itself, at the bbox origin it
 * is given then (a caller may move the bbox, as plan.c's pieces do). Not for
 * setup_emit_pixels_tri().
 */
int setup_triangle_tri(struct setup_tri *t, const struct setup_vertex v[3],
                       const struct setup_cfg *cfg) HAL_MUST_CHECK;


/* The plane through the attribute values a0, a1, a2 at t->v[0..2] (in rasterizer order!). */
void setup_plane(const struct setup_tri *t, int32_t a0, int32_t a1, int32_t a2,
                 struct setup_plane *p);

/* Same, for attributes given in the caller's original vertex order (undoes the facing swap). */
void setup_plane_orig(const struct setup_tri *t, const int32_t a_orig[3], struct setup_plane *p);

/* Three planes at once (a vector attribute, e.g. a normal): p[c] through a0[c], a1[c], a2[c] of
 * the caller's vertices 0, 1, 2 in original order; the same planes as three setup_plane_orig()
 * calls, with the triangle's shared terms computed once. */
void setup_planes3_orig(const struct setup_tri *t, const int32_t a0[3], const int32_t a1[3],
                        const int32_t a2[3], struct setup_plane p[3]);

/*
 * The plane value at the centre of pixel (bx0 + i, by0 + j): offsets from the bbox origin of
 * the setup_tri the plane came from (wrapping arithmetic, any i, j).
 */
static inline int32_t
setup_plane_at(const struct setup_plane *p, int i, int j)
{
    return (int32_t)((uint32_t)p->at0 + (uint32_t)p->dx * (uint32_t)i +
                     (uint32_t)p->dy * (uint32_t)j);
}

/*
 * Row-by-row coverage. Each call of setup_span_next() yields the next row (ascending y) that
 * has covered pixels, with the covered run [x0, x1) (non-empty, within the scissor). Rows with
 * no covered pixel are skipped. The iterator is exact (integer, no division per row): a
 * horizontal edge limits the rows once, in setup_span_begin(); every other edge bounds the run
 * by an exact quotient q + r / den (px from bx0), stepped per row. |q| < 2^30 for any vertex in
 * range (|c| < 2^33 and |a| >= 16, steps |b / a| <= 2^16 over <= 4096 rows), so int32.
 */
struct setup_span {
    int16_t y, x0, x1;
};

struct setup_span_iter {
    int32_t y, y1;  /* next row, end of the rows (half-open) */
    int32_t bx0, w; /* the bbox's left column and width */
    struct {
        int32_t q, sq, r, sr, den;
        int32_t upper; /* 0: covered for i >= q (a > 0); 1: for i <= q (a < 0) */
    } edge[3];
};

void setup_span_begin(struct setup_span_iter *it, const struct setup_tri *t);

/* Inline: a few instructions a row, called once per row by every per-pixel kernel. */
static inline bool
setup_span_next(struct setup_span_iter *it, struct setup_span *s)
{
    while (it->y < it->y1) {
        int32_t lo = 0, hi = it->w; /* relative to bx0, half-open */

        for (int k = 0; k < 3; k++) {
            __typeof__(it->edge[0]) *e = &it->edge[k];

            if (e->upper) {
                hi = e->q + 1 < hi ? e->q + 1 : hi;
            } else {
                lo = e->q > lo ? e->q : lo;
            }
            /* next row */
            e->q += e->sq;
            e->r += e->sr;
            if (e->r >= e->den) {
                e->r -= e->den;
                e->q++;
            }
        }
        s->y = (int16_t)it->y++;
        if (lo < hi) {
            s->x0 = (int16_t)(it->bx0 + lo);
            s->x1 = (int16_t)(it->bx0 + hi);
            return true;
        }
    }
    return false;
}

/*
 * Clips the run [*x, *x + *w) of row y to t's coverage (its edge functions and top-left rule,
 * pixel by pixel from both ends: for runs that leave t by a pixel or two, such as the adaptive
 * plan's widened pieces inside their input triangle). Returns 0 when nothing is left.
 */
bool setup_clip_run(const struct setup_tri *t, int y, int *x, int *w);

/*
 * Writes the TRI command for t (Gouraud colours and depth from t->v) into the driver's ring.
 * Returns 0 or a negative errno from the driver (-EAGAIN when the ring stays full, -EIO when the
 * device stopped on an error). Does not ring the doorbell (rast_kick() does).
 */
int setup_emit_tri(struct rast_dev *dev, const struct setup_tri *t) HAL_MUST_CHECK;

/*
 * Like setup_emit_tri(), but the colours are q6[k] (R, G, B of the caller's vertex k in its
 * original order, before any facing swap), Q9.6 in [0, 2^15): Gouraud without the 8-bit
 * rounding of the vertex colours (<= 1/128 level instead of 1/2), and values above 255 stay
 * linear until the device clamps its output (the per-pixel kernels' convention).
 */
int setup_emit_tri_q6(struct rast_dev *dev, const struct setup_tri *t,
                      const int16_t q6[3][3]) HAL_MUST_CHECK;

/*
 * Convenience: setup_triangle() + setup_emit_tri(). Returns 0 when a TRI was queued,
 * SETUP_CULLED when nothing needed drawing (culled or fully clipped), or a negative errno.
 * On a device with a setup unit (dev->caps & RAST_CAPS_SETUP, interface 1.2) it queues the
 * 13-word TRI_V instead, from which the device derives that TRI bit for bit (~240 instructions
 * instead of ~670: firmware/setup/README.md); the frame is the same either way.
 */
int setup_draw(struct rast_dev *dev, const struct setup_vertex v[3],
               const struct setup_cfg *cfg) HAL_MUST_CHECK;

/*
 * Queues PIXELS commands for n pixels of row y starting at x0, from rgb[3 * n] (R, G, B bytes
 * per pixel). Long runs are split across commands. Returns 0 or a negative errno
 * (-EINVAL for n < 0 or a run outside the framebuffer, driver errors as above).
 */
int setup_emit_pixels(struct rast_dev *dev, int y, int x0, int n,
                      const uint8_t *rgb) HAL_MUST_CHECK;

/*
 * Same, z-tested like the TRI of t would be: when t->zflags has ZTEST/ZWRITE, each command
 * carries t's depth plane at its first pixel and its x increment, so every pixel gets
 * bit for bit the depth (and the LESS test and z write) the TRI gives it. Use it for runs of
 * t's own coverage (setup_span_next). t == NULL: no z, as setup_emit_pixels().
 */
int setup_emit_pixels_chunks(struct rast_dev *dev, const struct setup_tri *t, int y, int x0,
                             int n, const uint8_t *rgb) HAL_MUST_CHECK;

/* One PIXELS data word: 0x00RRGGBB (hal/rast_cmd.h's PIXELS payload). */
static inline uint32_t
setup_pixel_word(uint32_t r, uint32_t g, uint32_t b)
{
    return r << 16 | g << 8 | b;
}

/*
 * The one-command case of setup_emit_pixels_tri() in two steps, for kernels that write their
 * pixels' words straight into the ring: setup_pixels_reserve() writes the command's header and
 * returns where its n data words go, or NULL when the run does not fit one command in the ring's
 * free space (or is invalid: the caller then takes setup_emit_pixels_tri(), which handles every
 * case); setup_pixels_commit() queues it once the n words are written. setup_pixels_header()
 * writes the header of such a command of t at w, for a run checked by the caller (within the
 * framebuffer, room in the ring), and returns where its data words go.
 */
static inline uint32_t *
setup_pixels_header(uint32_t *w, const struct setup_tri *t, int y, int x0, int n)
{
    uint32_t zf = t != NULL ? t->zflags : 0;
    uint32_t hdr = RAST_PIXELS_HDR_LEN(zf);

    w[0] = RAST_CMD_HDR(RAST_OP_PIXELS, hdr + (uint32_t)n);
    w[RAST_PIXELS_XY] = RAST_PACK16(x0, y);
    w[RAST_PIXELS_COUNT] = (uint32_t)n | RAST_SPAN_FLAGS(zf);
    if (zf != 0) {
        w[RAST_PIXELS_ZS] = (uint32_t)setup_plane_at(&t->z, x0 - t->bx0, y - t->by0);
        w[RAST_PIXELS_ZDX] = (uint32_t)t->z.dx;
    }
    return w + hdr;
}

static inline uint32_t *
setup_pixels_reserve(struct rast_dev *dev, const struct setup_tri *t, int y, int x0, int n)
{
    uint32_t len = RAST_PIXELS_HDR_LEN(t != NULL ? t->zflags : 0) + (uint32_t)n;

    if (n <= 0 || y < 0 || (uint32_t)y >= dev->fb.height || x0 < 0 ||
        (uint32_t)x0 + (uint32_t)n > dev->fb.width || !rast_reserve_fits(dev, len)) {
        return NULL;
    }
    return setup_pixels_header(&dev->ring[dev->tail], t, y, x0, n);
}

static inline void
setup_pixels_commit(struct rast_dev *dev, const struct setup_tri *t, int n)
{
    rast_commit(dev, RAST_PIXELS_HDR_LEN(t != NULL ? t->zflags : 0) + (uint32_t)n);
}

/* Inline: the per-pixel kernels write one short run a row, which fits one command and the
 * ring's free space: straight-line code in the caller; anything else (long or invalid runs, a
 * full ring) setup_emit_pixels_chunks(). The same words either way. */
static inline HAL_MUST_CHECK int
setup_emit_pixels_tri(struct rast_dev *dev, const struct setup_tri *t, int y, int x0, int n,
                      const uint8_t *rgb)
{
    uint32_t *px = setup_pixels_reserve(dev, t, y, x0, n);

    if (px == NULL) {
        return setup_emit_pixels_chunks(dev, t, y, x0, n, rgb);
    }
    for (const uint8_t *end = rgb + 3 * n; rgb < end; rgb += 3) {
        *px++ = setup_pixel_word(rgb[0], rgb[1], rgb[2]);
    }
    setup_pixels_commit(dev, t, n);
    return 0;
}

#endif /* FIRMWARE_SETUP_SETUP_H */
