/*
 * firmware/vertex/transform.c - positions and normals from model to view space (vertex.h).
 *
 * Position: view_i = t_i + round(sum_j m_ij p_j / 2^30), in int64: |m| < 2^31, |p| < 2^29, so
 * each product is < 2^60 and the sum < 2^62; vx_view_prepare checked |view| <= VX_VIEW_MAX over
 * the mesh's bounding box, so the result fits int32 with room for the clip planes.
 * Normal: n' = nm n with the Q2.30 normal matrix (entries < 2^30) and the Q1.14 normal (|n_j|
 * <= 2^14): products < 2^44, the sum in int64 (Q.44); then renormalized to Q1.14 through
 * fx_rsqrt32 (relative error < 2^-15: half an ulp of Q1.14) and rounded: within 1 ulp of the
 * exact unit vector (tests/vertex/test_vertex.c measures it).
 */
#include "firmware/fixed/fxmath.h"
#include "firmware/vertex/stage.h"

void
vx_transform_pos(const struct vx_view *v, const int32_t p[3], int32_t out[3])
{
    int32_t x = p[0], y = p[1], z = p[2];

    for (int i = 0; i < 3; i++) {
        int64_t s = (int64_t)v->m[i][0] * x + (int64_t)v->m[i][1] * y + (int64_t)v->m[i][2] * z;

        out[i] = v->t[i] + (int32_t)((s + ((int64_t)1 << 29)) >> 30);
    }
}

void
vx_transform_nrm(const struct vx_view *v, const int16_t n[3], int16_t out[3])
{
    int32_t a[3];
    uint64_t l2;
    uint32_t top, r;
    int s, hs, sh;

    for (int i = 0; i < 3; i++) {
        /* Q.44 sum < 3 2^44, kept as Q.28 in int32 (the truncation is 2^-16 of an ulp) */
        int64_t d = (int64_t)v->nm[i][0] * n[0] + (int64_t)v->nm[i][1] * n[1] +
                    (int64_t)v->nm[i][2] * n[2];

        a[i] = (int32_t)(d >> 16);
    }
    l2 = (uint64_t)((int64_t)a[0] * a[0]) + (uint64_t)((int64_t)a[1] * a[1]) +
         (uint64_t)((int64_t)a[2] * a[2]);
    if (l2 == 0) {
        out[0] = out[1] = 0;
        out[2] = -Q14_ONE;
        return;
    }
    /* l2 = top 2^(32 - s) with top in [2^30, 2^32): 1/sqrt(l2) = r 2^-31 2^-(31 - s/2) */
    s = q_clz64(l2) & ~1;
    top = (uint32_t)((l2 << s) >> 32);
    r = fx_rsqrt32(top, &hs); /* hs == 0: top is normalized */
    sh = 48 - s / 2;          /* a r 2^(14 - 62 + s/2); l2 < 2^62 so s >= 2: sh in [17, 47] */
    for (int i = 0; i < 3; i++) {
        int64_t q = ((int64_t)a[i] * r + ((int64_t)1 << (sh - 1))) >> sh;

        out[i] = (int16_t)(q > Q14_ONE ? Q14_ONE : (q < -Q14_ONE ? -Q14_ONE : q));
    }
}
