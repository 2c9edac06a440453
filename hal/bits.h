/*
 * hal/bits.h: bit and field helpers (BIT, GENMASK, FIELD_PREP, FIELD_GET, FIELD_MAX).
 *
 * Fields are named by their mask only (Linux style): FIELD_PREP(MASK, v) shifts v into place,
 * FIELD_GET(MASK, reg) extracts it. Masks must be constants with at least one bit set.
 */
#ifndef HAL_BITS_H
#define HAL_BITS_H

#include <stdint.h>

#define BIT(n)           ((uint32_t)1u << (n))
#define GENMASK(hi, lo)  ((uint32_t)((~(uint32_t)0 >> (31u - (hi))) & (~(uint32_t)0 << (lo))))
#define FIELD_SHIFT(m)   ((uint32_t)__builtin_ctz(m))
#define FIELD_PREP(m, v) (((uint32_t)(v) << FIELD_SHIFT(m)) & (uint32_t)(m))
#define FIELD_GET(m, r)  (((uint32_t)(r) & (uint32_t)(m)) >> FIELD_SHIFT(m))
#define FIELD_MAX(m)     ((uint32_t)(m) >> FIELD_SHIFT(m))

#define HAL_MUST_CHECK   __attribute__((warn_unused_result))
#define ARRAY_SIZE(a)    (sizeof(a) / sizeof((a)[0]))

#endif /* HAL_BITS_H */
