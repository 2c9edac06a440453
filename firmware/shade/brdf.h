/*
 * firmware/shade/brdf.h - the specular functions (docs/METHODS.md 5, 6, 7, 12), evaluated from
 * lambda = |N - H|^2 / 2 (Q2.30, = 1 - cos gamma for unit N), returning a value in [0, 1] Q2.30.
 *
 * Formats and ranges: lambda in [0, 2] Q2.30 (>= 1 means N.H <= 0 and gives 0); material
 * constants from shade_material_prepare. Every table index is clamped (H20); negative
 * intermediate values are clamped to 0 before any power or table (H17).
 *
 * Function-space max abs error over gamma in [0, pi/2], peak 1, MEASURED by
 * tests/shade/test_brdf.c (the approximation's own error plus this fixed-point datapath), in
 * percent of the peak, n = 1 / 1.5 / 2 / 10 / 100 / 1000:
 *   exact        0.0000 / 0.0000 / 0.0000 / 0.0000 / 0.0000 / 0.0001
 *   table        0.0000 / 0.0013 / 0.0001 / 0.0043 / 0.0119 / 0.0121  (512 entries over
 *                u = n lambda in [0, min(n, 16)], linear interpolation)
 *   cosk         0.16 / 5.39 / 2.39 / 2.45 / 3.18 / 3.25   (k = 1 below n = 1.4, else k = 3 with
 *                alpha(n) = (0.9232 + 0.23/n) sqrt(n/3); docs/METHODS.md 5: 3.24 % at n = 1000)
 *   schlick      0.00 / 5.79 / 9.02 / 17.87 / 20.11 / 20.34
 *   schlick-mod  0.00 / 5.79 / 9.02 / 9.03 / 1.39 / 0.18    (p = max(0, floor(log2 n) - 2))
 *   poly2        16.4 / 3.89 / 0.00 / 5.98 / 6.90 / 6.98    (kappa2(n) = 2.81 - 1.62/n)
 *   poly3        36.6 / 21.5 / 14.5 / 3.64 / 1.91 / 1.83    (universal cubic, meant for n >= 2)
 *   lyon         0.00 / 19.2 / 0.00 / 0.73 / 0.15 / 0.03    (q = floor(log2 n))
 * The exact bounds per n are asserted in tests/shade/test_brdf.c.
 */
#ifndef FIRMWARE_SHADE_BRDF_H
#define FIRMWARE_SHADE_BRDF_H

#include <stdint.h>

#include "firmware/fixed/q.h"
#include "firmware/shade/shade.h"

/* The table BRDF: linear interpolation in the per-material table (index clamped, H20). */
static inline q2_30_t
brdf_table_lookup(const int32_t *lut, uint32_t mult, q2_30_t lambda)
{
    /* lambda in [0, 1): lambda << 2 is UQ0.32; pos is the table position in Q.16 */
    uint32_t pos = q_mulhu((uint32_t)lambda << 2, mult);
    uint32_t i = pos >> 16;
    int32_t a;

    if (i >= SHADE_POW_LUT_SIZE) {
        return lut[SHADE_POW_LUT_SIZE]; /* clamp, never wrap (H20) */
    }
    a = lut[i];
    return a + q_mulh(lut[i + 1] - a, (int32_t)((pos & 0xffffu) << 15)) * 2;
}

static inline q2_30_t
brdf_spec_table(const struct shade_material *m, q2_30_t lambda)
{
    return brdf_table_lookup(m->pow_lut, m->pow_mult, lambda);
}

/* Every other BRDF (and the table, for completeness), see the file comment. */
q2_30_t brdf_spec_other(const struct shade_material *m, enum shade_brdf b, q2_30_t lambda);

/* Specular value in [0, 1] (Q2.30) for lambda (Q2.30) with brdf b of material m. The table
 * path is inlined into the per-pixel loops; the others are one call. */
static inline q2_30_t
brdf_spec(const struct shade_material *m, enum shade_brdf b, q2_30_t lambda)
{
    if (b == SHADE_BRDF_TABLE) {
        if ((uint32_t)lambda >= (uint32_t)Q30_ONE) {
            return lambda < 0 ? Q30_ONE : 0; /* rounding below 0, or N.H <= 0 */
        }
        return brdf_spec_table(m, lambda);
    }
    return brdf_spec_other(m, b, lambda);
}

/* Internal: fill the per-BRDF constants and the power table of m (called by
 * shade_material_prepare after validation). */
void brdf_prepare(struct shade_material *m);

#endif /* FIRMWARE_SHADE_BRDF_H */
