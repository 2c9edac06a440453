/*
 * firmware/fixed/fxmath.c - integer square roots, rsqrt, normalization, log2/exp2/power, CORDIC.
 *
 * Owns the scalar math that the shading kernels call outside their inner loops (per vertex, per
 * span, per material). Accuracy figures are in fxmath.h; the constants are in tables.c.
 */
#include "firmware/fixed/fxmath.h"

#include "firmware/fixed/tables.h"

/* The UQ2.30 mantissa m = (x << *s) / 2^62 of x != 0, in [1, 4), with *s the even normalizing
 * shift (so a square root halves it exactly): the one normalization the 64-bit roots share. */
static inline uint32_t
mantissa_q2_30(uint64_t x, int *s)
{
    *s = q_clz64(x) & ~1;
    return (uint32_t)((x << *s) >> 32);
}

uint32_t
fx_isqrt32(uint32_t x)
{
    uint32_t res = 0;
    uint32_t bit = 1u << 30;

    while (bit > x) {
        bit >>= 2;
    }
    while (bit != 0) {
        if (x >= res + bit) {
            x -= res + bit;
            res = (res >> 1) + bit;
        } else {
            res >>= 1;
        }
        bit >>= 2;
    }
    return res;
}

uint32_t
fx_isqrt64(uint64_t x)
{
    uint32_t r;
    uint32_t v;
    int sh;
    int k;

    if (x < (1ull << 32)) {
        return fx_isqrt32((uint32_t)x);
    }
    /* sqrt(x) = x * rsqrt(x) = (x >> k) * r >> (sh - k), with x >> k holding 32 bits. */
    r = fx_rsqrt64(x, 2, &sh);
    k = 32 - q_clz64(x);
    v = (uint32_t)((((x >> k) * (uint64_t)r) >> (sh - k)));
    /* The estimate is within a few units; fix up to the exact floor. */
    while ((uint64_t)v * v > x) {
        v--;
    }
    while (v != 0xffffffffu && (uint64_t)(v + 1) * (v + 1) <= x) {
        v++;
    }
    return v;
}

uint64_t
fx_sqrt_q60_up(uint64_t x)
{
    int s;
    int hs;
    uint32_t m;
    uint64_t v;

    if (x == 0) {
        return 0;
    }
    m = mantissa_q2_30(x, &s); /* in [2^30, 2^32): fx_rsqrt32's half shift is 0 */
    v = ((uint64_t)m * fx_rsqrt32(m, &hs)) >> (30 + s / 2);
    return v + (v >> 13) + 2; /* fx_rsqrt32 is within 2^-15; the shift floors (<= 1) */
}

uint32_t
fx_rsqrt64(uint64_t x, int newton, int *shift)
{
    int s;
    uint32_t m30;
    uint32_t r;
    int i;

    if (x == 0) {
        *shift = 0;
        return 0;
    }
    m30 = mantissa_q2_30(x, &s);
    r = fx_rsqrt_lut[(m30 >> 24) - 64]; /* UQ1.31, top 8 bits in [64, 256) */
    for (i = 0; i < newton; i++) {
        /* r' = r * (3 - m r^2) / 2, every product in 64 bits (H16). */
        uint64_t r2 = ((uint64_t)r * r) >> 31;   /* UQ1.31 (<= 2^31) */
        uint64_t t = ((uint64_t)m30 * r2) >> 30; /* m r^2, UQ1.31, about 2^31 */
        uint64_t f = (3ull << 31) - t;           /* UQ2.31, about 2^32 */
        uint64_t rn = ((uint64_t)r * f + (1ull << 31)) >> 32;

        r = rn > 0x80000000u ? 0x80000000u : (uint32_t)rn;
    }
    *shift = 62 - s / 2;
    return r;
}

int
fx_normalize3(const int32_t v[3], int32_t out[3])
{
    uint64_t l2 = 0;
    uint32_t r;
    int sh;
    int i;

    for (i = 0; i < 3; i++) {
        l2 += (uint64_t)((int64_t)v[i] * v[i]);
    }
    if (l2 == 0) {
        out[0] = out[1] = out[2] = 0;
        return -1;
    }
    r = fx_rsqrt64(l2, 2, &sh);
    /* out = v * r * 2^-sh * 2^30; v * r fits int64 (|v| < 2^31, r <= 2^31). */
    for (i = 0; i < 3; i++) {
        int64_t p = (int64_t)v[i] * (int64_t)r;
        int down = sh - 30;

        if (down > 0) {
            p = (p + ((int64_t)1 << (down - 1))) >> down;
        } else {
            p <<= -down;
        }
        out[i] = (int32_t)(p > Q30_ONE ? Q30_ONE : (p < -Q30_ONE ? -Q30_ONE : p));
    }
    return 0;
}

uint32_t
fx_neglog2_q30(q2_30_t x)
{
    uint32_t m;
    uint32_t ip;
    uint32_t frac = 0;
    int i;

    if (x <= 0) {
        return 31u << 27;
    }
    if (x >= Q30_ONE) {
        return 0;
    }
    /* x = m * 2^-ip with m in [1, 2) as UQ1.30 (m >= 2^30). */
    ip = (uint32_t)q_clz32((uint32_t)x) - 1u;
    m = (uint32_t)x << ip;
    /* log2(m) in [0, 1) bit by bit: square, and when m >= 2 emit a 1 and halve. */
    for (i = 1; i <= 27; i++) {
        uint64_t sq = ((uint64_t)m * m + (1u << 29)) >> 30;

        if (sq >= (2ull << 30)) {
            sq >>= 1;
            frac |= 1u << (27 - i);
        }
        m = (uint32_t)sq;
    }
    /* -log2 x = ip - log2 m */
    return (ip << 27) - frac;
}

