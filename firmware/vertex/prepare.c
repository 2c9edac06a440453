/*
 * firmware/vertex/prepare.c - once a draw: the mesh check (indices, ranges, bounding box), the
 * normal matrix from the model-view's cofactors, the projection's normalized constants and the
 * guard band, with every range of vertex.h checked so that the per-vertex arithmetic cannot
 * overflow (the bounds are argued next to each computation in transform.c and project.c).
 */
#include <errno.h>
#include <stddef.h>

#include "firmware/fixed/q.h"
#include "firmware/vertex/vertex.h"

int
vx_mesh_check(struct vx_mesh *m, uint32_t *bad)
{
    int32_t b[3] = {0, 0, 0};

    m->checked = 0;
    *bad = 0;
    if ((m->idx_bits != 16 && m->idx_bits != 32) || m->nvert == 0 || m->pos == NULL ||
        m->nrm == NULL || (m->idx == NULL && m->ntri != 0)) {
        return -EINVAL;
    }
    for (uint32_t i = 0; i < m->nvert; i++) {
        for (int k = 0; k < 3; k++) {
            int32_t p = m->pos[i][k];

            if (p > VX_POS_MAX || p < -VX_POS_MAX) {
                *bad = 0x80000000u | i;
                return -ERANGE;
            }
            p = p < 0 ? -p : p;
            b[k] = p > b[k] ? p : b[k];
        }
    }
    for (uint32_t t = 0; t < m->ntri; t++) {
        for (int k = 0; k < 3; k++) {
            uint32_t i = m->idx_bits == 16 ? ((const uint16_t *)m->idx)[3 * t + k]
                                           : ((const uint32_t *)m->idx)[3 * t + k];

            if (i >= m->nvert) {
                *bad = t;
                return -ERANGE;
            }
        }
    }
    for (int k = 0; k < 3; k++) {
        m->bound[k] = b[k];
    }
    m->checked = 1;
    return 0;
}

/* The cofactors of m (each entry halved first: every 2x2 minor then fits int64), times the
 * sign of the determinant, rounded to Q2.30 with the largest entry in [2^29, 2^30). -EDOM when
 * m is singular at this precision. */
static int
normal_matrix(const int32_t m[3][3], int32_t nm[3][3])
{
    int64_t c[3][3];
    int64_t det = 0;
    uint64_t big = 0;
    int sh;

    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++) {
            int i1 = (i + 1) % 3, i2 = (i + 2) % 3, j1 = (j + 1) % 3, j2 = (j + 2) % 3;

            /* cyclic indices give the cofactor's sign directly */
            c[i][j] = (int64_t)(m[i1][j1] >> 1) * (m[i2][j2] >> 1) -
                      (int64_t)(m[i1][j2] >> 1) * (m[i2][j1] >> 1);
            big |= (uint64_t)(c[i][j] < 0 ? -c[i][j] : c[i][j]);
        }
    }
    if (big == 0) {
        return -EDOM;
    }
    sh = 64 - q_clz64(big) - 30; /* the largest entry to [2^29, 2^30) */
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++) {
            int64_t x = c[i][j];

            if (sh > 0) {
                x = (x + ((int64_t)1 << (sh - 1))) >> sh;
            } else {
                x *= (int64_t)1 << -sh;
            }
            nm[i][j] = (int32_t)x;
        }
    }
    /* det m = sum_j m_0j C_0j: its sign from the rounded cofactors (|.| < 2^31 * 2^30 * 3) */
    for (int j = 0; j < 3; j++) {
        det += (int64_t)m[0][j] * nm[0][j];
    }
    if (det == 0) {
        return -EDOM;
    }
    if (det < 0) {
        for (int i = 0; i < 3; i++) {
            for (int j = 0; j < 3; j++) {
                nm[i][j] = -nm[i][j];
            }
        }
    }
    return 0;
}

int
vx_view_prepare(struct vx_view *v, const struct vx_mesh *m, const struct vx_modelview *mv,
                const struct vx_projection *pr)
{
    uint64_t ratio;
    int e;

    if (!m->checked) {
        return -EINVAL;
    }
    if (pr->focal < Q16_ONE || pr->focal >= VX_FOCAL_MAX || pr->near < VX_NEAR_MIN ||
        pr->far <= pr->near || pr->far > VX_VIEW_MAX || pr->width == 0 || pr->height == 0 ||
        pr->width > VX_VIEWPORT_MAX || pr->height > VX_VIEWPORT_MAX) {
        return -ERANGE;
    }
    /* Every view coordinate of the bounding box below VX_VIEW_MAX: sum |m_ij| b_j < 3 2^60;
     * 3 more for the rounding of x and y (transform.h). */
    for (int i = 0; i < 3; i++) {
        int64_t s = 0;

        for (int j = 0; j < 3; j++) {
            int64_t a = mv->m[i][j] < 0 ? -(int64_t)mv->m[i][j] : mv->m[i][j];

            s += a * m->bound[j];
        }
        s = (s >> 30) + 3 + (mv->t[i] < 0 ? -(int64_t)mv->t[i] : mv->t[i]);
        if (s > VX_VIEW_MAX) {
            return -EDOM;
        }
    }
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++) {
            v->m[i][j] = mv->m[i][j];
        }
        v->t[i] = mv->t[i];
    }
    if (normal_matrix(mv->m, v->nm) != 0) {
        return -EDOM;
    }
    v->near = pr->near;
    v->far = pr->far;
    v->focal = pr->focal;
    v->focal_sh = q_clz32(pr->focal);
    v->focal_n = pr->focal << v->focal_sh;
    /* far / (far - near) >= 1 as depth_n 2^-depth_sh, depth_n in [2^31, 2^32): e = floor(log2) */
    ratio = (uint64_t)pr->far / (uint64_t)(pr->far - pr->near);
    e = 31 - q_clz32((uint32_t)ratio);
    v->depth_sh = 31 - e;
    v->depth_n = (uint32_t)(((uint64_t)pr->far << v->depth_sh) / (uint64_t)(pr->far - pr->near));
    v->depth_half = 1u << (v->depth_sh - 1);
    v->cx = pr->width * 8;
    v->cy = pr->height * 8;
    v->gx0 = -VX_GUARD_PX * 16;
    v->gy0 = -VX_GUARD_PX * 16;
    v->gx1 = (pr->width + VX_GUARD_PX) * 16;
    v->gy1 = (pr->height + VX_GUARD_PX) * 16;
    v->gw = (uint32_t)(v->gx1 - v->gx0);
    v->gh = (uint32_t)(v->gy1 - v->gy0);
    v->tb[0] = v->t[0] + 1;
    v->tb[1] = v->t[1] + 1;
    return 0;
}
