/*
 * firmware/fixed/tables.h - constant tables behind firmware/fixed/fxmath.c and the cos^k BRDF.
 *
 * Each table's exact definition is written next to it in tables.c and re-checked in double by
 * tests/shade/test_fixed.c. Indices into these tables are always clamped by their users (H20).
 */
#ifndef FIRMWARE_FIXED_TABLES_H
#define FIRMWARE_FIXED_TABLES_H

#include <stdint.h>

#define FX_CORDIC_ITERS   32
#define FX_RSQRT_LUT_SIZE 192 /* mantissa m in [1, 4) in steps of 1/64 */
#define FX_EXP2_BITS      30
#define FX_COS_LUT_BITS   10
#define FX_COS_LUT_SIZE   (1 << FX_COS_LUT_BITS) /* cos over [0, pi/2], plus one guard entry */

extern const uint32_t fx_cordic_atan[FX_CORDIC_ITERS];
extern const uint32_t fx_rsqrt_lut[FX_RSQRT_LUT_SIZE];
extern const uint32_t fx_exp2_neg_lut[FX_EXP2_BITS];
extern const int32_t fx_cos_lut[FX_COS_LUT_SIZE + 1];

#endif /* FIRMWARE_FIXED_TABLES_H */
