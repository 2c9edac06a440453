/*
 * firmware/shade/plan_pass.c - the adaptive method's tests (plan_pass.h): edge data with the
 * lerp's skew, the edge and whole-triangle tests against the thresholds, the vertices' decision
 * data and colours, and the cost estimate of subdivision against per pixel.
 */
#include "firmware/shade/plan_pass.h"

#include <stddef.h>

#include "firmware/fixed/fxmath.h"

/*
 * The skew of the lerp between normals of unequal lengths Lmin < Lmax (split points: a midpoint
 * lerp normal is shorter than its ends; short input normals, H16): its direction sweeps the arc
 * at a non-uniform rate, off the uniform angle by at most psi rho / 4, rho = (Lmax - Lmin) /
 * Lmin (first order in psi). The shading moves by the slope times that: the diffuse slope
 * C kd sin(theta_L) peaks where its curvature C kd cos(theta_L) vanishes, so the diffuse part
 * is within C kd psi^2 / 6 sqrt(1 + x^2), x = 1.5 rho / psi; the specular slope is <= E(R) /
 * sqrt n (its curvature envelope over sqrt n), within 255 ks E(R) psi^2 / 6 (1 + x / sqrt n).
 * In the bound's K psi^2 / 6: psi^2 becomes psi^2 max(sqrt(1 + x^2), 1 + x / sqrt n). x <=
 * 1/64 is skipped (tested as 2.25 rho^2 <= psi^2 / 4096, no square root): it adds <= 1.6 % to
 * the curvature term, within the budget's margin, as does the symmetric part of the
 * non-uniform rate (psi^3 / 64, <= 3 % at the psi that pass). rho >= 1 (input normals of very
 * unequal lengths, H16) fails: such an edge is split, or its triangle drawn per pixel.
 */
static void
edge_skew(const struct pv *p, const struct pv *q, struct pe *e, uint32_t rsqrt_n)
{
    int32_t lmin = p->len < q->len ? p->len : q->len;
    int32_t dl = p->len < q->len ? q->len - p->len : p->len - q->len;
    uint64_t psi;
    uint64_t lin;
    uint64_t dif;
    uint64_t rho30;
    uint32_t rel;

    if (dl == 0) {
        return;
    }
    if (lmin < (1 << 20) || (int64_t)dl >= (int64_t)lmin) {
        e->wide = 1; /* rho >= 1: split without a bound */
        return;
    }
    rel = (uint32_t)dl / ((uint32_t)lmin >> 12) + 1; /* rho, Q.12, rounded up (< 2^12 + 2) */
    rho30 = (uint64_t)rel << 18;
    if ((rho30 * rho30 >> 2) * 9 <= e->psi2 >> 12) {
        return; /* x <= 1/64: the skew adds <= 1.6 % to the curvature term (budget margin) */
    }
    psi = fx_sqrt_q60_up(e->psi2); /* Q.30 */
    /* specular: psi^2 + 1.5 psi rho / sqrt n (rsqrt_n Q.16); diffuse: psi sqrt(psi^2 + 2.25
     * rho^2), both Q.60 */
    lin = e->psi2 + ((((psi * rel * 3) >> 1) * rsqrt_n) << 2);
    dif = psi * fx_sqrt_q60_up(e->psi2 + (rho30 * rho30 >> 2) * 9);
    e->psi2 = lin > dif ? lin : dif;
}

