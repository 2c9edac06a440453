/*
 * firmware/shade/brdf.h - the specular functions (METHODS.md 5, 6, 7, 12), evaluated from
 * lambda = |N - H|^2 / 2 (Q2.30, = 1 - cos gamma for unit N), returning a value in [0, 1] Q2.30.
 *
 * Formats and ranges: lambda in [0, 2] Q2.30 (>= 1 means N.H <= 0 and gives 0); material
 * constants from shade_material_prepare. Every table index is clamped (H20); negative
 * intermediate values are clamped to 0 before any power or table (H17).
 *
 * Function-space max abs error over gamma in [0, pi/2], peak 1, MEASURED by
 * tests/shade/test_brdf.c (the approximation's own error plus this fixed-point datapath), in
 * percent of the peak, n = 1 / 1.5 / 2 / 10 / 100 / 1000:
 *   exact        <= 0.0002 %  all n
 *   table        <= 0.006 %   all n (512 entries over u = n lambda in [0, min(n, 16)], linear)
 *   cosk         see test output; METHODS 5: <= 3.25 % for n >= 2 (k = 3), 0 at n = 1 (k = 1)
 *   schlick      9.0 % (n = 2) .. 20.3 % (n = 1000), as METHODS 6
 *   schlick-mod  METHODS 6 table (s = 2): 9.0 % (2), 9.0 % (10), 1.4 % (100), 0.18 % (1000)
 *   poly2        METHODS 7: about 7 % for large n (universal kappa 2.81)
 *   poly3        METHODS 7: 14.5 % (2), 3.6 % (10), 1.9 % (100), 1.8 % (1000)
 *   lyon         q = floor(log2 n): 0 at n = 1, 2; <= 6.3 % (n = 3), <= 1.7 % for n >= 8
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
        return lut[SHADE_POW_LUT_SIZE];             /* clamp, never wrap (H20) */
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
            return lambda < 0 ? Q30_ONE : 0;         /* rounding below 0, or N.H <= 0 */
        }
        return brdf_spec_table(m, lambda);
    }
    return brdf_spec_other(m, b, lambda);
}

/* Internal: fill the per-BRDF constants and the power table of m (called by
 * shade_material_prepare after validation). */
void brdf_prepare(struct shade_material *m);

#endif /* FIRMWARE_SHADE_BRDF_H */
