/*
 * firmware/shade/bishop_weimer.c - Bishop & Weimer 1986 "Fast Phong shading": the normal field
 * N(x, y) = A x + B y + C (x, y in pixels from the pixel centre nearest the centroid, from the
 * setup planes of the Q1.14 normals) and the 2nd-order Taylor expansion of (V.N)/|N| for V = L
 * and V = H, with a = V.A, b = V.B, c = V.C, d = A.A, e = 2A.B, f = B.B, g = 2A.C, h = 2B.C,
 * i = C.C (docs/METHODS.md 12, with the corrected e5 = (3cg^2 - 4cdi - 4agi) / (8 i^2 sqrt i)):
 *     f(x, y) ~ e5 x^2 + e4 xy + e3 y^2 + e2 x + e1 y + e0
 * evaluated per span start directly and per pixel by forward differences (2 adds per quantity).
 * Fixed point: coefficients Q4.60 in int64, summed per pixel in Q.50 (products via a 128-bit
 * multiply from 32-bit halves, rv32 has no __int128); per pixel int64 adds. A triangle with
 * |C|^2 < 1/2 (normal spread so large that the expansion is meaningless) is drawn with phong
 * instead (stats say so). The expansion point is the centroid (below). The error is the Taylor
 * remainder, |R| <= rho^3 / 2 in V.N / |N| for the normal's displacement rho from the centroid's
 * (relative), times the power's slope n x^(n-1): small at n = 10, tens of levels beside a narrow
 * n = 1000 lobe (tests/shade/test_tri.c bw_bound checks every pixel against it).
 */
#include "firmware/shade/methods.h"

#include <stddef.h>

#include "firmware/fixed/fxmath.h"
#include "firmware/shade/span.h"

#define BW_CHUNK 256

static uint8_t bw_rgb[3 * BW_CHUNK];

/* (a * b) >> sh for signed 64-bit a, b (|a b| < 2^(63 + sh)), via 32-bit limbs. */
static int64_t
mul_shr(int64_t a, int64_t b, int sh)
{
    int neg = (a < 0) != (b < 0);
    uint64_t ua = a < 0 ? (uint64_t)-a : (uint64_t)a;
    uint64_t ub = b < 0 ? (uint64_t)-b : (uint64_t)b;
    uint64_t al = ua & 0xffffffffu;
    uint64_t ah = ua >> 32;
    uint64_t bl = ub & 0xffffffffu;
    uint64_t bh = ub >> 32;
    uint64_t ll = al * bl;
    uint64_t mid = al * bh + (ll >> 32);
    uint64_t mid2 = ah * bl + (mid & 0xffffffffu);
    uint64_t hi = ah * bh + (mid >> 32) + (mid2 >> 32);
    uint64_t lo = (mid2 << 32) | (ll & 0xffffffffu);
    uint64_t r;

    if (sh == 0) {
        r = lo;
    } else if (sh < 64) {
        r = (lo >> sh) | (hi << (64 - sh));
    } else {
        r = hi >> (sh - 64);
    }
    return neg ? -(int64_t)r : (int64_t)r;
}

#define M60(a, b) mul_shr((a), (b), 60)

/* p.q in Q.60; *bad is set when it does not fit int64 (absurd gradients of slivers). */
static int64_t
dot60(const int32_t p[3], const int32_t q[3], int *bad)
{
    int64_t s = (int64_t)p[0] * q[0];
    int64_t r;

    if (__builtin_add_overflow(s, (int64_t)p[1] * q[1], &r) ||
        __builtin_add_overflow(r, (int64_t)p[2] * q[2], &s) || s > ((int64_t)1 << 61) ||
        s < -((int64_t)1 << 61)) {
        *bad = 1;
        return 0;
    }
    return s;
}

struct quad {
    int64_t e[6]; /* e0 .. e5, Q4.60 */
};

/* The quadratic e0 + e1 y + e2 x + e3 y^2 + e4 xy + e5 x^2 (Q.50) in offsets from P rewritten in
 * offsets from Q = P + phi (phi16 in 1/16 px, |phi| <= 1/2 px): the same function, so the
 * per-pixel sums can start at whole pixel offsets from Q. |e| < 2^53 (Q4.60 >> 10), so the
 * products with |phi16| <= 8 fit int64. */
