/*
 * firmware/vertex/transform.h - positions and normals from model to view space, inline: the
 * per-vertex stage (vertex.h has the formats; transform.c the rare wide path).
 *
 * Position: x and y are three high words each, view_i = t_i + 1 + sum_j mulh(m_ij, 4 p_j)
 * (the 1 is folded into vx_view.tb)
 * (|p| < 2^29 so 4 p fits; each high word is floor(m_ij p_j / 2^30), so the sum is within 2
 * units of the exact value: at least W >= VX_NEAR_MIN units away, that is under focal 2 / W px).
 * W (z) is exact and rounded in int64 (each product < 2^60, the sum < 2^62): the depth depends
 * on it most. vx_view_prepare checked |view| <= VX_VIEW_MAX over the mesh's bounding box.
 * Normal: n' = nm n with the Q2.30 normal matrix (entries < 2^30) and the Q1.14 normal as Q1.30:
 * three high words a row, Q.28, |n'| < 3 2^28; |n'|^2 from high words (Q.24, < 2^28); when
 * |n'|^2 >= 2^20 (the normal matrix's scale, [1/2, 1), times a stretch of at most 2 in that
 * direction), 1/|n'| by fx_rsqrt32 (relative error < 2^-15: half an ulp of Q1.14) and the
 * rounded product: within 1 ulp of the exact unit vector (tests/vertex/test_vertex.c measures
 * it). Shorter n' (a strongly non-uniform scale) take vx_transform_nrm_wide, in int64.
 */
#ifndef FIRMWARE_VERTEX_TRANSFORM_H
#define FIRMWARE_VERTEX_TRANSFORM_H

#include "firmware/fixed/fxmath.h"
#include "firmware/vertex/clz.h"
#include "firmware/vertex/vertex.h"

#define VX_NRM_FAST_MIN (1u << 20) /* |n'|^2 in Q.24 below which the wide path runs */

static inline __attribute__((always_inline)) void
vx_transform_pos(const struct vx_view *v, const int32_t p[3], int32_t out[3])
{
    int32_t x4 = p[0] * 4, y4 = p[1] * 4, z4 = p[2] * 4;
    int64_t s = (int64_t)v->m[2][0] * p[0] + (int64_t)v->m[2][1] * p[1] +
                (int64_t)v->m[2][2] * p[2];

    out[0] = v->tb[0] + q_mulh(v->m[0][0], x4) + q_mulh(v->m[0][1], y4) +
             q_mulh(v->m[0][2], z4);
    out[1] = v->tb[1] + q_mulh(v->m[1][0], x4) + q_mulh(v->m[1][1], y4) +
             q_mulh(v->m[1][2], z4);
    /* round(s / 2^30) = floor(s / 2^30) + bit 29 of s */
    out[2] = v->t[2] + (int32_t)(s >> 30) + (int32_t)(((uint32_t)s >> 29) & 1u);
}

/* The normal in int64 throughout (any n' but zero; (0, 0, -1), facing the viewer, for zero). */
void vx_transform_nrm_wide(const struct vx_view *v, const int16_t n[3], int16_t out[3]);

static inline int16_t
vx_q14_clamp(int32_t q)
{
    return (int16_t)(q > Q14_ONE ? Q14_ONE : (q < -Q14_ONE ? -Q14_ONE : q));
}

static inline __attribute__((always_inline)) void
vx_transform_nrm(const struct vx_view *v, const int16_t n[3], int16_t out[3])
{
    int32_t n0 = n[0] * 65536, n1 = n[1] * 65536, n2 = n[2] * 65536;
    int32_t a0 = q_mulh(v->nm[0][0], n0) + q_mulh(v->nm[0][1], n1) + q_mulh(v->nm[0][2], n2);
    int32_t a1 = q_mulh(v->nm[1][0], n0) + q_mulh(v->nm[1][1], n1) + q_mulh(v->nm[1][2], n2);
    int32_t a2 = q_mulh(v->nm[2][0], n0) + q_mulh(v->nm[2][1], n1) + q_mulh(v->nm[2][2], n2);
    uint32_t l2 = (uint32_t)(q_mulh(a0, a0) + q_mulh(a1, a1) + q_mulh(a2, a2));
    int32_t r, half;
    int s, sh;

    if (l2 < VX_NRM_FAST_MIN) {
        vx_transform_nrm_wide(v, n, out);
        return;
    }
    /* 1/sqrt(l2) = r 2^(s/2 - 46) (fx_rsqrt32's form, half shift s/2 in [1, 5]);
     * out = a 2^-2 / sqrt(l2) = mulh(a, r) 2^(s/2 - 16) */
    s = vx_clz32(l2) & ~1;
    r = (int32_t)fx_rsqrt32_norm(l2 << s);
    sh = 16 - s / 2;
    half = 1 << (sh - 1);
    a0 = (q_mulh(a0, r) + half) >> sh;
    a1 = (q_mulh(a1, r) + half) >> sh;
    a2 = (q_mulh(a2, r) + half) >> sh;
    /* fx_rsqrt32_norm's 2^-15 can round a component of about 1 to 16385: one test for all */
    if (((uint32_t)(a0 + Q14_ONE) | (uint32_t)(a1 + Q14_ONE) | (uint32_t)(a2 + Q14_ONE)) >
        2u * Q14_ONE) {
        a0 = vx_q14_clamp(a0);
        a1 = vx_q14_clamp(a1);
        a2 = vx_q14_clamp(a2);
    }
    out[0] = (int16_t)a0;
    out[1] = (int16_t)a1;
    out[2] = (int16_t)a2;
}

#endif /* FIRMWARE_VERTEX_TRANSFORM_H */