void
plan_edge_info(const struct pv *p, const struct pv *q, struct pe *e, uint32_t rsqrt_n)
{
    int32_t dv[3] = {p->nu[0] - q->nu[0], p->nu[1] - q->nu[1], p->nu[2] - q->nu[2]};
    uint64_t ch2 = (uint64_t)q_dot3_64(dv, dv); /* chord^2, Q.60 */
    uint64_t c30 = ch2 >> 30;
    int64_t c = Q30_ONE - (int64_t)(ch2 >> 31); /* cos psi */
    int64_t a = p->h;
    int64_t b = q->h;
    int32_t dx = p->x - q->x;
    int32_t dy = p->y - q->y;
    int interior = b - ((a * c) >> 30) > 0 && a - ((b * c) >> 30) > 0;

    /* psi^2 <= chord^2 (1 + chord^2 / 6) up to 90 degrees, plus the unit vectors' rounding */
    e->psi2 = ch2 + (((c30 * c30) >> 16) * 10923) + ((uint64_t)1 << 34); /* 10923/2^16 > 1/6 */
    e->term = (p->d > 0) != (q->d > 0);
    e->wide = ch2 > ((uint64_t)2 << 60) || p->len <= 0 || q->len <= 0;
    if (!e->wide) {
        edge_skew(p, q, e, rsqrt_n);
    }
    dx = dx < 0 ? -dx : dx;
    dy = dy < 0 ? -dy : dy;
    e->longish = (dx > dy ? dx : dy) >= PLAN_SPLIT_MIN;
    e->den = 0;
    e->num = 0;
    if (interior && ch2 >= ((uint64_t)1 << 43)) {
        e->num = a * a + b * b - 2 * ((a * b) >> 30) * c;
        e->den = (int32_t)(Q30_ONE - ((c * c) >> 30));
        e->r2 = 0;
    } else {
        /* endpoints; a tiny interior maximum exceeds them by <= psi^2 / 8 */
        int64_t r = a > b ? a : b;

        if (interior) {
            r += (int64_t)(e->psi2 >> 33);
        }
        e->r2 = r <= 0 ? 0 : (r >= Q30_ONE ? Q30_ONE : (int32_t)((r * r) >> 30));
    }
}

/* R^2 of the edge <= t? */
static int
edge_below(const struct pe *e, int32_t t)
{
    if (t < 0) {
        return 0;
    }
    if (t >= Q30_ONE) {
        return 1;
    }
    return e->den != 0 ? e->num <= (int64_t)t * e->den : e->r2 <= t;
}

int
plan_edge_pass(const int32_t *tab, const struct pe *e)
{
    /* along the edge alone linear interpolation is off by |f''| psi^2 / 8: the table's psi^2 / 6
     * at 3/4 of psi^2 */
    return !e->term && !e->wide &&
           edge_below(e, plan_threshold(tab, e->psi2 - (e->psi2 >> 2), PLAN_EDGE_SLACK));
}

int
plan_tri_pass(const int32_t *tab, const struct pv *v[3], const struct pe e[3])
{
    uint64_t psi2 = e[0].psi2;
    uint64_t quarter_sum = 0;
    int32_t t;
    int k;

    if (e[0].term || e[1].term || e[2].term || e[0].wide || e[1].wide || e[2].wide) {
        return 0;
    }
    for (k = 0; k < 3; k++) {
        psi2 = e[k].psi2 > psi2 ? e[k].psi2 : psi2;
        quarter_sum += e[k].psi2 >> 2;
    }
    t = plan_threshold(tab, plan_enclosing_psi2(psi2, quarter_sum), 0);
    if (t >= Q30_ONE) {
        return 1;
    }
    /* H can only be inside if it is within the longest edge of every vertex (here: 1 - N.H <=
     * psi^2, a factor 2 of margin): then R = 1 */
    if ((int64_t)Q30_ONE - v[0]->h <= (int64_t)(psi2 >> 30) &&
        (int64_t)Q30_ONE - v[1]->h <= (int64_t)(psi2 >> 30) &&
        (int64_t)Q30_ONE - v[2]->h <= (int64_t)(psi2 >> 30)) {
        return 0;
    }
    return edge_below(&e[0], t) && edge_below(&e[1], t) && edge_below(&e[2], t);
}

void
plan_pv_light(struct tri_job *j, struct pv *p, int have_unit, const int32_t *dns)
{
    if (!have_unit && fx_normalize3(p->ns, p->nu) != 0) {
        p->nu[0] = 0;
        p->nu[1] = 0;
        p->nu[2] = -Q30_ONE;
    }
    if (have_unit && plan_unit_q14(p->ns[0] >> PLAN_NS_SHIFT, p->ns[1] >> PLAN_NS_SHIFT,
                              p->ns[2] >> PLAN_NS_SHIFT)) {
        p->len = 1 << (14 + PLAN_NS_SHIFT); /* exactly 1: no skew between unit input normals */
    } else {
        p->len = (int32_t)(q_dot3_64(p->ns, p->nu) >> 30);
    }
    p->h = q30_dot3(p->nu, j->env.lt->h);
    p->d = q30_dot3(p->nu, j->env.lt->l);
    if (dns != NULL) {
        int32_t n[3] = {p->ns[0] + dns[0], p->ns[1] + dns[1], p->ns[2] + dns[2]};
        int32_t u[3];

        if ((dns[0] | dns[1] | dns[2]) == 0) {
            plan_pv_colour(j, p, p->nu);
            return;
        }
        if (fx_normalize3(n, u) != 0) {
            u[0] = 0;
            u[1] = 0;
            u[2] = -Q30_ONE;
        }
        plan_pv_colour(j, p, u);
    }
}

