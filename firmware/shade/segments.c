/*
 * firmware/shade/segments.c - combined Gouraud + Phong in one pass (docs/METHODS.md 8): exact model
 * at the ends of power-of-two segments, Q8.16 linear fill in between, with the bound-driven
 * segment length
 *     4^m omega^2 B <= 8 delta,   B = max_c(C_c kd) + 255 ks n R^n,
 * omega = psi / (w - 1) the per-pixel angle and R = sqrt((a^2 + b^2 - 2abc) / (1 - c^2)) the
 * maximum of N.H on the span's whole great circle (not just the arc, docs/METHODS.md 8). A segment
 * whose ends disagree in the sign of N.L holds the terminator kink (H18): shaded per pixel.
 * The tail of a span that is not a multiple of 2^m is cut into smaller powers of two.
 */
#include "firmware/shade/span.h"

#include "firmware/fixed/fxmath.h"
#include "firmware/shade/cone.h"

static int
log2_floor64(uint64_t v)
{
    return 63 - q_clz64(v);
}

/* B of the bound from R^2 (Q2.30), Q16.16 levels per rad^2 (int64: up to ~5e5 levels):
 * max_c(C_c kd) + 255 ks n R^n. */
static int64_t
bound_b_r2(const struct shade_env *env, int64_t r2)
{
    const struct shade_material *m = env->m;
    uint32_t dmax = m->dif[0] > m->dif[1] ? m->dif[0] : m->dif[1];
    int64_t b = (int64_t)((dmax > m->dif[2] ? dmax : m->dif[2]) >> 7); /* UQ9.23 -> Q.16 */

    if (m->p.ks != 0) {
        /* 255 ks n R^n, R^n = (R^2)^(n/2) */
        int64_t rn = r2 >= Q30_ONE ? Q30_ONE : fx_pow_q30((q2_30_t)r2, m->p.n >> 1);
        int64_t sc = ((int64_t)m->spec >> 7) * ((int64_t)m->p.n >> 8); /* Q.16 * Q.8 = Q.24 */

        b += ((sc >> 8) * rn) >> 30;
    }
    return b;
}

/* R^2 = (a^2 + b^2 - 2abc) / (1 - c^2): the maximum of N.H over the span's whole great circle. */
static int64_t
circle_r2(const struct shade_env *env, const int32_t na[3], const int32_t nb[3], int64_t one_m_c2)
{
    int64_t a30 = q30_dot3(na, env->lt->h);
    int64_t b30 = q30_dot3(nb, env->lt->h);
    int64_t c30 = q30_dot3(na, nb);
    int64_t num = a30 * a30 + b30 * b30 - 2 * ((a30 * b30) >> 30) * c30; /* Q.60 */
    int64_t r2;

    if (one_m_c2 <= (1 << 10)) {
        r2 = a30 > b30 ? (a30 * a30) >> 30 : (b30 * b30) >> 30; /* psi ~ 0 */
    } else {
        r2 = num / one_m_c2; /* Q2.30 */
    }
    return r2 > Q30_ONE ? Q30_ONE : (r2 < 0 ? 0 : r2);
}

/* The largest m in [0, SHADE_SEG_M_MAX] with 4^m omega^2 B <= 8 delta (omega^2 Q.60, B Q.16). */
static int
m_from_bound(const struct shade_env *env, uint64_t om2, uint64_t b)
{
    int m;

    if (om2 == 0 || b == 0) {
        return SHADE_SEG_M_MAX;
    }
    for (m = SHADE_SEG_M_MAX; m > 0; m--) {
        /* 4^m om2 b <= 8 delta  <=>  log-domain check with the products split to fit 64 bits */
        int eo = log2_floor64(om2);
        int eb = log2_floor64(b);
        uint64_t om_m = eo > 31 ? om2 >> (eo - 31) : om2;
        uint64_t b_m = eb > 31 ? b >> (eb - 31) : b;
        int e = (eo > 31 ? eo - 31 : 0) + (eb > 31 ? eb - 31 : 0) + 2 * m; /* lhs = om_m b_m 2^e */
        uint64_t lhs = om_m * b_m;                                         /* < 2^64 */
        /* rhs = 8 delta * 2^60 (Q.16 levels with omega^2 in Q.60): compare lhs 2^e vs that */
        uint64_t rhs = (uint64_t)env->delta * 8u;
        int k = 60 - e;

        if (rhs == 0) {
            continue;
        }
        if (k >= 0) {
            if (k + log2_floor64(rhs) >= 64 || lhs <= (rhs << k)) {
                break;
            }
        } else if (-k < 64 && lhs <= (rhs >> -k)) {
            break;
        }
    }
    return m;
}

