/*
 * firmware/shade/phong.c - the classic per-pixel normalized Phong baseline (Phong 1975 with
 * Blinn's H): N += dN, |N|^2 from Q1.15 components, rsqrt by LUT + one Newton step (mulhu, no
 * 32-bit overflow: H16), then N.L and lambda = |N/|N| - H|^2 / 2 from Q1.15 unit components (H12)
 * and the BRDF.
 */
#include "firmware/shade/span.h"

#include "firmware/fixed/fxmath.h"

void
span_phong(struct shade_env *env, const struct shade_span_in *s, uint8_t *rgb)
{
    struct shade_tail tail;
    int32_t n0 = s->n0[0];
    int32_t n1 = s->n0[1];
    int32_t n2 = s->n0[2];
    const int32_t d0 = s->dn[0];
    const int32_t d1 = s->dn[1];
    const int32_t d2 = s->dn[2];
    int32_t l15[3];
    int32_t h15[3];
    int c;
    int j;

    shade_tail_load(&tail, env);
    for (c = 0; c < 3; c++) {
        l15[c] = env->lt->l[c] >> 15;
        h15[c] = env->lt->h[c] >> 15;
    }
    for (j = 0; j < s->w; j++) {
        int32_t sx = n0 >> 15;
        int32_t sy = n1 >> 15;
        int32_t sz = n2 >> 15;
        uint32_t l2 = (uint32_t)(sx * sx) + (uint32_t)(sy * sy) + (uint32_t)(sz * sz);
        q2_30_t d = 0;
        q2_30_t lam = Q30_ONE;

        if (l2 != 0) {
            int hs;
            int32_t r = (int32_t)fx_rsqrt32(l2, &hs);
            /* unit components in Q1.15: mulh(N (Q2.30), r (Q1.31)) is Q.29 times 2^-hs */
            int down = 14 - hs;
            int32_t ux = down >= 0 ? q_mulh(n0, r) >> down : 0;
            int32_t uy = down >= 0 ? q_mulh(n1, r) >> down : 0;
            int32_t uz = down >= 0 ? q_mulh(n2, r) >> down : 0;
            int32_t ex = ux - h15[0];
            int32_t ey = uy - h15[1];
            int32_t ez = uz - h15[2];
            /* |N - H|^2 * 2^30 < 2^32 unless N = -H exactly (then N.H < 0: force lambda = 1).
             * Unsigned products: no overflow UB. */
            uint32_t e2 = (uint32_t)ex * (uint32_t)ex + (uint32_t)ey * (uint32_t)ey +
                          (uint32_t)ez * (uint32_t)ez;

            d = ux * l15[0] + uy * l15[1] + uz * l15[2];
            lam = (e2 < (1u << 29) && ux * h15[0] + uy * h15[1] + uz * h15[2] < 0)
                      ? Q30_ONE
                      : (int32_t)(e2 >> 1);
        }
        shade_tail_pixel(&tail, d, lam, rgb);
        rgb += 3;
        n0 = q_add_wrap(n0, d0);
        n1 = q_add_wrap(n1, d1);
        n2 = q_add_wrap(n2, d2);
    }
}
