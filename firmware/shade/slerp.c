/*
 * firmware/shade/slerp.c - spherical-angular interpolation along a span by the Chebyshev
 * recurrence (METHODS.md 10; Barrera-Hast-Bengtsson 2004).
 *
 * Along the great circle from N_a (pixel 0) to N_b (pixel w-1), any linear functional
 * x(theta) = N(theta).V obeys x(j+1) = 2 cos(phi) x(j) - x(j-1), phi = psi/(w-1). We run it in
 * difference form, D(j) = x(j+1) - x(j): x(j+1) = x(j) + D(j), D(j+1) = D(j) - k x(j+1), with
 * k = 2(1 - cos phi) = 4 sin^2(phi/2):
 * k is small, so it is kept as a normalized mantissa (k = km * 2^-ks, km in [2^29, 2^31)) and D
 * carries e extra fraction bits (D * 2^(30+e), |D| <= phi): the per-step rounding is then
 * 2^-(30+e) instead of 2^-30, and the quadratic growth of rounding (METHODS 10: ~2^-(F+2) W^2)
 * is cut by 2^e. Seeds come from the exact great-circle formula x = a cos t + u sin t, D from
 * -2 sin(phi/2) (a sin(t + phi/2) - u cos(t + phi/2)) (full relative precision), recomputed every
 * SHADE_SLERP_RESTART pixels; the last pixel is the exact model at N_b (seam, H8).
 *
 * Ranges: x in [-1, 1] Q2.30; per pixel 2 x (mulh, sra, sub, sra, add) plus the shading tail.
 */
#include "firmware/shade/span.h"

#include "firmware/fixed/fxmath.h"

/* Below this psi (rad) the dot products are interpolated linearly: error psi^2/8 < 1.3e-7. */
#define PSI_MIN_D2 ((uint64_t)1 << 40) /* |N_a - N_b|^2 in Q4.60: psi ~ 2^-10 = 1e-3 rad */
/* Above 2 pi / 3 the span is split (H10): |N_a - N_b|^2 > 3 */
#define PSI_SPLIT_D2 ((uint64_t)3 << 60)

struct rec {
    int32_t x;  /* Q2.30 */
    int32_t dq; /* D * 2^(30 + e) */
};

struct circle {
    int32_t a; /* x(0) = N_a . V, Q2.30 */
    int32_t u; /* U . V, Q2.30, U the unit tangent at N_a toward N_b */
};

static int64_t
dot64(const int32_t p[3], const int32_t q[3])
{
    return (int64_t)p[0] * q[0] + (int64_t)p[1] * q[1] + (int64_t)p[2] * q[2];
}

static void
lerp_span(struct shade_env *env, const int32_t na[3], const int32_t nb[3], int w, uint8_t *rgb)
{
    /* Linear interpolation of N.L and lambda (both affine in N), Q2.30 with 16 extra bits. */
    int64_t d0 = (int64_t)q30_dot3(na, env->lt->l) << 16;
    int64_t d1 = (int64_t)q30_dot3(nb, env->lt->l) << 16;
    int64_t l0 = (int64_t)shade_lambda(na, env->lt->h) << 16;
    int64_t l1 = (int64_t)shade_lambda(nb, env->lt->h) << 16;
    int64_t dd = (d1 - d0) / (w - 1);
    int64_t dl = (l1 - l0) / (w - 1);
    int j;

    for (j = 0; j < w; j++) {
        q8_16_t out[3];
        q2_30_t d = (q2_30_t)((d0 + dd * j) >> 16);
        q2_30_t l = (q2_30_t)((l0 + dl * j) >> 16);

        if (j == w - 1) {
            d = (q2_30_t)(d1 >> 16);
            l = (q2_30_t)(l1 >> 16);
        }
        shade_combine(env->m, d, brdf_spec(env->m, env->brdf, l), out);
        span_put(rgb + 3 * j, out);
    }
}

/* sin and cos of the restart angle t and of t + phi/2 (shared by both scalars). */
struct seed_angles {
    q2_30_t st, ct;     /* t */
    q2_30_t sh, ch;     /* t + phi / 2 */
};

/* x and D at pixel j0 (angle t = j0 phi) from the exact circle. */
static void
seed(const struct circle *c, const struct seed_angles *g, int32_t s_half, int e, struct rec *r)
{
    int64_t inner;

    r->x = (int32_t)(((int64_t)c->a * g->ct + (int64_t)c->u * g->st + (1 << 29)) >> 30);
    inner = (int64_t)c->a * g->sh - (int64_t)c->u * g->ch; /* Q4.60 */
    inner = (inner + (1 << 29)) >> 30;                     /* Q2.30 */
    /* D = -2 s_half inner, Q4.60 -> D * 2^(30+e) */
    r->dq = (int32_t)((-2 * (int64_t)s_half * inner) >> (30 - e));
}

