/*
 * firmware/shade/gouraud_sw.c - Gouraud spans on the CPU (docs/METHODS.md 1): constant increments,
 * wrapping Q8.16 adds, truncate-and-clamp output exactly as the rasterizer's TRI does (the
 * half-LSB rounding is carried in the start value), so gouraud-sw equals gouraud bit for bit.
 */
#include "firmware/shade/span.h"

static inline uint8_t
trunc_u8_sat(int32_t v)
{
    int32_t r = v >> 16;

    return (uint8_t)(r < 0 ? 0 : (r > 255 ? 255 : r));
}

void
span_gouraud(const q8_16_t i0[3], const q8_16_t di[3], int w, uint8_t *rgb)
{
    int32_t r = i0[0];
    int32_t g = i0[1];
    int32_t b = i0[2];
    int j;

    for (j = 0; j < w; j++) {
        rgb[0] = trunc_u8_sat(r);
        rgb[1] = trunc_u8_sat(g);
        rgb[2] = trunc_u8_sat(b);
        rgb += 3;
        r = q_add_wrap(r, di[0]);
        g = q_add_wrap(g, di[1]);
        b = q_add_wrap(b, di[2]);
    }
}
