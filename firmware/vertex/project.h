/*
 * firmware/vertex/project.h - perspective divide, viewport and depth of one view-space point
 * and its outcode against the near and far planes and the guard band, inline: the per-vertex
 * stage (vertex.h has the formats; project.c the rare wide path).
 *
 * 1/W from fx_recip63 (relative error < 2^-29): s = clz(W), r ~= 2^63 / (W << s), so
 * 1/W = r 2^(s-63). With focal = focal_n 2^-(16 + focal_sh) and fr = focal_n r / 2^33 (< 2^31),
 *     16 focal x / W = x fr 2^(s - focal_sh - 42) = mulh(x, fr) 2^-k,  k = 10 + focal_sh - s
 * rounded exactly from the high word when k >= 1 (every W >= 2^(21 - 16 + log2 focal) or so;
 * nearer points take vx_project_wide). Relative error < 2^-28, so under 2^-13 of a subpixel
 * inside the guard band, before the rounding to Q12.4.
 * Depth: (W - near) / W = (W - near) r 2^(s - 63), as Q0.32 (< 1 since near > 0), times
 * far / (far - near) = depth_n 2^-depth_sh, rounded and saturated: the host tool's
 * far/(far-near) (1 - near/W) within 9 far/(far-near) + 1 units of Q0.32. Every shift of a
 * 64-bit product here is known to lie in [1, 31], so the products are kept as two words
 * (mul, mulhu) and shifted as two 32-bit shifts and an or.
 */
#ifndef FIRMWARE_VERTEX_PROJECT_H
#define FIRMWARE_VERTEX_PROJECT_H

#include "firmware/fixed/q.h"
#include "firmware/fixed/recip.h"
#include "firmware/vertex/clz.h"
#include "firmware/vertex/vertex.h"

/* Depth of a point at W in [near, far] with r, s as above. */
static inline __attribute__((always_inline)) uint32_t
vx_depth(const struct vx_view *v, int32_t w, uint32_t r, int s)
{
    uint32_t d = (uint32_t)(w - v->near);
    uint32_t j = (uint32_t)(31 - s); /* in [4, 29] */
    uint32_t ratio = ((d * r) >> j) | (q_mulhu(d, r) << (32 - j));
    uint32_t lo = ratio * v->depth_n + v->depth_half;
    uint32_t hi = q_mulhu(ratio, v->depth_n) + (lo < v->depth_half);

    if (hi >> v->depth_sh != 0) {
        return 0xffffffffu;
    }
    return (lo >> v->depth_sh) | (hi << (32 - v->depth_sh));
}

/* The outcode bits of a projected (qx, qy) against the guard band, both clamped into it; one
 * unsigned compare an axis when inside. */
static inline __attribute__((always_inline)) uint32_t
vx_guard(const struct vx_view *v, int32_t *qx, int32_t *qy)
{
    uint32_t out = 0;

    if ((uint32_t)(*qx - v->gx0) > v->gw) {
        out |= *qx < v->gx0 ? VX_OUT_LEFT : VX_OUT_RIGHT;
        *qx = *qx < v->gx0 ? v->gx0 : v->gx1;
    }
    if ((uint32_t)(*qy - v->gy0) > v->gh) {
        out |= *qy < v->gy0 ? VX_OUT_TOP : VX_OUT_BOTTOM;
        *qy = *qy < v->gy0 ? v->gy0 : v->gy1;
    }
    return out;
}

/* The general path (any W in [near, far]): int64 products and shifts. */
uint32_t vx_project_wide(const struct vx_view *v, const int32_t p[3], int16_t *x, int16_t *y,
                         uint32_t *z);

/* The VX_OUT_* bits of view point p; unless NEAR or FAR is set, *x, *y (Q12.4, clamped into
 * the guard band) and *z (Q0.32) are set. */
static inline __attribute__((always_inline)) uint32_t
vx_project(const struct vx_view *v, const int32_t p[3], int16_t *x, int16_t *y, uint32_t *z)
{
    int32_t w = p[2], qx, qy;
    uint32_t r, fr, out;
    int s, k;

    if (w < v->near) {
        return VX_OUT_NEAR;
    }
    if (w > v->far) {
        return VX_OUT_FAR;
    }
    s = vx_clz32((uint32_t)w);
    k = v->focal_sh + 10 - s;
    if (k < 1) {
        return vx_project_wide(v, p, x, y, z);
    }
    r = fx_recip63((uint32_t)w << s);
    fr = q_mulhu(v->focal_n, r) >> 1;
    qx = v->cx + ((q_mulh(p[0], (int32_t)fr) + (1 << (k - 1))) >> k);
    qy = v->cy + ((q_mulh(p[1], (int32_t)fr) + (1 << (k - 1))) >> k);
    out = vx_guard(v, &qx, &qy);
    *x = (int16_t)qx;
    *y = (int16_t)qy;
    *z = vx_depth(v, w, r, s);
    return out;
}

#endif /* FIRMWARE_VERTEX_PROJECT_H */
