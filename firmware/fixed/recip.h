/*
 * firmware/fixed/recip.h - integer reciprocal of a normalized 32-bit value (header-only).
 *
 * fx_recip63(m) ~= 2^63 / m for m in [2^31, 2^32), without a 64-bit division: a 16-bit estimate
 * from one 32-bit divu (relative error < 2^-15), then one Newton step
 * r += r (2^63 - m r) / 2^63, which squares the error. Result in (2^31, 2^32 - 1]; relative
 * error below 2^-29 (tests/vertex/test_vertex.c checks it over the whole range). A value x > 0
 * of any size is normalized first: s = clz(x), m = x << s, then 1 / x = fx_recip63(m) 2^(s-63).
 * Integer only, bit-identical on rv32 and the host.
 */
#ifndef FIRMWARE_FIXED_RECIP_H
#define FIRMWARE_FIXED_RECIP_H

#include <stdint.h>

#include "firmware/fixed/q.h"

static inline uint32_t
fx_recip63(uint32_t m)
{
    uint32_t r0 = (0xffffffffu / (m >> 16)) << 15; /* 2^63 / m within 2^-15 */
    /* e = 2^63 - m r0, |e| <= 2^48, so e / 2^18 fits int32: it is -(m r0 / 2^18) modulo 2^32
     * (2^63 / 2^18 is 0 there), from the two words of m r0 (the floor costs 2^-30 of r0) */
    uint32_t lo = m * r0, hi = q_mulhu(m, r0);
    int32_t e = (int32_t)(0u - ((hi << 14) | (lo >> 18)));
    /* r0 e / 2^63 = (e r0 / 2^32) / 2^13: one mulhsu */
    int32_t step = (int32_t)(((int64_t)e * (int64_t)(uint64_t)r0) >> 32) >> 13;
    uint32_t r = r0 + (uint32_t)step;

    /* 2^63 / m <= 2^32 - 1 / 2 except at m = 2^31: a positive step that wraps saturates */
    return step > 0 && r < r0 ? 0xffffffffu : r;
}

#endif /* FIRMWARE_FIXED_RECIP_H */