q2_30_t
fx_exp2neg_q30(uint32_t v)
{
    uint32_t ip = v >> 27;
    uint32_t f = v & ((1u << 27) - 1u);
    uint64_t acc = (uint64_t)Q30_ONE;
    int k;

    if (ip >= 31) {
        return 0;
    }
    for (k = 1; k <= 27; k++) {
        if (f & (1u << (27 - k))) {
            acc = (acc * fx_exp2_neg_lut[k - 1] + (1u << 29)) >> 30;
        }
    }
    return (q2_30_t)((acc + ((1ull << ip) >> 1)) >> ip);
}

q2_30_t
fx_pow_q30(q2_30_t x, q16_16_t n)
{
    if (x <= 0) {
        return n == 0 ? Q30_ONE : 0;
    }
    if (x >= Q30_ONE || n == 0) {
        return Q30_ONE;
    }
    if ((n & 0xffff) == 0) {
        /* Integer n: square-and-multiply, rounded products (about 2 log2 n products). */
        uint32_t e = (uint32_t)n >> 16;
        uint64_t base = (uint64_t)x;
        uint64_t acc = (uint64_t)Q30_ONE;

        while (e != 0) {
            if (e & 1u) {
                acc = (acc * base + (1u << 29)) >> 30;
            }
            e >>= 1;
            if (e != 0) {
                base = (base * base + (1u << 29)) >> 30;
            }
        }
        return (q2_30_t)acc;
    }
    {
        /* n * (-log2 x): UQ16.16 * UQ5.27 >> 16 = UQ.27; saturate into exp2's "zero" range. */
        uint64_t v = ((uint64_t)(uint32_t)n * fx_neglog2_q30(x) + (1u << 15)) >> 16;

        return fx_exp2neg_q30(v >= (31ull << 27) ? (31u << 27) : (uint32_t)v);
    }
}

angle_t
fx_atan2(int32_t y, int32_t x)
{
    int64_t xx = x;
    int64_t yy = y;
    uint32_t z = 0;
    int32_t xi;
    int32_t yi;
    int sh;
    int i;
    uint64_t mx;

    if (x == 0 && y == 0) {
        return 0;
    }
    /* Rotate into the right half plane (exact). */
    if (xx < 0) {
        xx = -xx;
        yy = -yy;
        z = ANGLE_PI;
    }
    /* Scale so max(|x|, |y|) lies in [2^28, 2^29): room for the CORDIC gain (1.65) and sqrt 2. */
    mx = (uint64_t)(xx > (yy < 0 ? -yy : yy) ? xx : (yy < 0 ? -yy : yy));
    sh = q_clz64(mx) - 35;
    if (sh >= 0) {
        xx *= (int64_t)1 << sh; /* multiply: a left shift of a negative is UB */
        yy *= (int64_t)1 << sh;
    } else {
        xx >>= -sh;
        yy >>= -sh;
    }
    xi = (int32_t)xx;
    yi = (int32_t)yy;
    for (i = 0; i < FX_CORDIC_ITERS; i++) {
        int32_t xs = xi >> i;
        int32_t ys = yi >> i;

        if (yi > 0) {
            xi += ys;
            yi -= xs;
            z += fx_cordic_atan[i];
        } else if (yi < 0) {
            xi -= ys;
            yi += xs;
            z -= fx_cordic_atan[i];
        } else {
            break;
        }
    }
    return z;
}

void
fx_sincos(angle_t a, q2_30_t *s, q2_30_t *c)
{
    /* Quadrant, nearest table node (1024 per quadrant) and a residual |delta| <= 3.8e-4 rad:
     * sin(t + d) = sin t cos d + cos t sin d, with cos d = 1 - d^2/2 and sin d = d - d^3/6
     * (the next terms are below 2^-40). */
    uint32_t quad = a >> 30;
    uint32_t t = a & ((1u << 30) - 1u);
    uint32_t idx = (t + (1u << 19)) >> 20;
    int32_t r = (int32_t)(t - (idx << 20));
    int64_t d = ((int64_t)r * FX_TWO_PI_Q30 + (1ll << 31)) >> 32; /* Q2.30 radians */
    int64_t d2 = (d * d) >> 30;
    int64_t sd = d - ((d2 * d) >> 30) / 6;
    int64_t cd = Q30_ONE - (d2 >> 1);
    int64_t s0 = fx_cos_lut[FX_COS_LUT_SIZE - idx];
    int64_t c0 = fx_cos_lut[idx];
    int32_t sv = (int32_t)((s0 * cd + c0 * sd + (1 << 29)) >> 30);
    int32_t cv = (int32_t)((c0 * cd - s0 * sd + (1 << 29)) >> 30);

    switch (quad) {
    case 0:
        *s = sv;
        *c = cv;
        break;
    case 1:
        *s = cv;
        *c = -sv;
        break;
    case 2:
        *s = -sv;
        *c = -cv;
        break;
    default:
        *s = -cv;
        *c = sv;
        break;
    }
}
