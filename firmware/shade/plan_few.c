/*
 * firmware/shade/plan_few.c - the few-pixel path's barycentric normal (plan_few.h), out of line
 * as it has always been compiled (two calls a triangle).
 */
#include "firmware/shade/plan_few.h"

void
plan_few_normal(const struct setup_tri *t, const int32_t nv[3][3], const int32_t e[3], int32_t n[3])
{
    /* (sum recip) >> sh with sh = rshift - 12 = bits(d) + 15 in [16, 31] (d < 2^16): the two
     * words of the product, shifted as 32-bit words */
    unsigned sh = t->rshift - 12;
    int c;

    for (c = 0; c < 3; c++) {
        int32_t sum = e[0] * nv[0][c] + e[1] * nv[1][c] + e[2] * nv[2][c];
        int64_t p = (int64_t)sum * t->recip;

        n[c] = (int32_t)((uint32_t)(p >> 32) << (32 - sh) | (uint32_t)p >> sh);
    }
}
