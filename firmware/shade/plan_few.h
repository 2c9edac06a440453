/*
 * firmware/shade/plan_few.h - the adaptive method's few-pixel path (plan.c): a triangle of at
 * most PLAN_FEW_PIXELS pixel centres skips the bound and subdivision; each pixel is shaded by
 * span_duff on its own normal from the barycentrics (no vertex normalization, lighting or
 * normal planes). Inline (but plan_few_normal, plan_few.c): it is the adaptive method's common
 * case (most triangles of the bench's `tiny` and of a fine mesh), where calls cost ~2 %.
 */
#ifndef FIRMWARE_SHADE_PLAN_FEW_H
#define FIRMWARE_SHADE_PLAN_FEW_H

#include <stdint.h>

#include "firmware/shade/span.h"
#include "firmware/shade/tri_job.h"

#ifndef PLAN_FEW_PIXELS
#define PLAN_FEW_PIXELS 18 /* triangles of <= 18 pixel centres: each pixel exactly (tuned on
                            * make bench, README.md; more changes little: PLAN_SMALL_BOX binds) */
#endif
#define PLAN_SMALL_BOX 32 /* bbox pixels counted one by one (<= 32: offsets i + 8 j fit 8 bits) */

/*
 * The covered pixel centres of a triangle whose bbox has at most PLAN_SMALL_BOX pixels (setup's
 * own edge functions, the rasterizer's rule): their count, offsets in px[] (i + 8 j, row-major);
 * -1 for a larger bbox (or one wider than 8 px), and for the rare triangle whose edge values
 * or twice-area d do not fit plan_few_pixels' 32-bit arithmetic (d >= 2^16, 128 px^2: a clipped
 * one, or a long sliver): it then takes the general path.
 */
#define PLAN_FEW_D (1 << 16)
static inline int
plan_small_cover(const struct setup_tri *t, uint8_t px[PLAN_SMALL_BOX])
{
    int w = t->bx1 - t->bx0;
    int h = t->by1 - t->by0;
    int32_t e0, e1, e2;
    int n = 0;
    int x;
    int y;
    int k;

    if (w * h > PLAN_SMALL_BOX || w > 8 || t->d >= PLAN_FEW_D) {
        return -1;
    }
    for (k = 0; k < 3; k++) {
        /* |c| < 2^29 and |a|, |b| = 16 |dy|, 16 |dx| < 2^20 (Q12.4 vertices): every value below
         * (x <= 7, y <= 31) stays within int32 */
        if ((uint64_t)(t->c[k] + (1 << 29)) >= (1u << 30)) {
            return -1;
        }
    }
    e0 = (int32_t)t->c[0] + t->bias[0];
    e1 = (int32_t)t->c[1] + t->bias[1];
    e2 = (int32_t)t->c[2] + t->bias[2];
    for (y = 0; y < h; y++) {
        int32_t f0 = e0;
        int32_t f1 = e1;
        int32_t f2 = e2;

        for (x = 0; x < w; x++) {
            if ((f0 | f1 | f2) >= 0) {
                px[n++] = (uint8_t)(x + 8 * y);
            }
            f0 += t->a[0];
            f1 += t->a[1];
            f2 += t->a[2];
        }
        e0 += t->b[0];
        e1 += t->b[1];
        e2 += t->b[2];
    }
    return n;
}

/*
 * The lerp normal at a covered pixel centre (Q2.30, as the normal planes give it) from the
 * barycentrics: edge k's value e[k] there (unbiased, in [0, d]) weighs the vertex opposite to
 * it, nv[k], so N = sum e[k] nv[k] 2^16 / d, exact up to setup's reciprocal of d (relative error
 * < 2^-29) and one floor. |sum| <= d max|n| < 2^31 (d < PLAN_FEW_D, Q1.14 components).
 */
void plan_few_normal(const struct setup_tri *t, const int32_t nv[3][3], const int32_t e[3],
                     int32_t n[3]);

/*
 * A triangle of a few pixel centres: each pixel exactly (span_duff on its own normal); cheaper than
 * lighting three vertices, and within the per-pixel kernel's bound. No normal planes: each
 * run's first normal (and, once, the normal's x increment) from the barycentrics; pixels
 * next to each other in a row are one run, one PIXELS command.
 */
static inline int
plan_few_pixels(struct tri_job *j, const struct setup_tri *t, const struct setup_vertex rsv[3],
                const uint8_t px[PLAN_SMALL_BOX], int n)
{
    struct duff_plane pl;
    int32_t nv[3][3];
    int32_t n0[3];
    int32_t dn[3];
    int32_t e[3];
    struct duff_target o = {j->dev, t, NULL, j->st};
    int err = 0;
    int i;
    int k;

    for (k = 0; k < 3; k++) {
        const q1_14_t *vn = j->v[t->v[(k + 2) % 3] - rsv].n;

        nv[k][0] = vn[0];
        nv[k][1] = vn[1];
        nv[k][2] = vn[2];
    }
    j->t = t;
    /* the normal's x increment, the same for every run (the normal is affine): the same sum
     * over the edges' x increments a_k (sum a_k = 0; |a_k| = 16 |dy| < 2^14 in a box of <=
     * PLAN_SMALL_BOX px, so |sum a_k nv_k| < 3 2^28, in few_normal's range); only runs of
     * two or more pixels use it */
    dn[0] = dn[1] = dn[2] = 0;
    for (i = 0; i + 1 < n; i++) {
        if (px[i + 1] == px[i] + 1 && (px[i] & 7) != 7) {
            plan_few_normal(t, (const int32_t(*)[3])nv, t->a, dn);
            break;
        }
    }
    span_duff_prepare(&pl, &j->env, dn);
    for (i = 0; i < n && err == 0;) {
        int x = px[i] & 7;
        int y = px[i] >> 3;
        int w = 1;

        while (i + w < n && px[i + w] == px[i] + w && (px[i] + w) >> 3 == y) {
            w++;
        }
        for (k = 0; k < 3; k++) {
            e[k] = (int32_t)t->c[k] + t->a[k] * x + t->b[k] * y;
        }
        plan_few_normal(t, (const int32_t(*)[3])nv, e, n0);
        err = span_duff_emit(&pl, n0, t->by0 + y, t->bx0 + x, w, &o);
        i += w;
    }
    return err;
}

#endif /* FIRMWARE_SHADE_PLAN_FEW_H */
