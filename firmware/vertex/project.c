/*
 * firmware/vertex/project.c - perspective divide, viewport and depth of one view-space point,
 * and its outcode against the near and far planes and the guard band (vertex.h).
 *
 * 1/W from fx_recip63 (relative error < 2^-29): s = clz(W), r ~= 2^63 / (W << s), so
 * 1/W = r 2^(s-63). With focal = focal_n 2^-(16 + focal_sh) and Fr = focal_n r / 2^32,
 *     16 focal x / W = x Fr 2^(s - focal_sh - 43)
 * (x < 2^30, Fr < 2^32: the product fits int64; the shift is in [17, 57] for W >= VX_NEAR_MIN).
 * Relative error < 2^-28, so under 2^-13 of a subpixel inside the guard band, before the
 * rounding to Q12.4. Depth: (W - near) / W = (W - near) r 2^(s - 63) as Q0.32 (< 1 since
 * near > 0), times far / (far - near) = depth_n 2^-depth_sh, rounded and saturated: the host
 * tool's far/(far-near) (1 - near/W), within about 9 far/(far-near) units of Q0.32.
 */
#include "firmware/fixed/q.h"
#include "firmware/fixed/recip.h"
#include "firmware/vertex/stage.h"

/* round(p 2^-sh) for sh in [1, 63] */
static inline int64_t
round_shift(int64_t p, int sh)
{
    return (p + ((int64_t)1 << (sh - 1))) >> sh;
}

uint32_t
vx_project(const struct vx_view *v, const int32_t p[3], int16_t *x, int16_t *y, uint32_t *z)
{
    int32_t w = p[2];
    uint32_t out = 0;
    uint32_t r, fr, ratio;
    uint64_t zz;
    int64_t qx, qy;
    int s, sh;

    if (w < v->near) {
        return VX_OUT_NEAR;
    }
    if (w > v->far) {
        return VX_OUT_FAR;
    }
    s = q_clz32((uint32_t)w);
    r = fx_recip63((uint32_t)w << s);
    fr = q_mulhu(v->focal_n, r);
    sh = 43 + v->focal_sh - s;
    qx = v->cx + round_shift((int64_t)p[0] * fr, sh);
    qy = v->cy + round_shift((int64_t)p[1] * fr, sh);
    if (qx < v->gx0) {
        out |= VX_OUT_LEFT;
        qx = v->gx0;
    } else if (qx > v->gx1) {
        out |= VX_OUT_RIGHT;
        qx = v->gx1;
    }
    if (qy < v->gy0) {
        out |= VX_OUT_TOP;
        qy = v->gy0;
    } else if (qy > v->gy1) {
        out |= VX_OUT_BOTTOM;
        qy = v->gy1;
    }
    *x = (int16_t)qx;
    *y = (int16_t)qy;
    /* (W - near) r < 2^62; the shift 31 - s >= 4 */
    ratio = (uint32_t)(((uint64_t)(uint32_t)(w - v->near) * r) >> (31 - s));
    zz = ((uint64_t)ratio * v->depth_n + ((uint64_t)1 << (v->depth_sh - 1))) >> v->depth_sh;
    *z = zz > 0xffffffffu ? 0xffffffffu : (uint32_t)zz;
    return out;
}
