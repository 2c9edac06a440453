/*
 * firmware/vertex/project.c - the general path of the projection (project.h) for points so
 * near the eye that the shift k = 10 + focal_sh - s is below 1: 16 focal x / W =
 * x fr 2^-(32 + k) from the full int64 product (|x fr| < 2^61), rounded, saturated into the
 * guard band's neighbourhood before the outcode, then the same depth.
 */
#include "firmware/vertex/project.h"

/* round(p 2^-sh) for sh in [1, 63], saturated to +-2^30 */
static int32_t
round_shift_sat(int64_t p, int sh)
{
    int64_t q = (p + ((int64_t)1 << (sh - 1))) >> sh;

    return (int32_t)(q > (1 << 30) ? (1 << 30) : (q < -(1 << 30) ? -(1 << 30) : q));
}

uint32_t
vx_project_wide(const struct vx_view *v, const int32_t p[3], int16_t *x, int16_t *y,
                uint32_t *z)
{
    int32_t w = p[2], qx, qy;
    int s = vx_clz32((uint32_t)w);
    uint32_t r = fx_recip63((uint32_t)w << s);
    uint32_t fr = q_mulhu(v->focal_n, r) >> 1;
    int sh = 42 + v->focal_sh - s; /* in [16, 32] here */
    uint32_t out;

    qx = v->cx + round_shift_sat((int64_t)p[0] * (int32_t)fr, sh);
    qy = v->cy + round_shift_sat((int64_t)p[1] * (int32_t)fr, sh);
    out = vx_guard(v, &qx, &qy);
    *x = (int16_t)qx;
    *y = (int16_t)qy;
    *z = vx_depth(v, w, r, s);
    return out;
}
