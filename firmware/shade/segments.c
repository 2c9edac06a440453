/*
 * firmware/shade/segments.c - combined Gouraud + Phong in one pass (METHODS.md 8): exact model
 * at the ends of power-of-two segments, Q8.16 linear fill in between, with the bound-driven
 * segment length
 *     4^m omega^2 B <= 8 delta,   B = max_c(C_c kd) + 255 ks n R^n,
 * omega = psi / (w - 1) the per-pixel angle and R = sqrt((a^2 + b^2 - 2abc) / (1 - c^2)) the
 * maximum of N.H over the span's whole great circle (not just the arc, METHODS 8). A segment
 * whose ends disagree in the sign of N.L holds the terminator kink (H18): shaded per pixel.
 * The tail of a span that is not a multiple of 2^m is cut into smaller powers of two.
 */
#include "firmware/shade/span.h"

#include "firmware/fixed/fxmath.h"

static int64_t
dot64(const int32_t p[3], const int32_t q[3])
{
    return (int64_t)p[0] * q[0] + (int64_t)p[1] * q[1] + (int64_t)p[2] * q[2];
}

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
    uint64_t d2 = (uint64_t)dot64(dif, dif);               /* chord^2, Q4.60 */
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
    uint64_t om2 = (uint64_t)dot64(dn, dn);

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

/*
 * Bound-driven segment tree (the adaptive plan's kernel): a node of 2^l pixels whose two ends
 * are evaluated exactly is filled linearly when the METHODS 8 bound holds on that node's own
 * arc, else split at its middle (whose evaluation both halves reuse: no evaluation is wasted).
 * The bound is split into two sufficient halves, 4^l omega^2 C kd <= 4 delta (a maximum level
 * per triangle) and 4^l omega^2 255 ks n R^n <= 4 delta with R the maximum of N.H over the
 * node's arc, tested in the log domain: (n/2) (-log2 R^2) >= K + 2l, K per triangle. Nodes that
 * still fail at 4 px, and nodes holding the terminator (H18), are shaded per pixel by the phong
 * kernel (cheaper than 1-px segments of exact evaluations).
 */

/* log2(v), v > 0, in Q.27 (via the -log2 table on the mantissa in [1/2, 1)). */
static int64_t
log2_q27(uint64_t v)
{
    int k = log2_floor64(v) + 1; /* v / 2^k in [1/2, 1) */
    q2_30_t x = (q2_30_t)(k >= 30 ? v >> (k - 30) : v << (30 - k));

    return ((int64_t)k << 27) - (int64_t)fx_neglog2_q30(x);
}

/* Margin for the table logs (the bound is not tight to 2^-8 in log2 anyway). */
#define SEG_LOG_MARGIN ((int64_t)1 << 19)
#define SEG_PHONG_L 2 /* nodes failing at 2^SEG_PHONG_L px go per pixel */

void
span_segments_bound(const struct shade_env *env, const q2_30_t dn[3], struct seg_bound *b)
{
    const struct shade_material *m = env->m;
    uint64_t om2 = (uint64_t)dot64(dn, dn);
    uint32_t dmax = m->dif[0] > m->dif[1] ? m->dif[0] : m->dif[1];
    uint64_t ckd = (dmax > m->dif[2] ? dmax : m->dif[2]) >> 7; /* Q.16 levels */
    uint64_t sn = ((((uint64_t)m->spec >> 7) * ((uint64_t)m->p.n >> 8)) >> 8); /* Q.16 */
    int64_t l4d = log2_q27(4 * (uint64_t)(env->delta > 0 ? env->delta : 1));
    int64_t lom;

    om2 += om2 / 4; /* |N| < 1 inside the triangle: omega = |dN/dx| / |N| (H16 margin) */
    b->lmax = SHADE_SEG_M_MAX;
    b->spec = m->p.ks != 0 && sn != 0;
    b->k = INT64_MIN / 2;
    if (om2 == 0) {
        return;
    }
    lom = log2_q27(om2) - ((int64_t)60 << 27);
    if (ckd != 0) {
        /* 2l <= log2(4 delta) - log2(omega^2) - log2(C kd) */
        int64_t r = l4d - lom - log2_q27(ckd) - SEG_LOG_MARGIN;
        int64_t l = r < 0 ? -1 : (r >> 27) / 2;

        b->lmax = l < 0 ? 0 : (l > SHADE_SEG_M_MAX ? SHADE_SEG_M_MAX : (int)l);
    }
    if (b->spec) {
        b->k = lom + log2_q27(sn) - l4d + SEG_LOG_MARGIN;
    }
}

/* One exactly evaluated node end. */
struct seg_end {
    int j;
    int32_t n[3];  /* unit normal, Q2.30 */
    q8_16_t v[3];  /* shaded value */
    q2_30_t d;     /* N.L */
    q2_30_t h;     /* N.H */
};