/*
 * A failing (sub-)triangle: is per pixel cheaper than subdividing it? The pieces needed: psi^2
 * shrinks with their area, so ~psi^2 / psi^2_ok pieces, psi^2_ok the largest bucket whose
 * threshold admits the triangle's R^2 (pessimistic: R is the triangle's largest N.H, so most
 * pieces need fewer; zip: the triangle will be zipped, ~2 psi / psi_ok strips); against per
 * pixel at ~150 instructions a pixel plus ~1500 a triangle.
 * PLAN_PIECE_COST and PLAN_PIECE_MIN are tuned on make bench for that pessimism (README.md).
 */
#ifndef PLAN_PIECE_COST
#define PLAN_PIECE_COST 1000
#endif
#ifndef PLAN_PIECE_MIN
#define PLAN_PIECE_MIN 12 /* px: pieces smaller on average than this: per pixel */
#endif
#ifndef PLAN_PX_COST
#define PLAN_PX_COST 150 /* instructions a pixel per pixel (span_duff, its share of the rows) */
#endif
#ifndef PLAN_BIG_AREA
#define PLAN_BIG_AREA 1000 /* px: from here the estimate (uniform pieces) is too pessimistic */
#endif
int
plan_cheaper_per_pixel(const int32_t *tab, const struct pv *v[3], const struct pe e[3],
                       int64_t d, int zip)
{
    int64_t area = d >> 9; /* px: d is twice the area in (1/16 px)^2 */
    uint64_t psi2 = e[0].psi2;
    int64_t r2 = 0;
    int b0;
    int b;
    int k;

    for (k = 1; k < 3; k++) {
        psi2 = e[k].psi2 > psi2 ? e[k].psi2 : psi2;
    }
    if (area >= PLAN_BIG_AREA) {
        /* the refinement localizes (a highlight core, the kink), so the pieces are estimated
         * at the darkest vertex's N.H: per pixel only when even that needs too many */
        int64_t hmin = v[0]->h;

        for (k = 1; k < 3; k++) {
            hmin = v[k]->h < hmin ? v[k]->h : hmin;
        }
        hmin = hmin > 0 ? hmin : 0;
        r2 = (hmin * hmin) >> 30;
    } else if (e[0].term || e[1].term || e[2].term || e[0].wide || e[1].wide || e[2].wide) {
        return 1; /* the kink, or a wide spread, stays per pixel: a small triangle saves little */
    } else if ((int64_t)Q30_ONE - v[0]->h <= (int64_t)(psi2 >> 30) &&
               (int64_t)Q30_ONE - v[1]->h <= (int64_t)(psi2 >> 30) &&
               (int64_t)Q30_ONE - v[2]->h <= (int64_t)(psi2 >> 30)) {
        r2 = Q30_ONE;
    } else {
        for (k = 0; k < 3; k++) {
            int64_t x = e[k].den != 0 ? e[k].num / e[k].den : e[k].r2;

            r2 = x > r2 ? x : r2;
        }
        r2 = r2 > Q30_ONE ? Q30_ONE : r2;
    }
    b0 = plan_psi2_bucket(psi2);
    for (b = b0; b >= 0 && tab[b] < r2; b--) {
    }
    if (b < 0) {
        return b0 >= 0;
    }
    {
        int sh = (b0 - b) / 4 + 1;
        /* zipped (zip: two sides fail, one passes), the strips grow with psi, not psi^2 */
        int64_t pieces = zip ? (int64_t)2 << (sh / 2) : (int64_t)1 << (sh < 30 ? sh : 30);

        if (pieces * PLAN_PIECE_MIN > area) {
            return 1;
        }
        return pieces * PLAN_PIECE_COST > area * PLAN_PX_COST + 1500;
    }
}
