/*
 * firmware/vertex/transform.c - the wide path of the normal transform (transform.h): n' = nm n
 * in int64 (Q.44, < 3 2^44), |n'|^2 in uint64, fx_rsqrt32 on its top 32 bits, so any non-zero
 * n' is renormalized to within 1 ulp of Q1.14, however short the normal matrix makes it.
 */
#include "firmware/vertex/transform.h"

void
vx_transform_nrm_wide(const struct vx_view *v, const int16_t n[3], int16_t out[3])
{
    int32_t a[3];
    uint64_t l2;
    uint32_t top, r;
    int s, hs, sh;

    for (int i = 0; i < 3; i++) {
        int64_t d = (int64_t)v->nm[i][0] * n[0] + (int64_t)v->nm[i][1] * n[1] +
                    (int64_t)v->nm[i][2] * n[2];

        a[i] = (int32_t)(d >> 16); /* Q.28 */
    }
    l2 = (uint64_t)((int64_t)a[0] * a[0]) + (uint64_t)((int64_t)a[1] * a[1]) +
         (uint64_t)((int64_t)a[2] * a[2]);
    if (l2 == 0) {
        out[0] = out[1] = 0;
        out[2] = -Q14_ONE;
        return;
    }
    /* l2 = top 2^(32 - s), top in [2^30, 2^32): 1/sqrt(l2) = r 2^-31 2^-(31 - s/2) */
    s = q_clz64(l2) & ~1;
    top = (uint32_t)((l2 << s) >> 32);
    r = fx_rsqrt32(top, &hs); /* hs == 0: top is normalized */
    sh = 48 - s / 2;          /* a r 2^(14 - 62 + s/2); l2 < 2^60 so s >= 4: sh in [17, 46] */
    for (int i = 0; i < 3; i++) {
        out[i] = vx_q14_clamp(
            (int32_t)(((int64_t)a[i] * r + ((int64_t)1 << (sh - 1))) >> sh));
    }
}
