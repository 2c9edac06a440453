/*
 * firmware/shade/plan_table.h - the adaptive method's bound (plan.c) as a per-material table of
 * thresholds, and the lookup its tests (plan_pass.h) compare with.
 *
 * The bound. Along a great-circle arc of angle psi the model f = C kd max(0, N.L) + 255 ks
 * max(0, N.H)^n has |f''| <= C kd + 255 ks E(R), with R the largest N.H on the (sub-)triangle and
 * E(R) = sup over R' <= R of n R'^(n-2) max(1, n (1 - R'^2)) (the envelope of the specular
 * curvature, non-decreasing in R). Linear interpolation over a triangle whose longest edge spans
 * psi_max is off by at most |f''| r^2 / 2 with r <= psi_max / sqrt 3 the smallest enclosing
 * circle (tighter from all three sides: plan_tri_pass; along an edge alone psi^2 / 8), i.e.
 * |f''| psi_max^2 / 6. Since E is monotone, "bound <= delta_g" is "R^2 <= T(psi^2)": a
 * per-material table of thresholds over quarter octaves of psi^2 (plan_table), so a test is a
 * comparison (num <= T den for an edge's interior maximum R^2 = num / den), no log, no sqrt.
 *
 * Error budget of a Gouraud piece: Q9.6 vertex colours (setup_emit_tri_q6, 1/128 level, not the
 * 8-bit colours' 1/2), the device's output rounding (1/2), the curvature (<= delta_g =
 * PLAN_GOURAUD_SHARE/256 of delta): <= 1 level for delta = 0.5.
 */
#ifndef FIRMWARE_SHADE_PLAN_TABLE_H
#define FIRMWARE_SHADE_PLAN_TABLE_H

#include <stdint.h>

#include "firmware/shade/shade.h"

/* Share of delta (/256) given to the curvature of a Gouraud piece (the rest: colour rounding
 * 1/128, gradient rounding, the 1/32-px position rounding of split points). */
#ifndef PLAN_GOURAUD_SHARE
#define PLAN_GOURAUD_SHARE 224
#endif
/* psi^2 buckets: quarter octaves from 2^(PLAN_E0 - 60) (below it everything passes) to 4. */
#define PLAN_E0      20
#define PLAN_BUCKETS (4 * (62 - PLAN_E0 + 1))
#define PLAN_NEVER   (-1)

struct plan_table {
    const struct shade_material *m; /* cache key: material, its parameters, delta */
    struct shade_material_params p;
    q8_16_t delta;
    int32_t t[PLAN_BUCKETS]; /* R^2 threshold (Q2.30) per psi^2 bucket; PLAN_NEVER: fails */
    uint32_t rsqrt_n;        /* 1 / sqrt n, Q.16 (edge_skew's specular slope), rounded up */
};

/* Build tb's thresholds for material m at delta. */
void plan_table_build(struct plan_table *tb, const struct shade_material *m, q8_16_t delta);

/* The cache tb (zeroed at first) made the thresholds of material m at delta: rebuilt only when
 * either changes, so a mesh's triangles share theirs. */
static inline const struct plan_table *
plan_table_get(struct plan_table *tb, const struct shade_material *m, q8_16_t delta)
{
    /* field by field: memcmp of the padded struct cost ~130 instructions a triangle */
    if (tb->m != m || tb->delta != delta || tb->p.n != m->p.n || tb->p.ks != m->p.ks ||
        tb->p.kd != m->p.kd || tb->p.ka != m->p.ka || tb->p.rgb[0] != m->p.rgb[0] ||
        tb->p.rgb[1] != m->p.rgb[1] || tb->p.rgb[2] != m->p.rgb[2]) {
        plan_table_build(tb, m, delta);
    }
    return tb;
}

/* The bucket of psi^2 (Q.60): -1 below the table (always passes). */
int plan_psi2_bucket(uint64_t psi2);

/* The threshold for psi^2 (Q.60), slack buckets up (more pessimistic): Q30_ONE below the table. */
static inline int32_t
plan_threshold(const int32_t *tab, uint64_t psi2, int slack)
{
    int b = plan_psi2_bucket(psi2);

    if (b < 0) {
        return Q30_ONE;
    }
    b += slack;
    return tab[b < PLAN_BUCKETS ? b : PLAN_BUCKETS - 1];
}

#endif /* FIRMWARE_SHADE_PLAN_TABLE_H */