static void
seg_eval(struct shade_env *env, const struct shade_span_in *s, int j, struct seg_end *e)
{
    e->j = j;
    span_unit_normal(s, j, e->n);
    e->d = shade_eval_unit(env, e->n, e->v);
    e->h = q30_dot3(e->n, env->lt->h);
}

/* Does the specular half of the bound hold for a node of 2^l px between p and q? */
static int
seg_spec_ok(const struct shade_env *env, const struct seg_bound *b, const struct seg_end *p,
            const struct seg_end *q, int l)
{
    int64_t a = p->h;
    int64_t bb = q->h;
    int64_t need = b->k + ((int64_t)(2 * l) << 27);
    int64_t c;
    int64_t lr2; /* -log2 R^2, Q.27 */

    if (!b->spec || need <= 0) {
        return 1;
    }
    c = q30_dot3(p->n, q->n);
    if (bb - ((a * c) >> 30) > 0 && a - ((bb * c) >> 30) > 0 && Q30_ONE - c > (1 << 12)) {
        /* interior maximum: R^2 = (a^2 + b^2 - 2abc) / (1 - c^2) */
        int64_t num = (a * a + bb * bb - 2 * ((a * bb) >> 30) * c) >> 30;
        int64_t den = Q30_ONE - ((c * c) >> 30);

        if (num <= 0) {
            return 1;
        }
        lr2 = (int64_t)fx_neglog2_q30((q2_30_t)(num > Q30_ONE ? Q30_ONE : num)) -
              (int64_t)fx_neglog2_q30((q2_30_t)den);
    } else {
        int64_t r = a > bb ? a : bb;

        if (r <= 0) {
            return 1; /* N.H <= 0 on the whole arc: no specular term */
        }
        lr2 = 2 * (int64_t)fx_neglog2_q30((q2_30_t)(r > Q30_ONE ? Q30_ONE : r));
    }
    if (lr2 <= 0) {
        return 0;
    }
    {
        /* |d^2/dalpha^2 cos^n alpha| = n cos^(n-2) |n sin^2 - 1| <= n R^(n-2) max(1, n (1 - R^2))
         * for R = cos alpha at the node's closest point (its decreasing envelope beyond the
         * inflection; near the peak the max, n, is taken where R^n ~ 1) */
        int64_t n16 = env->m->p.n;
        int64_t lhs = ((n16 - (2 << 16)) * lr2) >> 17;
        uint64_t x = (uint64_t)(Q30_ONE - fx_exp2neg_q30((uint32_t)(lr2 > ((int64_t)31 << 27) ? (int64_t)31 << 27 : lr2)));
        uint64_t nx = (x * (uint64_t)n16) >> 16; /* n (1 - R^2), Q.30 */

        if (nx > (uint64_t)Q30_ONE) {
            lhs -= log2_q27(nx) - ((int64_t)30 << 27);
        }
        return lhs >= need;
    }
}

/* Pixels [p->j, p->j + 2^l) per pixel (phong kernel) or linearly from p to q. */
static void
seg_fill(struct shade_env *env, const struct shade_span_in *s, const struct seg_end *p,
         const struct seg_end *q, int l, int exact, uint8_t *rgb)
{
    if (exact) {
        struct shade_span_in sub;
        int c;

        sub.w = 1 << l;
        for (c = 0; c < 3; c++) {
            sub.n0[c] = q_add_wrap(s->n0[c], (int32_t)((uint32_t)s->dn[c] * (uint32_t)p->j));
            sub.dn[c] = s->dn[c];
        }
        span_phong(env, &sub, rgb + 3 * p->j);
    } else {
        lerp_fill(p->v, q->v, l, rgb + 3 * p->j);
    }
}

void
span_segments_tree(struct shade_env *env, const struct shade_span_in *s,
                   const struct seg_bound *b, uint8_t *rgb)
{
    struct seg_end cur;
    struct seg_end stk[SHADE_SEG_M_MAX + 2]; /* pending right ends, nearest on top */
    int sp = 0;
    int w = s->w;

    seg_eval(env, s, 0, &cur);
    while (cur.j < w - 1) {
        struct seg_end *q;
        int l;
        int len;

        if (sp == 0) {
            l = b->lmax;
            while ((1 << l) > w - 1 - cur.j) {
                l--;
            }
            seg_eval(env, s, cur.j + (1 << l), &stk[sp++]);
        }
        q = &stk[sp - 1];
        len = q->j - cur.j;
        l = log2_floor64((uint64_t)len);
        if (l > 0 && ((cur.d > 0) == (q->d > 0)) && seg_spec_ok(env, b, &cur, q, l)) {
            seg_fill(env, s, &cur, q, l, 0, rgb);
        } else if (l > SEG_PHONG_L) {
            seg_eval(env, s, cur.j + len / 2, &stk[sp++]);
            continue;
        } else {
            seg_fill(env, s, &cur, q, l, l > 0, rgb);
        }
        cur = *q;
        sp--;
    }
    span_put(rgb + 3 * (w - 1), cur.v);
}
