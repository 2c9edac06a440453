/*
 * firmware/fixed/q.h - fixed-point scalar types and inline operations (header-only).
 *
 * Owns the Q-format names used by the shading kernels and the few primitive operations whose
 * rounding and overflow behaviour must be identical on rv32 and on the host. Every name says
 * whether it wraps or saturates. Integer only: no float/double anywhere.
 *
 * Formats used across firmware/shade:
 *   q12_4_t   screen coordinates, 4 subpixel bits (+-2048 px), carried in int32
 *   q1_14_t   wire normals (int16, 1.0 = 16384)
 *   q2_30_t   unit vectors, dot products, lambda, BRDF values (1.0 = 2^30, range [-2, 2))
 *   q8_16_t   intensities and their plane increments (levels, 1.0 level = 2^16), wrapping adds
 *   q16_16_t  material parameters (ka, kd, ks, n)
 *   uq9_23_t  per-material colour scale factors used with mulhu (range [0, 512))
 *   uq1_31_t  non-negative unit scalars for mulhu (1.0 = 2^31)
 *   angle_t   angles in turns: 2^32 = 2 pi, wraps modulo a full turn
 * Assumes arithmetic >> on signed values (GCC and Clang); checked below.
 */
#ifndef FIRMWARE_FIXED_Q_H
#define FIRMWARE_FIXED_Q_H

#include <stdint.h>

typedef int32_t q12_4_t;
typedef int16_t q1_14_t;
typedef int32_t q2_30_t;
typedef int32_t q8_16_t;
typedef int32_t q16_16_t;
typedef uint32_t uq9_23_t;
typedef uint32_t uq1_31_t;
typedef uint32_t angle_t;

_Static_assert((-1 >> 1) == -1, "arithmetic right shift of signed values is required");

#define Q30_ONE  ((q2_30_t)1 << 30)
#define Q16_ONE  ((q16_16_t)1 << 16)
#define Q14_ONE  ((int32_t)1 << 14)
#define UQ31_ONE ((uq1_31_t)1 << 31)
#define ANGLE_PI ((angle_t)1 << 31)

/* Constants only, folded at compile time (never on run-time values). */
#define Q16_C(x) ((q16_16_t)((x)*65536.0 + ((x) < 0 ? -0.5 : 0.5)))
#define Q30_C(x) ((q2_30_t)((x)*1073741824.0 + ((x) < 0 ? -0.5 : 0.5)))

/* Two's-complement wrapping add/sub, no undefined behaviour. */
static inline int32_t
q_add_wrap(int32_t a, int32_t b)
{
    return (int32_t)((uint32_t)a + (uint32_t)b);
}

static inline int32_t
q_sub_wrap(int32_t a, int32_t b)
{
    return (int32_t)((uint32_t)a - (uint32_t)b);
}

/* High 32 bits of the signed 64-bit product (rv32: one mulh). Rounds toward -inf. */
static inline int32_t
q_mulh(int32_t a, int32_t b)
{
    return (int32_t)(((int64_t)a * b) >> 32);
}

/* High 32 bits of the unsigned 64-bit product (rv32: one mulhu). Rounds toward zero. */
static inline uint32_t
q_mulhu(uint32_t a, uint32_t b)
{
    return (uint32_t)(((uint64_t)a * b) >> 32);
}

/* Q2.30 product, rounded half up. Precondition: |a*b| < 2 (the result fits). */
static inline q2_30_t
q30_mul(q2_30_t a, q2_30_t b)
{
    return (q2_30_t)(((int64_t)a * b + (1 << 29)) >> 30);
}

/* Q2.30 product, truncated toward -inf (cheaper; used where bias is analysed). */
static inline q2_30_t
q30_mul_floor(q2_30_t a, q2_30_t b)
{
    return (q2_30_t)(((int64_t)a * b) >> 30);
}

/* Dot product of two 3-vectors, the full 64-bit sum (Q4.60 for Q2.30 inputs). Precondition: the
 * sum and each partial sum fit int64 (e.g. one vector unit, |components| <= 2^30). */
static inline int64_t
q_dot3_64(const int32_t a[3], const int32_t b[3])
{
    return (int64_t)a[0] * b[0] + (int64_t)a[1] * b[1] + (int64_t)a[2] * b[2];
}

/* Dot product of two Q2.30 3-vectors in 64 bits, rounded to Q2.30. Precondition: |a.b| < 2. */
static inline q2_30_t
q30_dot3(const int32_t a[3], const int32_t b[3])
{
    int64_t s = (int64_t)a[0] * b[0] + (int64_t)a[1] * b[1] + (int64_t)a[2] * b[2];

    return (q2_30_t)((s + (1 << 29)) >> 30);
}

/* A 64-bit value saturated to the int32 range. */
static inline int32_t
q_sat_i32(int64_t v)
{
    if (v > INT32_MAX) {
        return INT32_MAX;
    }
    if (v < INT32_MIN) {
        return INT32_MIN;
    }
    return (int32_t)v;
}

/* 1 - x for x in Q2.30, saturated to the int32 range (x may be as low as -2). */
static inline q2_30_t
q30_one_minus_sat(q2_30_t x)
{
    return q_sat_i32((int64_t)Q30_ONE - x);
}

/* Clamp to [lo, hi]. */
static inline int32_t
q_clamp(int32_t v, int32_t lo, int32_t hi)
{
    if (v < lo) {
        return lo;
    }
    if (v > hi) {
        return hi;
    }
    return v;
}

/* Q8.16 intensity to an 8-bit level: round half up, saturate to [0, 255].
 * Precondition: v < 2^31 - 2^15 (intensities stay below 2^27 here). One compare when in range. */
static inline uint32_t
q8_16_to_u8_sat(q8_16_t v)
{
    int32_t r = q_add_wrap(v, 1 << 15) >> 16;

    if ((uint32_t)r > 255u) {
        return r < 0 ? 0u : 255u;
    }
    return (uint32_t)r;
}

/* Count leading zeros of a non-zero 32-bit value (rv32imac has no clz: a short loop). */
static inline int
q_clz32(uint32_t v)
{
    int n = 0;

    if (v == 0) {
        return 32;
    }
    if ((v & 0xffff0000u) == 0) {
        n += 16;
        v <<= 16;
    }
    if ((v & 0xff000000u) == 0) {
        n += 8;
        v <<= 8;
    }
    if ((v & 0xf0000000u) == 0) {
        n += 4;
        v <<= 4;
    }
    if ((v & 0xc0000000u) == 0) {
        n += 2;
        v <<= 2;
    }
    if ((v & 0x80000000u) == 0) {
        n += 1;
    }
    return n;
}

static inline int
q_clz64(uint64_t v)
{
    uint32_t hi = (uint32_t)(v >> 32);

    if (hi != 0) {
        return q_clz32(hi);
    }
    return 32 + q_clz32((uint32_t)v);
}

#endif /* FIRMWARE_FIXED_Q_H */