static void
shift_to_pixel_centre(int64_t e[6], const int32_t phi16[2])
{
    const int64_t fx = phi16[0];
    const int64_t fy = phi16[1];

    e[0] += ((e[1] * fy + e[2] * fx) >> 4) +
            ((e[3] * fy * fy + e[4] * fx * fy + e[5] * fx * fx) >> 8);
    e[1] += (2 * e[3] * fy + e[4] * fx) >> 4;
    e[2] += (2 * e[5] * fx + e[4] * fy) >> 4;
}

int
bishop_weimer_draw(struct tri_job *j)
{
    struct setup_vertex sv[3];
    struct setup_tri t;
    struct setup_plane pl[3];
    struct setup_span_iter it;
    struct setup_span sp;
    int32_t A[3];
    int32_t B[3];
    int32_t C[3];
    int64_t d, e, f, g, h, i, r1, r3, r5;
    struct quad qv[2];
    const int32_t *vecs[2] = {j->env.lt->l, j->env.lt->h};
    int32_t x0;
    int32_t y0;
    int32_t phi16[2];
    struct shade_tail tail;
    int bad = 0;
    int err;
    int k;
    int c;

    err = tri_setup_planes(j, sv, &t, pl, NULL);
    if (err != 0) {
        return err > 0 ? 0 : err;
    }
    /* The expansion point P is the centroid (rounded to 1/16 px), inside the triangle: N there
     * is the mean of the vertex normals, so every covered centre is within the vertex normals'
     * spread of it and the Taylor remainder is bounded by that spread whatever the shape
     * (docs/METHODS.md 12). A pixel centre near the centroid may lie up to 0.7 px off, outside a
     * sliver, where the plane of N extrapolates far past the vertex normals (15 levels on the
     * sliver of tests/shade/test_tri.c test_tri_bw_sliver_expands_at_the_centroid). The
     * per-pixel sums run from the centre Q of pixel (x0, y0) that holds P; phi = Q - P, in
     * 1/16 px, in [-7, 8]. */
    for (c = 0; c < 2; c++) {
        /* nearest Q12.4 point to the mean: floor((2 s + 3) / 6), s the sum of three Q12.4 */
        int32_t s2 = 2 * (c == 0 ? j->v[0].x + j->v[1].x + j->v[2].x
                                 : j->v[0].y + j->v[1].y + j->v[2].y) + 3;
        int32_t p16 = s2 / 6 - (s2 % 6 < 0);
        int32_t q = p16 >> 4;

        phi16[c] = 16 * q + 8 - p16;
        if (c == 0) {
            x0 = q;
        } else {
            y0 = q;
        }
    }
    for (c = 0; c < 3; c++) {
        /* N(P) = N(Q) - (dx phi_x + dy phi_y) (wrapping like the planes) */
        int64_t back = ((int64_t)pl[c].dx * phi16[0] + (int64_t)pl[c].dy * phi16[1]) >> 4;

        A[c] = pl[c].dx;
        B[c] = pl[c].dy;
        C[c] = (int32_t)((uint32_t)setup_plane_at(&pl[c], x0 - t.bx0, y0 - t.by0) -
                         (uint32_t)back);
    }
    d = dot60(A, A, &bad);
    e = 2 * dot60(A, B, &bad);
    f = dot60(B, B, &bad);
    g = 2 * dot60(A, C, &bad);
    h = 2 * dot60(B, C, &bad);
    i = dot60(C, C, &bad);
    if (bad || i < ((int64_t)1 << 59)) {
        return BW_FALLBACK; /* |C|^2 < 1/2: the expansion is meaningless */
    }
    {
        int sh;
        uint32_t r = fx_rsqrt64((uint64_t)i, 2, &sh); /* i^-1/2 = r 2^-sh, i in Q.60 */

        /* 1/|C| = r 2^(30 - sh); i >= 2^59 gives sh >= 60, so the Q.60 value fits */
        r1 = (int64_t)r << (90 - sh);
        r3 = M60(M60(r1, r1), r1);
        r5 = M60(M60(r3, r1), r1);
    }
    for (k = 0; k < 2; k++) {
        int64_t a = dot60(vecs[k], A, &bad);
        int64_t b = dot60(vecs[k], B, &bad);
        int64_t cc = dot60(vecs[k], C, &bad);
        int64_t *q = qv[k].e;

        /* e0 = c/sqrt i; e1 = b/sqrt i - c h / (2 i sqrt i); e2 = a/sqrt i - c g / (2 i sqrt i) */
        q[0] = M60(cc, r1);
        q[1] = M60(b, r1) - M60(M60(cc, h), r3) / 2;
        q[2] = M60(a, r1) - M60(M60(cc, g), r3) / 2;
        /* e3 = 3 c h^2 / (8 i^2 sqrt i) - (c f + b h) / (2 i sqrt i) */
        q[3] = 3 * M60(M60(M60(cc, h), h), r5) / 8 - M60(M60(cc, f) + M60(b, h), r3) / 2;
        /* e4 = 3 c g h / (4 i^2 sqrt i) - (c e + b g + a h) / (2 i sqrt i) */
        q[4] =
            3 * M60(M60(M60(cc, g), h), r5) / 4 - M60(M60(cc, e) + M60(b, g) + M60(a, h), r3) / 2;
        /* e5 = 3 c g^2 / (8 i^2 sqrt i) - (c d + a g) / (2 i sqrt i)   (corrected: 3 c g^2) */
        q[5] = 3 * M60(M60(M60(cc, g), g), r5) / 8 - M60(M60(cc, d) + M60(a, g), r3) / 2;
    }
    for (k = 0; k < 2; k++) {
        for (c = 0; c < 6; c++) {
            qv[k].e[c] >>= 10; /* Q.50 for the per-pixel sums: room for x^2 y^2 terms */
        }
        shift_to_pixel_centre(qv[k].e, phi16);
    }
    shade_tail_load(&tail, &j->env);
    j->st->pieces = 1;
    setup_span_begin(&it, &t);
    while (setup_span_next(&it, &sp)) {
        int x;
        int64_t yy = sp.y - y0;

        for (x = sp.x0; x < sp.x1; x += BW_CHUNK) {
            int w = sp.x1 - x < BW_CHUNK ? sp.x1 - x : BW_CHUNK;
            int64_t xx = x - x0;
            int64_t val[2];
            int64_t d1[2];
            int64_t d2[2];
            int p;

            for (k = 0; k < 2; k++) {
                const int64_t *q = qv[k].e;

                /* unsigned arithmetic: wraps instead of overflowing on absurd triangles */
                uint64_t ux = (uint64_t)xx;
                uint64_t uy = (uint64_t)yy;

                val[k] = (int64_t)((uint64_t)q[0] + (uint64_t)q[1] * uy + (uint64_t)q[2] * ux +
                                   (uint64_t)q[3] * uy * uy + (uint64_t)q[4] * ux * uy +
                                   (uint64_t)q[5] * ux * ux);
                /* f(x+1) - f(x) = e2 + e4 y + e5 (2x + 1); second difference 2 e5 */
                d1[k] =
                    (int64_t)((uint64_t)q[2] + (uint64_t)q[4] * uy + (uint64_t)q[5] * (2 * ux + 1));
                d2[k] = (int64_t)(2 * (uint64_t)q[5]);
            }
            for (p = 0; p < w; p++) {
                /* Q.50 -> Q2.30, saturated: far from the expansion point the quadratic runs
                 * away (the method's known failure), which must not wrap around */
                q2_30_t dl = q_sat_i32(val[0] >> 20);
                q2_30_t xh = q_sat_i32(val[1] >> 20);

                shade_tail_pixel(&tail, dl, q30_one_minus_sat(xh), bw_rgb + 3 * p);
                for (k = 0; k < 2; k++) {
                    val[k] = (int64_t)((uint64_t)val[k] + (uint64_t)d1[k]);
                    d1[k] = (int64_t)((uint64_t)d1[k] + (uint64_t)d2[k]);
                }
            }
            err = tri_emit_span(j, sp.y, x, w, bw_rgb);
            if (err != 0) {
                return err;
            }
        }
    }
    return 0;
}