/* m for one span from its end normals: omega = psi / (w - 1), R of its great circle. */
static int
choose_m(const struct shade_env *env, const int32_t na[3], const int32_t nb[3], int w)
{
    int32_t dif[3] = {nb[0] - na[0], nb[1] - na[1], nb[2] - na[2]};
    uint64_t d2 = (uint64_t)q_dot3_64(dif, dif);               /* chord^2, Q4.60 */
    uint64_t psi2 = d2 + (((d2 >> 30) * (d2 >> 30)) / 12); /* psi^2 ~ c^2 (1 + c^2/12), Q.60 */
    uint64_t w1 = (uint64_t)(w - 1);
    int64_t c30 = q30_dot3(na, nb);
    int64_t one_m_c2 = Q30_ONE - ((c30 * c30) >> 30);

    return m_from_bound(env, psi2 / (w1 * w1),
                        (uint64_t)bound_b_r2(env, circle_r2(env, na, nb, one_m_c2)));
}

int
span_segments_m(const struct shade_env *env, const q2_30_t dn[3], q2_30_t r2)
{
    /* omega^2 ~ |dN/dx|^2 (unit-length normals), Q.60 */
    uint64_t om2 = (uint64_t)q_dot3_64(dn, dn);

    return m_from_bound(env, om2 + om2 / 4, (uint64_t)bound_b_r2(env, r2));
}

static void
lerp_fill(const q8_16_t a[3], const q8_16_t b[3], int l2, uint8_t *rgb)
{
    int32_t v[3];
    int32_t dv[3];
    int n = 1 << l2;
    int c;
    int j;

    for (c = 0; c < 3; c++) {
        v[c] = a[c];
        int32_t diff = q_sub_wrap(b[c], a[c]);

        dv[c] = l2 > 0 ? (diff + (1 << (l2 - 1))) >> l2 : diff;
    }
    for (j = 0; j < n; j++) {
        span_put(rgb, v);
        rgb += 3;
        for (c = 0; c < 3; c++) {
            v[c] = q_add_wrap(v[c], dv[c]);
        }
    }
}

void
span_segments(struct shade_env *env, const struct shade_span_in *s, uint8_t *rgb)
{
    span_segments_fixed(env, s, -1, rgb);
}

void
span_segments_fixed(struct shade_env *env, const struct shade_span_in *s, int m_fixed,
                    uint8_t *rgb)
{
    int32_t na[3];
    int32_t nb[3];
    q8_16_t cur[3];
    q2_30_t dcur;
    int w = s->w;
    int m;
    int j = 0;

    span_unit_normal(s, 0, na);
    dcur = shade_eval_unit(env, na, cur);
    if (w == 1) {
        span_put(rgb, cur);
        return;
    }
    if (m_fixed >= 0) {
        m = m_fixed;
    } else {
        span_unit_normal(s, w - 1, nb);
        m = choose_m(env, na, nb, w);
    }
    while (j < w - 1) {
        int l2 = m;
        int32_t nn[3];
        q8_16_t nxt[3];
        q2_30_t dnxt;

        while ((1 << l2) > w - 1 - j) {
            l2--;
        }
        span_unit_normal(s, j + (1 << l2), nn);
        dnxt = shade_eval_unit(env, nn, nxt);
        if (l2 > 0 && ((dcur > 0) != (dnxt > 0))) {
            /* terminator inside: every pixel of the segment exact */
            int k;

            span_put(rgb + 3 * j, cur);
            for (k = 1; k < (1 << l2); k++) {
                int32_t nk[3];
                q8_16_t vk[3];

                span_unit_normal(s, j + k, nk);
                (void)shade_eval_unit(env, nk, vk);
                span_put(rgb + 3 * (j + k), vk);
            }
        } else {
            lerp_fill(cur, nxt, l2, rgb + 3 * j);
        }
        j += 1 << l2;
        cur[0] = nxt[0];
        cur[1] = nxt[1];
        cur[2] = nxt[2];
        dcur = dnxt;
    }
    span_put(rgb + 3 * (w - 1), cur);
}

int
span_segments_tri_m(const struct shade_env *env, const int32_t nu[3][3], const q2_30_t dn[3])
{
    q2_30_t r2 = 0;
    int k;

    if (cone_highlight_tests(nu, env->lt->h, env->m->cap_lambda) != 0) {
        r2 = Q30_ONE;
    } else {
        for (k = 0; k < 3; k++) {
            q2_30_t nh = q30_dot3(nu[k], env->lt->h);

            r2 = nh > 0 && q30_mul(nh, nh) > r2 ? q30_mul(nh, nh) : r2;
        }
    }
    return span_segments_m(env, dn, r2);
}
