/*
 * firmware/shade/phong.c - the classic per-pixel normalized Phong baseline (Phong 1975 with
 * Blinn's H): N += dN, |N|^2 from Q1.15 components, rsqrt by LUT + one Newton step in 64 bits
 * (H16), then N.L and lambda = |N/|N| - H|^2 / 2 from Q1.15 unit components (H12) and the BRDF.
 */
#include "firmware/shade/span.h"

#include "firmware/fixed/fxmath.h"

void
span_phong(struct shade_env *env, const struct shade_span_in *s, uint8_t *rgb)
{
    const struct shade_material *m = env->m;
    int32_t l15[3];
    int32_t h15[3];
    int32_t n[3];
    int c;
    int j;

    for (c = 0; c < 3; c++) {
        l15[c] = env->lt->l[c] >> 15;
        h15[c] = env->lt->h[c] >> 15;
        n[c] = s->n0[c];
    }
    for (j = 0; j < s->w; j++) {
        int32_t sx = n[0] >> 15;
        int32_t sy = n[1] >> 15;
        int32_t sz = n[2] >> 15;
        uint32_t l2 = (uint32_t)(sx * sx) + (uint32_t)(sy * sy) + (uint32_t)(sz * sz);
        q8_16_t out[3];
        q2_30_t d = 0;
        q2_30_t lam = Q30_ONE;

        if (l2 != 0) {
            int sh;
            uint32_t r = fx_rsqrt64(l2, 1, &sh);
            int down = sh - 15;    /* s * r * 2^-sh is the unit component; keep Q1.15 */
            int32_t ux = (int32_t)(((int64_t)sx * r) >> down);
            int32_t uy = (int32_t)(((int64_t)sy * r) >> down);
            int32_t uz = (int32_t)(((int64_t)sz * r) >> down);
            int32_t ex = ux - h15[0];
            int32_t ey = uy - h15[1];
            int32_t ez = uz - h15[2];

            d = ux * l15[0] + uy * l15[1] + uz * l15[2];
            /* |N - H|^2 * 2^30 < 2^32 unless N = -H exactly (then N.L and N.H are
             * both non-positive: force lambda = 1). Unsigned products: no overflow UB. */
            uint32_t e2 = (uint32_t)ex * (uint32_t)ex + (uint32_t)ey * (uint32_t)ey +
                          (uint32_t)ez * (uint32_t)ez;

            lam = (e2 < (1u << 29) && ux * h15[0] + uy * h15[1] + uz * h15[2] < 0)
                      ? Q30_ONE
                      : (int32_t)(e2 >> 1);
        }
        shade_combine(m, d, brdf_spec(m, env->brdf, lam), out);
        span_put(rgb, out);
        rgb += 3;
        for (c = 0; c < 3; c++) {
            n[c] = q_add_wrap(n[c], s->dn[c]);
        }
    }
}
