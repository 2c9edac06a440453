/*
 * firmware/shade/bisection.c - adaptive normalization by bisection (docs/METHODS.md 9). Vector
 * variant: N_mid = (N_l + N_r) / z_i, then the full model per pixel. Scalar variant (the method
 * "bisection"): N.L and N.H are linear in N, so a dyadic node is x_mid = (x_l + x_r) / z_i
 * with one divisor per level, z_1 = |N_l + N_r| = 2 cos(psi/2), z_{i+1} = sqrt(2 + z_i). Below
 * the first level whose length deficit d_i = 1 - z_i/2 is under the tolerance (delta for the
 * diffuse part, delta / (255 ks n) for the specular part) plain averaging (1/z = 1/2) is used.
 * The span is cut into power-of-two segments of at most 2^SHADE_BIS_LEVELS pixels whose two ends
 * are exact unit normals; nodes equal slerp at t = j / 2^M between them. Every node is an
 * average, so rounding never amplifies (docs/METHODS.md 9: unconditionally stable).
 */
#include "firmware/shade/span.h"

#include "firmware/fixed/fxmath.h"

#define SEG_MAX (1 << SHADE_BIS_LEVELS)

/* node[k]: (N.L, N.H) for the scalar variant, (Nx, Ny, Nz) for the vector variant, Q2.30 */
static int32_t node[SEG_MAX + 1][3];

/* 1/z in Q2.30 for z in (0, 2] Q2.30 (2 Newton steps). */
static int32_t
inv_q30(uint32_t z)
{
    int sh;
    uint32_t r = fx_rsqrt64((uint64_t)z * z, 2, &sh); /* 1/z = r 2^-sh, z^2 in Q.60 */

    return (int32_t)(((uint64_t)r << 30) >> (sh - 30));
}

/* The tolerance on d_i: delta for the diffuse term, delta / (255 ks n) if specular, Q2.30. */
static uint32_t
deficit_tolerance(const struct shade_env *env)
{
    const struct shade_material *m = env->m;
    uint64_t lvl = (uint64_t)((m->spec >> 7) * (uint64_t)(m->p.n >> 16 ? m->p.n >> 16 : 1));
    uint64_t dif = (uint64_t)((m->dif[0] > m->dif[1] ? m->dif[0] : m->dif[1]) >> 7);

    /* delta / levels-at-stake, with levels in Q.16: tol = delta * 2^30 / levels */
    if (dif > lvl) {
        lvl = dif;
    }
    if (lvl == 0) {
        return Q30_ONE;
    }
    /* a quarter of delta: the deficits of the averaged levels add up (to 4/3 of the first),
     * and half of delta goes to the arc bound (bisect_span) */
    return (uint32_t)(((uint64_t)(uint32_t)env->delta << 28) / lvl);
}

static void
set_node(int k, const int32_t n[3], const struct shade_env *env, int vec)
{
    if (vec) {
        node[k][0] = n[0];
        node[k][1] = n[1];
        node[k][2] = n[2];
    } else {
        node[k][0] = q30_dot3(n, env->lt->l);
        node[k][1] = q30_dot3(n, env->lt->h);
    }
}

static void
segment(struct shade_env *env, const struct shade_span_in *s, int j0, int lg, uint32_t tol, int vec,
        uint8_t *rgb)
{
    int len = 1 << lg;
    int32_t nl[3];
    int32_t nr[3];
    int32_t sum[3];
    uint64_t zz;
    uint32_t z;
    int i;
    int k;

    span_unit_normal(s, j0, nl);
    span_unit_normal(s, j0 + len, nr);
    env->exact_evals += 2;
    set_node(0, nl, env, vec);
    set_node(len, nr, env, vec);
    for (k = 0; k < 3; k++) {
        sum[k] = nl[k] + nr[k];
    }
    zz = (uint64_t)((int64_t)sum[0] * sum[0] + (int64_t)sum[1] * sum[1] + (int64_t)sum[2] * sum[2]);
    z = fx_isqrt64(zz); /* z_1 = |N_l + N_r|, Q2.30 */
    for (i = 1; i <= lg; i++) {
        int step = len >> i;
        /* d_i = 1 - z_i / 2; below the tolerance the plain average is as good */
        uint32_t def = (uint32_t)Q30_ONE - (z >> 1);
        int32_t inv = (def < tol || z == 0) ? (Q30_ONE >> 1) : inv_q30(z);

        for (k = step; k < len; k += 2 * step) {
            node[k][0] = (int32_t)((((int64_t)node[k - step][0] + node[k + step][0]) * inv) >> 30);
            node[k][1] = (int32_t)((((int64_t)node[k - step][1] + node[k + step][1]) * inv) >> 30);
            if (vec) {
                node[k][2] =
                    (int32_t)((((int64_t)node[k - step][2] + node[k + step][2]) * inv) >> 30);
            }
        }
        z = fx_isqrt64(((uint64_t)z + (2u << 30)) << 30); /* z_{i+1} = sqrt(2 + z_i) */
    }
    {
        struct shade_tail tail;
        uint8_t *p = rgb + 3 * j0;

        shade_tail_load(&tail, env);
        if (vec) {
            /* the vector variant: a (nearly) unit normal per pixel, full model */
            for (k = 0; k < len; k++, p += 3) {
                shade_tail_pixel(&tail, q30_dot3(node[k], env->lt->l),
                                 shade_lambda(node[k], env->lt->h), p);
            }
        } else {
            for (k = 0; k < len; k++, p += 3) {
                shade_tail_pixel(&tail, node[k][0], q30_one_minus_sat(node[k][1]), p);
            }
        }
    }
}

static void
bisect_span(struct shade_env *env, const struct shade_span_in *s, int vec, uint8_t *rgb)
{
    uint32_t tol = deficit_tolerance(env);
    struct arc_bound bd;
    int w = s->w;
    int j = 0;

    /* nodes are slerp points, the reference renormalizes the lerp: the segment length is also
     * bounded by their difference (H8, H17: 150 and 4.5 levels with 256-px segments) */
    {
        struct shade_env half = *env;

        half.delta = env->delta / 2;
        span_arc_bound_init(&half, s, &bd);
    }
    while (j < w - 1) {
        int lg = SHADE_BIS_LEVELS;

        while ((1 << lg) > w - 1 - j) {
            lg--;
        }
        {
            int len = span_arc_piece(&bd, j, 1 << lg, Q30_ONE); /* a power of two again */

            while ((1 << lg) > len) {
                lg--;
            }
        }
        segment(env, s, j, lg, tol, vec, rgb);
        j += 1 << lg;
    }
    {
        int32_t n[3];
        q8_16_t out[3];

        span_unit_normal(s, w - 1, n);
        shade_eval_unit(env, n, out);
        span_put(rgb + 3 * (w - 1), out);
    }
}

void
span_bisection(struct shade_env *env, const struct shade_span_in *s, uint8_t *rgb)
{
    bisect_span(env, s, 0, rgb);
}

void
span_bisection_vec(struct shade_env *env, const struct shade_span_in *s, uint8_t *rgb)
{
    bisect_span(env, s, 1, rgb);
}
