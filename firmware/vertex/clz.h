/*
 * firmware/vertex/clz.h - count leading zeros by a byte table: rv32imac has no clz, and
 * q_clz32 (firmware/fixed/q.h) is a five-step search, about 15 instructions; the vertex stage
 * normalizes two values a vertex (W, |n'|^2), both mostly >= 2^24, where this is a compare, a
 * shift and a load. x must not be 0.
 */
#ifndef FIRMWARE_VERTEX_CLZ_H
#define FIRMWARE_VERTEX_CLZ_H

#include <stdint.h>

extern const uint8_t vx_clz8[256];

static inline int
vx_clz32(uint32_t x)
{
    if (x >= (1u << 24)) {
        return vx_clz8[x >> 24];
    }
    if (x >= (1u << 16)) {
        return 8 + vx_clz8[x >> 16];
    }
    if (x >= (1u << 8)) {
        return 16 + vx_clz8[x >> 8];
    }
    return 24 + vx_clz8[x];
}

#endif /* FIRMWARE_VERTEX_CLZ_H */
