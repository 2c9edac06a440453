/*
 * firmware/fixed/recip.h - integer reciprocal of a normalized 32-bit value (header-only).
 *
 * fx_recip63(m) ~= 2^63 / m for m in [2^31, 2^32), without a 64-bit division: a 16-bit estimate
 * from one 32-bit divu (relative error < 2^-15), then one Newton step
 * r += r (2^63 - m r) / 2^63, which squares the error. Result in (2^31, 2^32]; relative error
 * below 2^-29 (tests/vertex/test_vertex.c checks it against an exact 128-bit quotient over the
 * whole range). A value x > 0 of any size is normalized first: s = clz(x), m = x << s, then
 * 1 / x = fx_recip63(m) * 2^(s - 63). Integer only, bit-identical on rv32 and the host.
 */
#ifndef FIRMWARE_FIXED_RECIP_H
#define FIRMWARE_FIXED_RECIP_H

#include <stdint.h>

static inline uint32_t
fx_recip63(uint32_t m)
{
    uint32_t r0 = (0xffffffffu / (m >> 16)) << 15; /* 2^63 / m within 2^-15 */
    /* 2^63 - m r0, |e| <= 2^48: modulo 2^64 then read as signed */
    int64_t e = (int64_t)(((uint64_t)1 << 63) - (uint64_t)m * r0);
    int64_t r = (int64_t)r0 + (((int64_t)r0 * (int32_t)(e >> 18)) >> 45);

    return r > 0xffffffff ? 0xffffffffu : (uint32_t)r;
}

#endif /* FIRMWARE_FIXED_RECIP_H */