void
span_slerp(struct shade_env *env, const struct shade_span_in *s, uint8_t *rgb)
{
    int32_t na[3];
    int32_t nb[3];
    int32_t dif[3];
    int32_t sum[3];
    uint64_t d2;
    uint64_t s2;
    int w = s->w;
    int c;

    span_unit_normal(s, 0, na);
    span_unit_normal(s, w - 1, nb);
    if (w <= 4) {
        /* Too short for two seeds plus a recurrence: every pixel exact (H7). */
        int j;

        for (j = 0; j < w; j++) {
            int32_t n[3];
            q8_16_t out[3];

            span_unit_normal(s, j, n);
            shade_eval_unit(env, n, out);
            span_put(rgb + 3 * j, out);
        }
        return;
    }
    for (c = 0; c < 3; c++) {
        dif[c] = nb[c] - na[c];
        sum[c] = nb[c] + na[c];
    }
    d2 = (uint64_t)dot64(dif, dif);
    s2 = (uint64_t)dot64(sum, sum);
    if (d2 > PSI_SPLIT_D2) {
        /* psi > 2 pi / 3: split at the middle pixel; both halves evaluate it exactly alike. */
        struct shade_span_in half = *s;
        int mid = (w - 1) / 2;

        half.w = mid + 1;
        span_slerp(env, &half, rgb);
        for (c = 0; c < 3; c++) {
            half.n0[c] = q_add_wrap(s->n0[c], (int32_t)((uint32_t)s->dn[c] * (uint32_t)mid));
        }
        half.w = w - mid;
        span_slerp(env, &half, rgb + 3 * mid);
        return;
    }
    if (d2 < PSI_MIN_D2) {
        lerp_span(env, na, nb, w, rgb);
        env->exact_evals += 2;
        return;
    }
    {
        /* sin^2 psi * 2^62 = (d2 / 2^28) (s2 / 2^32) since |a-b|^2 |a+b|^2 = 4 sin^2 psi */
        uint64_t q = (d2 >> 28) * (s2 >> 32);
        int sh;
        uint32_t rs = fx_rsqrt64(q, 2, &sh);                         /* 1/sin psi = rs 2^(31-sh) */
        q2_30_t spsi = (q2_30_t)((fx_isqrt64(q) + 1) >> 1);          /* sin psi, Q2.30 */
        q2_30_t cpsi = (q2_30_t)(((int64_t)s2 - (int64_t)d2) >> 32); /* cos psi = (s2 - d2)/4 */
        /* phi = psi / (w - 1) in turns with 16 extra fraction bits, by two 32-bit divisions */
        uint32_t psi_t = fx_atan2(spsi, cpsi);
        uint32_t wm1 = (uint32_t)(w - 1);
        uint64_t phi_ext = ((uint64_t)(psi_t / wm1) << 16) | (((psi_t % wm1) << 16) / wm1);
        q2_30_t s_half;
        q2_30_t c_half;
        uint64_t k60;
        int ks;
        int e;
        int shift;
        int32_t km;
        struct circle cl[2];
        struct shade_tail tail;
        const int32_t *vec[2] = {env->lt->l, env->lt->h};
        int v;
        int j0;

        /* k = 4 sin^2(phi/2), from the sine of the half angle (relative precision kept). */
        fx_sincos((angle_t)(phi_ext >> 17), &s_half, &c_half);
        (void)c_half;
        k60 = (uint64_t)((int64_t)s_half * s_half) << 2; /* k * 2^60 */
        /* normalize: km = k * 2^ks in [2^29, 2^31) */
        ks = 60 + (q_clz64(k60) - 33);
        if (ks < 32) {
            ks = 32; /* k > 1/8 (short span, large phi): km = k * 2^32 < 2^31 */
        }
        km = (int32_t)(ks >= 60 ? k60 << (ks - 60) : k60 >> (60 - ks));
        /* e: D * 2^(30+e) must stay below 2^31 with |D| <= phi ~ 2 s_half */
        e = q_clz32((uint32_t)s_half) - 3;
        if (e < 0) {
            e = 0;
        }
        if (e > ks - 32) {
            e = ks - 32;
        }
        shift = ks - 32 - e; /* mulh(km, x) * 2^-shift = k x 2^(30+e) */
        for (v = 0; v < 2; v++) {
            /* a = N_a.V; u = (b - c a) / sin psi with b - c a = (N_b - N_a).V + (1 - c) a */
            int64_t a = dot64(na, vec[v]);
            int64_t bma = dot64(dif, vec[v]);
            int64_t one_c = (int64_t)(d2 >> 31); /* (1 - cos psi) Q2.30 */
            int64_t num = ((bma + (1 << 29)) >> 30) + ((((a + (1 << 29)) >> 30) * one_c) >> 30);

            cl[v].a = (int32_t)((a + (1 << 29)) >> 30);
            cl[v].u = (int32_t)((num * (int64_t)rs) >> (sh - 31));
        }
        shade_tail_load(&tail, env);
        for (j0 = 0; j0 < w - 1; j0 += SHADE_SLERP_RESTART) {
            int jend = j0 + SHADE_SLERP_RESTART < w - 1 ? j0 + SHADE_SLERP_RESTART : w - 1;
            angle_t t = (angle_t)((phi_ext * (uint64_t)j0 + (1u << 15)) >> 16);
            angle_t th = (angle_t)((phi_ext * (uint64_t)(2 * j0 + 1) + (1u << 16)) >> 17);
            struct rec rl;
            struct rec rh;
            struct seed_angles g;
            uint8_t *p = rgb + 3 * j0;
            int j;

            fx_sincos(t, &g.st, &g.ct);
            fx_sincos(th, &g.sh, &g.ch);
            seed(&cl[0], &g, s_half, e, &rl);
            seed(&cl[1], &g, s_half, e, &rh);
            {
                /* locals, so the byte stores cannot force reloads (they may alias anything) */
                int32_t xl = rl.x;
                int32_t dl = rl.dq;
                int32_t xh = rh.x;
                int32_t dh = rh.dq;

                for (j = j0; j < jend; j++) {
                    shade_tail_pixel(&tail, xl, q30_one_minus_sat(xh), p);
                    p += 3;
                    xl += dl >> e;
                    dl -= q_mulh(km, xl) >> shift;
                    xh += dh >> e;
                    dh -= q_mulh(km, xh) >> shift;
                }
            }
        }
        {
            q8_16_t out[3];

            shade_eval_unit(env, nb, out); /* the exact last pixel */
            span_put(rgb + 3 * (w - 1), out);
            env->exact_evals += 1; /* N_a's seeds count as one evaluation */
        }
    }
}
