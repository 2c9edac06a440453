/*
 * firmware/fixed/fxmath.h - integer square roots, reciprocal square root, normalization,
 * log2/exp2/power and CORDIC angles, all integer-only and bit-identical on rv32 and the host.
 *
 * Accuracy (measured by tests/shade/test_fixed.c against double, over random and edge inputs;
 * the normalize and sincos bounds are measured worsts plus margin, not proofs: over 512 seeds of
 * the test (TEST_SEED=0..511, 100 k vectors, 20 k H16 normals and 50 k angles each) the worst were
 * 2.21 ulp (normalize, TEST_SEED=386), 2.07 (H16 normals, 67) and 2.11 (sincos, 26)):
 *
 *   function                  bound
 *   fx_isqrt32/fx_isqrt64     exact floor(sqrt(x))
 *   fx_rsqrt64 (2 Newton)     relative error < 2^-29;  (1 Newton) < 2^-15
 *   fx_normalize3             each component within 2.5 ulp of Q2.30 of the exact unit vector
 *   fx_pow_q30                |error| <= 2e-6 absolute (0.0005 level) on [0, 1],
 *                             for n in [1, 1000] (Q16.16 n)
 *   fx_atan2                  |error| <= 64 turns-ulp (2^-32 turn) ~ 1e-7 rad
 *   fx_sincos                 |error| <= 2.5 ulp of Q2.30 (1025-entry cos table + Taylor residual)
 */
#ifndef FIRMWARE_FIXED_FXMATH_H
#define FIRMWARE_FIXED_FXMATH_H

#include <stdint.h>

#include "firmware/fixed/q.h"
#include "firmware/fixed/tables.h"

/* 2 pi in Q2.30 as a 64-bit constant: round(2 pi * 2^30). */
#define FX_TWO_PI_Q30 6746518852ll

/* floor(sqrt(x)). */
uint32_t fx_isqrt32(uint32_t x);
uint32_t fx_isqrt64(uint64_t x);

/* sqrt of a Q.60 value in Q.30 (i.e. of x itself), rounded up: sqrt(x) <= result <= sqrt(x)
 * (1 + 2^-12) + 3, from fx_rsqrt32 (no Newton step in 64 bits, no fix-up loop: the bounds'
 * square roots in the adaptive plan, where an upper bound is what is needed). */
uint64_t fx_sqrt_q60_up(uint64_t x);

/*
 * Reciprocal square root of x > 0 from a 192-entry LUT on the normalized mantissa plus `newton`
 * (1 or 2) Newton steps computed in 64 bits (docs/METHODS.md H16: r*(3 - m*r^2) overflows int32).
 * Returns r (UQ1.31, in (0.5, 1]) and *shift such that 1/sqrt(x) = r * 2^-(*shift).
 * x == 0 returns 0 with *shift = 0 (callers check for zero first).
 */
uint32_t fx_rsqrt64(uint64_t x, int newton, int *shift);

/*
 * 32-bit reciprocal square root for the per-pixel loops: x > 0 (UQ2.30 |N|^2 or any scale).
 * LUT + one Newton step in 32-bit mulhu arithmetic (each product's high word, so no overflow;
 * H16). Returns r (UQ1.31, < 2^31) and *half_shift = s/2 with 1/sqrt(x / 2^30) = r 2^(s/2) / 2^31.
 * Relative error < 2^-15 (tests/shade/test_fixed.c). fx_rsqrt32_norm is the same for a
 * mantissa already in [2^30, 2^32) (UQ2.30 in [1, 4), half shift 0), for callers that know its
 * normalization (firmware/vertex).
 */
static inline uint32_t
fx_rsqrt32_norm(uint32_t m)
{
    uint32_t r = fx_rsqrt_lut[(m >> 24) - 64]; /* UQ1.31 */
    uint32_t t = q_mulhu(m, q_mulhu(r, r));    /* m r^2, UQ4.28 */

    r = q_mulhu(r, (3u << 28) - t) << 3; /* r (3 - m r^2) / 2, UQ1.31 */
    return r > 0x7fffffffu ? 0x7fffffffu : r;
}

static inline uint32_t
fx_rsqrt32(uint32_t x, int *half_shift)
{
    int s = q_clz32(x) & ~1;

    *half_shift = s >> 1;
    return fx_rsqrt32_norm(x << s); /* UQ2.30 mantissa in [1, 4) */
}

/*
 * Normalize v (any scale, |v_i| < 2^31) to a Q2.30 unit vector in out.
 * Returns 0, or -1 when v is the zero vector (out is then left as (0, 0, 0)).
 */
int fx_normalize3(const int32_t v[3], int32_t out[3]);

/* -log2(x) for x in (0, 1] Q2.30, as UQ5.27 (x <= 0 returns 31 << 27, i.e. "zero"). */
uint32_t fx_neglog2_q30(q2_30_t x);

/* 2^(-v) for v >= 0 in UQ5.27, as Q2.30 (0 once v >= 31). */
q2_30_t fx_exp2neg_q30(uint32_t v);

/*
 * x^n for x in [0, 1] Q2.30 and n >= 0 in Q16.16. Integer n: exponentiation by squaring with
 * rounded Q2.30 products; otherwise exp2(-n * -log2 x). Out-of-range x is clamped to [0, 1].
 */
q2_30_t fx_pow_q30(q2_30_t x, q16_16_t n);

/* atan2(y, x) in turns (2^32 = 2 pi), in [0, 2 pi); atan2(0, 0) = 0. */
angle_t fx_atan2(int32_t y, int32_t x);

/* sin and cos of an angle in turns, Q2.30. */
void fx_sincos(angle_t a, q2_30_t *s, q2_30_t *c);

#endif /* FIRMWARE_FIXED_FXMATH_H */
