/*
 * firmware/shade/plan.c - the adaptive method (docs/METHODS.md 11 with method 4's refinement): per
 * triangle, Gouraud wherever a bound proves it within delta, else adaptive subdivision into
 * sub-triangles that meet the bound (the CPU evaluates the exact model only at the new
 * vertices), per pixel only where subdivision stops (terminator, highlight cores at high n).
 * Also the highlight cone tests used by highlight.c and the fixed segments path.
 *
 * The bound. Along a great-circle arc of angle psi the model f = C kd max(0, N.L) + 255 ks
 * max(0, N.H)^n has |f''| <= C kd + 255 ks E(R), with R the largest N.H on the (sub-)triangle and
 * E(R) = sup over R' <= R of n R'^(n-2) max(1, n (1 - R'^2)) (the envelope of the specular
 * curvature, non-decreasing in R). Linear interpolation over a triangle whose longest edge spans
 * psi_max is off by at most |f''| r^2 / 2 with r <= psi_max / sqrt 3 the smallest enclosing
 * circle (tighter from all three sides: tri_pass; along an edge alone psi^2 / 8), i.e.
 * |f''| psi_max^2 / 6. Since E is monotone, "bound <= delta_g" is "R^2 <= T(psi^2)": a
 * per-material table of thresholds over quarter octaves of psi^2 (plan_table), so a test is a
 * comparison (num <= T den for an edge's interior maximum R^2 = num / den), no log, no sqrt.
 * The kink of max(0, N.L) (vertex N.L of both signs) never passes. The lerp normal's direction
 * sweeps the arc at a non-uniform rate where its length changes (split points, short input
 * normals): edge_skew adds that to psi^2. An edge over 90 degrees never passes: it is split.
 *
 * Error budget of a Gouraud piece: Q9.6 vertex colours (setup_emit_tri_q6, 1/128 level, not the
 * 8-bit colours' 1/2), the device's output rounding (1/2), the curvature (<= delta_g =
 * PLAN_GOURAUD_SHARE/256 of delta): <= 1 level for delta = 0.5.
 *
 * Subdivision (crack-free): an edge is split iff its own test fails (a function of its two
 * endpoints only, symmetric, so both triangles of a shared edge decide alike) and it is at least
 * PLAN_SPLIT_MIN long; the new vertex is the midpoint of the Q12.4 positions (floor), its normal
 * the midpoint of the endpoints' unnormalized lerp normals (the reference's normal at that
 * point, renormalized: not a slerp), its z the lerp corrected to the rounded position by the
 * triangle's depth plane. 1, 2 or 3 split edges give 2, 3 or 4 children; a triangle whose edges
 * all pass but which fails as a whole (a highlight inside) gets its centroid (interior edges
 * only). An input triangle with two failing sides and one passing (the normals change along one
 * direction: long thin triangles, cylinders) is zipped instead: both failing sides get their
 * split points by the same edge rule (so its neighbours' match), and triangles between the two
 * chains run parallel to the passing side (zipper; halving would keep the triangle's shape in
 * every piece, thousands on the bench's `large`; zipping below the input triangle measured
 * 0.4 % worse). Depth <= PLAN_DEPTH_MAX, explicit stack, static vertex pool; what cannot be split
 * further goes per pixel over its own coverage (span_duff_tri: exact per-pixel Phong, Duff's
 * reformulation; reported as SHADE_PHONG), normals from the triangle's planes.
 * A (sub-)triangle whose pieces would cost more than its pixels (cheaper_per_pixel: highlight
 * cores at high n, the kink, wide spreads) goes per pixel at once; below the input triangle it
 * widens the sides its neighbours split (PIECE_WIDE), so the rounded split points leave no gap.
 * A triangle of <= PLAN_FEW_PIXELS pixel centres skips all of it: each pixel by span_duff, its
 * normal from the barycentrics (few_pixels; no vertex normalization, lighting or planes); one
 * under PLAN_QUICK_AREA px that fails the bound even at lower bounds taken from its Q1.14
 * normals goes per pixel before any of it (surely_per_pixel).
 */
#include "firmware/shade/tri.h"

#include <stddef.h>
#include <string.h>

#include "firmware/fixed/fxmath.h"
#include "firmware/shade/span.h"
#include "hal/rast_cmd.h"

/* det(p, q, r) of Q2.30 vectors, in Q.60 after one rounding step (sign is what matters). */
static int64_t
det3(const int32_t p[3], const int32_t q[3], const int32_t r[3])
{
    /* cross(q, r) in Q2.30 (rounded), then dot with p */
    int32_t x[3];

    x[0] = (int32_t)(((int64_t)q[1] * r[2] - (int64_t)q[2] * r[1]) >> 30);
    x[1] = (int32_t)(((int64_t)q[2] * r[0] - (int64_t)q[0] * r[2]) >> 30);
    x[2] = (int32_t)(((int64_t)q[0] * r[1] - (int64_t)q[1] * r[0]) >> 30);
    return q_dot3_64(p, x);
}

unsigned
plan_highlight_tests(const int32_t nu[3][3], const int32_t h[3], q2_30_t cap_lambda)
{
    int64_t cg = Q30_ONE - cap_lambda; /* cos gamma0, Q2.30 */
    int64_t cg2 = (cg * cg) >> 30;     /* cos^2 gamma0 */
    unsigned hits = 0;
    int k;

    if (cap_lambda <= 0) {
        return 0; /* the specular term is never visible */
    }
    for (k = 0; k < 3; k++) {
        /* (a) vertex: lambda_V <= cap_lambda (the cancellation-free form) */
        if (shade_lambda(nu[k], h) <= cap_lambda) {
            hits |= PLAN_HL_VERTEX;
        }
    }
    for (k = 0; k < 3; k++) {
        const int32_t *p = nu[k];
        const int32_t *q = nu[(k + 1) % 3];
        int64_t a = q30_dot3(p, h);
        int64_t b = q30_dot3(q, h);
        int64_t c = q30_dot3(p, q);
        int64_t bac = b - ((a * c) >> 30);
        int64_t abc = a - ((b * c) >> 30);

        if (bac > 0 && abc > 0) {
            /* a^2 + b^2 - 2abc >= cos^2 gamma0 (1 - c^2), all Q.60 (|values| <= 4) */
            int64_t lhs = a * a + b * b - 2 * ((a * b) >> 30) * c;
            int64_t rhs = cg2 * (Q30_ONE - ((c * c) >> 30));

            if (lhs >= rhs) {
                hits |= PLAN_HL_EDGE;
            }
        }
    }
    {
        /* (c) inside: det(H, B, C), det(A, H, C), det(A, B, H) share the sign of det(A, B, C);
         * coplanar normals (det = 0) leave only (a) and (b). */
        int64_t d = det3(nu[0], nu[1], nu[2]);
        int64_t d0 = det3(h, nu[1], nu[2]);
        int64_t d1 = det3(nu[0], h, nu[2]);
        int64_t d2 = det3(nu[0], nu[1], h);

        if (d != 0 && q30_dot3(nu[0], h) > 0 &&
            ((d > 0 && d0 >= 0 && d1 >= 0 && d2 >= 0) ||
             (d < 0 && d0 <= 0 && d1 <= 0 && d2 <= 0))) {
            hits |= PLAN_HL_INSIDE;
        }
    }
    return hits;
}

int
plan_peak_barycentric(const int32_t nu[3][3], const int32_t h[3], int32_t lam[3])
{
    int64_t d[3];
    int64_t dm;
    int64_t sum;
    int k;
    int sh = 0;

    d[0] = det3(h, nu[1], nu[2]);
    d[1] = det3(nu[0], h, nu[2]);
    d[2] = det3(nu[0], nu[1], h);
    /* inside iff all three have one sign (then Sum d = det(A, B, C) up to rounding); H must be
     * on the front of the cone, not the antipode */
    if (q30_dot3(nu[0], h) <= 0 ||
        !((d[0] > 0 && d[1] > 0 && d[2] > 0) || (d[0] < 0 && d[1] < 0 && d[2] < 0))) {
        return 0;
    }
    dm = 0;
    for (k = 0; k < 3; k++) {
        int64_t a = d[k] < 0 ? -d[k] : d[k];

        dm = a > dm ? a : dm;
    }
    while ((dm >> sh) >= ((int64_t)1 << 30)) {
        sh++;
    }
    sum = (d[0] >> sh) + (d[1] >> sh) + (d[2] >> sh);
    if (sum == 0) {
        return 0;
    }
    for (k = 0; k < 3; k++) {
        lam[k] = (int32_t)(((d[k] >> sh) * ((int64_t)1 << 30)) / sum);
    }
    return 1;
}


/* ---- the threshold table ------------------------------------------------------------------- */

/* Share of delta (/256) given to the curvature of a Gouraud piece (the rest: colour rounding
 * 1/128, gradient rounding, the 1/32-px position rounding of split points). */
#ifndef PLAN_GOURAUD_SHARE
#define PLAN_GOURAUD_SHARE 224
#endif
/* psi^2 buckets: quarter octaves from 2^(PLAN_E0 - 60) (below it everything passes) to 4. */
#define PLAN_E0      20
#define PLAN_BUCKETS (4 * (62 - PLAN_E0 + 1))
/* The envelope's grid: every PLAN_GRID_STEP-th entry of the material's power table. */
#define PLAN_GRID_STEP 4
#define PLAN_GRID      (SHADE_POW_LUT_SIZE / PLAN_GRID_STEP)
#define PLAN_NEVER     (-1)

struct plan_table {
    const struct shade_material *m; /* cache key: material, its parameters, delta */
    struct shade_material_params p;
    q8_16_t delta;
    int32_t t[PLAN_BUCKETS]; /* R^2 threshold (Q2.30) per psi^2 bucket; PLAN_NEVER: fails */
    uint32_t rsqrt_n;        /* 1 / sqrt n, Q.16 (edge_skew's specular slope), rounded up */
};

static struct plan_table plan_tab;

/* lambda (Q2.30) of power-table entry i (the inverse of brdf_table_lookup's position). */
static int64_t
grid_lambda(const struct shade_material *m, int i)
{
    int64_t l = (int64_t)(((uint64_t)i << 46) / m->pow_mult);

    return l > Q30_ONE ? Q30_ONE : l;
}

/* (1 - lambda)^(n - 2) from table entry i, <= 1 (n >= 2), Q2.30. */
static int64_t
pow_n2(const struct shade_material *m, int i)
{
    int64_t r = Q30_ONE - grid_lambda(m, i);
    int64_t r2 = (r * r) >> 30;
    int64_t v;

    if (r2 <= 0) {
        return m->p.n == 2 * Q16_ONE ? Q30_ONE : 0;
    }
    v = ((int64_t)m->pow_lut[i] << 30) / r2 + 1;
    return v > Q30_ONE ? Q30_ONE : v;
}

/* max(1, n lambda (2 - lambda)), Q16.16 */
static int64_t
env_u(const struct shade_material *m, int64_t lam)
{
    int64_t u = ((int64_t)m->p.n * ((lam * (2 * (int64_t)Q30_ONE - lam)) >> 30)) >> 30;

    return u > Q16_ONE ? u : Q16_ONE;
}

/*
 * Build the thresholds: sm[i] bounds E over lambda >= lambda_i (interval [l_i, l_i+1]: the
 * decreasing factor at its left end, the increasing one at its right end; the tail beyond the
 * table, lambda in [l_max, 1], with max(1, .) <= n); then for each bucket the smallest i whose
 * S sm[i] fits the budget 6 delta_g / psi^2_hi - C kd gives T = (1 - lambda_i)^2.
 */
static void
plan_table_build(struct plan_table *tb, const struct shade_material *m, q8_16_t delta)
{
    static int64_t sm[PLAN_GRID + 1]; /* Q16.16 */
    uint32_t dmax = m->dif[0] > m->dif[1] ? m->dif[0] : m->dif[1];
    int64_t ckd = (dmax > m->dif[2] ? dmax : m->dif[2]) >> 7; /* Q.16 levels */
    int64_t s = (int64_t)(m->spec >> 7);                       /* 255 ks, Q.16 levels */
    int64_t dg = ((int64_t)(delta > 0 ? delta : 0) * PLAN_GOURAUD_SHARE) >> 8;
    int spec = m->p.ks != 0 && s != 0;
    int b;
    int i;

    tb->m = m;
    tb->p = m->p;
    tb->delta = delta;
    {
        uint32_t sq = fx_isqrt64((uint64_t)(m->p.n > Q16_ONE ? m->p.n : Q16_ONE) << 16);

        tb->rsqrt_n = (uint32_t)(((uint64_t)1 << 32) / sq) + 1; /* sq = sqrt n, Q.16 */
    }
    if (spec && m->p.n >= 2 * Q16_ONE) {
        int64_t n = m->p.n;
        int64_t lmax = grid_lambda(m, SHADE_POW_LUT_SIZE);

        sm[PLAN_GRID] =
            lmax >= Q30_ONE ? 0 : (((n * pow_n2(m, SHADE_POW_LUT_SIZE)) >> 30) * n) >> 16;
        for (i = PLAN_GRID - 1; i >= 0; i--) {
            int64_t e = (n * pow_n2(m, i * PLAN_GRID_STEP)) >> 30;

            e = (e * env_u(m, grid_lambda(m, (i + 1) * PLAN_GRID_STEP))) >> 16;
            e += e >> 6; /* margin for the table's rounding */
            sm[i] = e > sm[i + 1] ? e : sm[i + 1];
        }
    }
    for (b = 0; b < PLAN_BUCKETS; b++) {
        int e = PLAN_E0 + b / 4;
        int q = b % 4;
        int sh = 60 - e;
        int64_t a24 = 24 * dg;
        int64_t a; /* 6 delta_g / psi^2_hi, psi^2_hi = (5 + q) / 4 2^(e - 60): Q.16 levels */
        int64_t room;
        int lo;
        int hi;

        a = sh >= 0 ? (a24 > (INT64_MAX >> sh) ? INT64_MAX / 4 : (a24 << sh) / (5 + q))
                    : (a24 >> -sh) / (5 + q);
        room = a - ckd;
        if (room < 0) {
            tb->t[b] = PLAN_NEVER;
            continue;
        }
        if (!spec || room >= ((int64_t)1 << 46)) {
            tb->t[b] = Q30_ONE;
            continue;
        }
        if (m->p.n < 2 * Q16_ONE) {
            tb->t[b] = 0; /* n < 2: the curvature is unbounded near N.H = 0; only N.H <= 0 */
            continue;
        }
        room <<= 16; /* compare s sm[i] (Q.32) with room (Q.32) */
        if (s * sm[0] <= room) {
            tb->t[b] = Q30_ONE;
            continue;
        }
        if (s * sm[PLAN_GRID] > room) {
            tb->t[b] = 0;
            continue;
        }
        lo = 0; /* s sm[lo] > room >= s sm[hi] */
        hi = PLAN_GRID;
        while (hi - lo > 1) {
            int mid = (lo + hi) / 2;

            if (s * sm[mid] <= room) {
                hi = mid;
            } else {
                lo = mid;
            }
        }
        {
            int64_t r = Q30_ONE - grid_lambda(m, hi * PLAN_GRID_STEP);

            tb->t[b] = (int32_t)((r * r) >> 30);
        }
    }
}

static const struct plan_table *
plan_table_get(const struct shade_material *m, q8_16_t delta)
{
    struct plan_table *tb = &plan_tab;

    /* field by field: memcmp of the padded struct cost ~130 instructions a triangle */
    if (tb->m != m || tb->delta != delta || tb->p.n != m->p.n || tb->p.ks != m->p.ks ||
        tb->p.kd != m->p.kd || tb->p.ka != m->p.ka || tb->p.rgb[0] != m->p.rgb[0] ||
        tb->p.rgb[1] != m->p.rgb[1] || tb->p.rgb[2] != m->p.rgb[2]) {
        plan_table_build(tb, m, delta);
    }
    return tb;
}

/* The bucket of psi^2 (Q.60): -1 below the table (always passes). */
static int
psi2_bucket(uint64_t psi2)
{
    int e;

    if (psi2 < ((uint64_t)1 << PLAN_E0)) {
        return -1;
    }
    e = 63 - q_clz64(psi2);
    if (e > 62) {
        return PLAN_BUCKETS - 1;
    }
    return 4 * (e - PLAN_E0) + (int)((psi2 >> (e - 2)) & 3);
}

static int32_t
plan_threshold(const int32_t *tab, uint64_t psi2, int slack)
{
    int b = psi2_bucket(psi2);

    if (b < 0) {
        return Q30_ONE;
    }
    b += slack;
    return tab[b < PLAN_BUCKETS ? b : PLAN_BUCKETS - 1];
}

/* ---- vertices and edges --------------------------------------------------------------------- */

/* Unnormalized normals carry Q1.14 << PLAN_NS_SHIFT (midpoints of sums stay exact enough). */
#define PLAN_NS_SHIFT 14

struct pv {
    int32_t x, y;   /* Q12.16: split points exact (12 halvings of Q12.4 fit) */
    uint32_t z;     /* Q0.32 at the exact (x, y): what midpoints and centroids average */
    uint32_t zq;    /* Q0.32 at the rounded Q12.4 position: the device's depth of the vertex */
    int32_t ns[3];  /* unnormalized lerp normal */
    int32_t nu[3];  /* unit, Q2.30 */
    int32_t len;    /* |ns| (ns units): the lerp's skew between unequal lengths */
    q2_30_t d, h;   /* N.L, N.H */
    int16_t q6[3];  /* shaded colour, Q9.6 */
    uint8_t on;     /* bit i: on the input triangle's edge i (vertex i -> i + 1) */
};

struct pe {
    uint64_t psi2;   /* psi^2 upper bound, Q.60 */
    int64_t num;     /* interior maximum: R^2 = num (Q.60) / den (Q2.30) */
    int32_t den;     /* 0: no interior maximum, R^2 = r2 */
    int32_t r2;
    uint8_t term;    /* N.L changes sign along the edge */
    uint8_t longish; /* long enough to be split */
    uint8_t wide;    /* over 90 degrees: the psi^2 bound and the envelope's premises fail */
};

#ifndef PLAN_SPLIT_MIN
#define PLAN_SPLIT_MIN (6 << 16) /* Q12.16: edges shorter than 6 px (max |dx|, |dy|) stay whole */
#endif
#ifndef PLAN_EDGE_SLACK
#define PLAN_EDGE_SLACK 0 /* buckets: an edge passes with headroom, so its triangles mostly do */
#endif
/* Every split at least halves the area (>= 1/512 px^2 in Q12.4), so depth stays below 32 from
 * 2048 px; the limit is a backstop. Pool: vertices of one input triangle. */
#define PLAN_DEPTH_MAX 32
#define PLAN_ZIP_MAX   1024 /* split points on one side of a zipped triangle */
#define PLAN_STACK     (3 * PLAN_DEPTH_MAX + 2 + 2 * PLAN_ZIP_MAX) /* a zipped one's triangles */
#define PLAN_POOL      4096
#define PLAN_HASH      8192 /* midpoint cache, power of two, > PLAN_POOL */

static struct pv pool[PLAN_POOL];
static struct {
    uint32_t key;
    uint16_t mid;
    uint16_t gen;
} mids[PLAN_HASH];
static uint16_t mid_gen;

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

static void
edge_info(const struct pv *p, const struct pv *q, struct pe *e, uint32_t rsqrt_n)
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

static int
edge_pass(const int32_t *tab, const struct pe *e)
{
    /* along the edge alone linear interpolation is off by |f''| psi^2 / 8: the table's psi^2 / 6
     * at 3/4 of psi^2 */
    return !e->term && !e->wide &&
           edge_below(e, plan_threshold(tab, e->psi2 - (e->psi2 >> 2), PLAN_EDGE_SLACK));
}

/*
 * The psi^2 at which the table's |f''| psi^2 / 6 bounds a triangle of squared sides A >= B >= C
 * (a = A, quarter_sum = (A + B + C) / 4): its smallest enclosing circle has r^2 <= max(A / 4,
 * (2A + B + C) / 12) (A / 4 when obtuse; A / 3 only when equilateral), and |f''| r^2 / 2 is that
 * at max(3A / 4, (A + A + B + C) / 4): a grid's right triangles get a quarter more room.
 */
static uint64_t
enclosing_psi2(uint64_t a, uint64_t quarter_sum)
{
    uint64_t acute = (a >> 2) + quarter_sum;

    return acute > a - (a >> 2) ? acute : a - (a >> 2);
}

/* The whole (sub-)triangle meets the Gouraud bound. */
static int
tri_pass(const int32_t *tab, const struct pv *v[3], const struct pe e[3])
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
    t = plan_threshold(tab, enclosing_psi2(psi2, quarter_sum), 0);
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

/* The colour of a vertex at unit normal u: the exact model, Q9.6. */
static void
pv_colour(struct tri_job *j, struct pv *p, const int32_t u[3])
{
    q8_16_t val[3];
    int c;

    (void)shade_eval_unit(&j->env, u, val);
    for (c = 0; c < 3; c++) {
        int32_t v = (val[c] + (1 << 9)) >> 10;

        p->q6[c] = (int16_t)(v < 0 ? 0 : (v > 0x7fff ? 0x7fff : v));
    }
}

/* An input normal (Q1.14 components a, b, c) of unit length within 2^-12 (the wire's
 * rounding): its length counts as exactly 1, so edges between two of them skip edge_skew. The
 * skew left out is <= slope psi 2^-13 (the slope: <= C kd, or E(R) / sqrt n <= 4100 levels/rad
 * at n = 1000, times the psi that pass there): < 0.01 level. */
static int
unit_q14(int32_t a, int32_t b, int32_t c)
{
    int32_t d = (int32_t)((uint32_t)(a * a) + (uint32_t)(b * b) + (uint32_t)(c * c)) - (1 << 28);

    return d >= -(1 << 17) && d <= (1 << 17);
}

/*
 * The decision data of a vertex whose ns (and, if have_unit, nu) is set: nu, N.L, N.H, from ns
 * alone, so both sides of an edge see the same. dns: the colour's normal is ns + dns (the
 * reference's normal at the rounded position), lit here; NULL: an input vertex, lit only when
 * the triangle is not drawn per pixel as a whole (pv_colour on nu).
 */
static void
pv_light(struct tri_job *j, struct pv *p, int have_unit, const int32_t *dns)
{
    if (!have_unit && fx_normalize3(p->ns, p->nu) != 0) {
        p->nu[0] = 0;
        p->nu[1] = 0;
        p->nu[2] = -Q30_ONE;
    }
    if (have_unit && unit_q14(p->ns[0] >> PLAN_NS_SHIFT, p->ns[1] >> PLAN_NS_SHIFT,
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
            pv_colour(j, p, p->nu);
            return;
        }
        if (fx_normalize3(n, u) != 0) {
            u[0] = 0;
            u[1] = 0;
            u[2] = -Q30_ONE;
        }
        pv_colour(j, p, u);
    }
}

/*
 * A failing (sub-)triangle: is per pixel cheaper than subdividing it? The pieces needed: psi^2
 * shrinks with their area, so ~psi^2 / psi^2_ok pieces, psi^2_ok the largest bucket whose
 * threshold admits the triangle's R^2 (pessimistic: R is the triangle's largest N.H, so most
 * pieces need fewer; zip: the triangle will be zipped, ~2 psi / psi_ok strips); against per
 * pixel at ~150 instructions a pixel plus ~1500 a triangle.
 * PLAN_PIECE_COST and PLAN_PIECE_MIN are tuned on make bench for that pessimism (a piece costs
 * ~3000-4000 instructions; 1800 and 18 px cost 0.3-2 % more over the scenes, 36 px 2-4 %).
 */
#ifndef PLAN_FEW_PIXELS
#define PLAN_FEW_PIXELS 18 /* triangles of <= 18 pixel centres: each pixel exactly (was 4 when
                            * few_pixels set up normal planes and lit vertices first, 12 before
                            * span_duff; 24 measures the same: PLAN_SMALL_BOX binds) */
#endif
#define PLAN_SMALL_BOX 32 /* bbox pixels counted one by one (<= 32: offsets i + 8 j fit 8 bits) */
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
static int
cheaper_per_pixel(const int32_t *tab, const struct pv *v[3], const struct pe e[3], int64_t d,
                  int zip)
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
    b0 = psi2_bucket(psi2);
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

/* Twice the area of a (sub-)triangle in (1/16 px)^2, from its Q12.16 positions. */
static int64_t
area2(const struct pv *v[3])
{
    int64_t d = (int64_t)(v[1]->x - v[0]->x) * (v[2]->y - v[0]->y) -
                (int64_t)(v[2]->x - v[0]->x) * (v[1]->y - v[0]->y);

    return (d < 0 ? -d : d) >> 24;
}

/* st->pieces is 8 bits: saturate (a subdivided triangle may have thousands). */
static void
count_piece(struct tri_job *j)
{
    j->st->pieces += j->st->pieces < UINT8_MAX;
}

/* ---- the per-triangle driver ---------------------------------------------------------------- */

struct plan_run {
    struct tri_job *j;
    const int32_t *tab;
    uint32_t rsqrt_n;
    struct setup_tri root;       /* the input triangle's setup (coverage, z plane) */
    struct setup_vertex rsv[3];
    struct setup_plane npl[3];   /* its normal planes (Q1.14 -> Q2.30), once needed */
    struct duff_plane dpl;       /* and span_duff's per-plane part (their dx) */
    int have_npl;
    struct setup_cfg cfg;        /* pieces: no culling (their facing is the root's) */
    int redge[3];                /* input edge i -> the root setup's edge index */
    int clip_root;               /* per-pixel runs clipped to the input triangle (PIECE_WIDE) */
    int npool;
};

/*
 * A small input triangle's verdict before any normalization, from its Q1.14 normals when all
 * three are unit within 2^-12 (unit_q14): lower bounds for what tri_pass tests, the chords'
 * squares less 2^-10 for psi^2 (|u - n| <= 2^-12 per normal), the enclosing-circle psi^2 from
 * those, and R >= the largest vertex N.H less 2^-12. If R^2 exceeds the table's threshold even
 * there, tri_pass fails, and a triangle this small goes per pixel: without the unit normals,
 * lighting and edge data (~1.5-2 k instructions). Under 2 PLAN_PIECE_MIN px that is what
 * cheaper_per_pixel would choose anyway (>= 2 pieces); up to PLAN_QUICK_AREA it is a policy,
 * tuned on make bench (sums at n = 10 / 100 / 1000 against 24 px: 36 px -1.7 / -1.5 / -1.6 %,
 * 64 px -3.1 / -2.4 / -2.7 %, 128 px -4.3 / -2.7 / -2.7 %; sphere-fine at n = 1000 +3 %; with
 * span_duff's cheaper pixels, 512 px would save 0.1-0.3 % more, but then test_plan's watertight
 * spheres are never subdivided, and the crack test would test nothing).
 */
#ifndef PLAN_QUICK_AREA
#define PLAN_QUICK_AREA 128 /* px */
#endif

static int
surely_per_pixel(const struct plan_run *r, const struct tri_job *j)
{
    const int32_t *h = j->env.lt->h;
    uint64_t c2[3];
    uint64_t a = 0;
    uint64_t quarter_sum = 0;
    int64_t rmax = 0;
    int32_t t;
    int k;

    if ((r->root.d >> 9) >= PLAN_QUICK_AREA) {
        return 0;
    }
    for (k = 0; k < 3; k++) {
        const int16_t *p = j->v[k].n;

        if (!unit_q14(p[0], p[1], p[2])) {
            return 0; /* also keeps the chords' squares below in range (|d| <= 2^15 + 2^3) */
        }
    }
    for (k = 0; k < 3; k++) {
        const int16_t *p = j->v[k].n;
        const int16_t *q = j->v[(k + 1) % 3].n;
        uint32_t d2 = 0;
        int64_t nh;
        int c;

        for (c = 0; c < 3; c++) {
            int32_t d = p[c] - q[c];

            d2 += (uint32_t)(d * d); /* Q.28, < 3 2^30 */
        }
        c2[k] = d2 > (1u << 18) ? (uint64_t)(d2 - (1u << 18)) << 32 : 0; /* Q.60 */
        nh = ((int64_t)p[0] * h[0] + (int64_t)p[1] * h[1] + (int64_t)p[2] * h[2]) >> 14;
        rmax = nh > rmax ? nh : rmax;
    }
    for (k = 0; k < 3; k++) {
        a = c2[k] > a ? c2[k] : a;
        quarter_sum += c2[k] >> 2;
    }
    t = plan_threshold(r->tab, enclosing_psi2(a, quarter_sum), 0);
    rmax -= (int64_t)1 << 18; /* N.H of the unit normal >= the Q1.14 one's less 2^-12 */
    if (t >= Q30_ONE) {
        return 0;
    }
    return t < 0 || (rmax > 0 && ((rmax * rmax) >> 30) > t);
}

/* Q12.16 -> Q12.4, rounded to nearest (ties up): the device's position of a split point */
static int32_t
to_q4(int32_t x16)
{
    return (x16 + (1 << 11)) >> 12;
}

/* The root's normal planes (Q1.14 x 2^16 per px), set up once needed. */
static void
need_planes(struct plan_run *r)
{
    int c;

    if (!r->have_npl) {
        int32_t a[3][3];

        for (c = 0; c < 3; c++) {
            a[0][c] = r->j->v[0].n[c];
            a[1][c] = r->j->v[1].n[c];
            a[2][c] = r->j->v[2].n[c];
        }
        setup_planes3_orig(&r->root, a[0], a[1], a[2], r->npl);
        {
            const int32_t dx[3] = {r->npl[0].dx, r->npl[1].dx, r->npl[2].dx};

            span_duff_prepare(&r->dpl, &r->j->env, dx);
        }
        r->have_npl = 1;
    }
}

/*
 * A split point p at its exact Q12.16 position with the lerp z and ns there: the rounded
 * position's offset (Q.16 px) moves z along the depth plane (Q24.7 per px = Q0.32 / 2) to the
 * device's depth zq and gives the normal correction dns (planes Q1.30 per px, ns Q1.28); then
 * light it. z and ns stay those of the exact position, so a split point of split points is
 * still the lerp at its own exact position: averaging rounded depths instead put the crease of
 * two meeting faces off by ~1/32 px of depth a level, enough to win the z test there.
 */
static void
place(struct plan_run *r, struct pv *p, uint64_t zlerp)
{
    int64_t ox = (int64_t)to_q4(p->x) * 4096 - p->x; /* not << 12: x < 0 is valid */
    int64_t oy = (int64_t)to_q4(p->y) * 4096 - p->y;
    int64_t z = (int64_t)zlerp + ((r->root.z.dx * ox + r->root.z.dy * oy) >> 15);
    int32_t dns[3];
    int c;

    p->z = (uint32_t)zlerp;
    p->zq = (uint32_t)(z < 0 ? 0 : (z > (int64_t)UINT32_MAX ? (int64_t)UINT32_MAX : z));
    need_planes(r);
    for (c = 0; c < 3; c++) {
        dns[c] = (int32_t)((r->npl[c].dx * ox + r->npl[c].dy * oy) >> 18);
    }
    pv_light(r->j, p, 0, dns);
}

/* The midpoint of edge (a, b), shared through the cache so both sides evaluate it once. */
static int
midpoint(struct plan_run *r, int a, int b)
{
    uint32_t key = a < b ? (uint32_t)a << 16 | (uint32_t)b : (uint32_t)b << 16 | (uint32_t)a;
    uint32_t h = (key * 2654435761u) >> (32 - 13);
    const struct pv *p = &pool[a];
    const struct pv *q = &pool[b];
    struct pv *m;
    int32_t sx = p->x + q->x;
    int32_t sy = p->y + q->y;
    int c;

    while (mids[h].gen == mid_gen) {
        if (mids[h].key == key) {
            return mids[h].mid;
        }
        h = (h + 1) & (PLAN_HASH - 1);
    }
    m = &pool[r->npool];
    m->x = sx >> 1; /* exact: Q12.16 holds 12 halvings of Q12.4 */
    m->y = sy >> 1;
    m->on = p->on & q->on;
    for (c = 0; c < 3; c++) {
        m->ns[c] = (int32_t)(((int64_t)p->ns[c] + q->ns[c]) >> 1);
    }
    place(r, m, ((uint64_t)p->z + q->z) >> 1);
    mids[h].key = key;
    mids[h].mid = (uint16_t)r->npool;
    mids[h].gen = mid_gen;
    return r->npool++;
}

static int
centroid(struct plan_run *r, const int v[3])
{
    const struct pv *a = &pool[v[0]];
    const struct pv *b = &pool[v[1]];
    const struct pv *d = &pool[v[2]];
    struct pv *m = &pool[r->npool];
    int32_t sx = a->x + b->x + d->x;
    int32_t sy = a->y + b->y + d->y;
    int c;

    m->x = sx / 3; /* interior: any deterministic rounding */
    m->y = sy / 3;
    m->on = 0;
    for (c = 0; c < 3; c++) {
        m->ns[c] = (int32_t)(((int64_t)a->ns[c] + b->ns[c] + d->ns[c]) / 3);
    }
    place(r, m, ((uint64_t)a->z + b->z + d->z) / 3);
    return r->npool++;
}

static void
to_sv(const struct pv *p, struct setup_vertex *sv)
{
    sv->x = to_q4(p->x);
    sv->y = to_q4(p->y);
    sv->z = p->zq >> 8;
    sv->r = sv->g = sv->b = 0;
}

/* Per pixel (span_duff) over the coverage of t (setup's span iterator: the
 * rasterizer's rule; for small boxes too, since it has no 64-bit division left, measured cheaper
 * than scanning the box). */
static int
per_pixel(struct plan_run *r, const struct setup_tri *t)
{
    struct duff_target o = {r->j->dev, &r->root, r->clip_root ? &r->root : NULL, r->j->st};

    need_planes(r);
    r->j->t = &r->root;
    return span_duff_tri(&r->dpl, r->npl, t, &o);
}

/*
 * Split points are rounded to 1/16 px, so a piece's side on an input edge may leave that edge
 * by <= 1/32 px. Outline pixels must not move (the reference covers exactly the input
 * triangles), so such a side takes the input edge's own function (top-left bit included), on a
 * bbox grown by a pixel within the root's: inside the input triangle the pieces still tile
 * exactly (their interior edges are shared), and its outline is the unsplit one.
 */
static void
on_root_edges(const struct plan_run *r, struct setup_tri *t, const struct setup_vertex sv[3],
              const int v[3])
{
    const struct setup_tri *rt = &r->root;
    int16_t bx0 = t->bx0 - 1 > rt->bx0 ? t->bx0 - 1 : rt->bx0;
    int16_t by0 = t->by0 - 1 > rt->by0 ? t->by0 - 1 : rt->by0;
    int k;

    for (k = 0; k < 3; k++) {
        unsigned on = pool[v[t->v[k] - sv]].on & pool[v[t->v[(k + 1) % 3] - sv]].on;

        t->c[k] += (int64_t)t->a[k] * (bx0 - t->bx0) + (int64_t)t->b[k] * (by0 - t->by0);
        if (on != 0) {
            int kr = r->redge[on & 1 ? 0 : (on & 2 ? 1 : 2)];

            t->a[k] = rt->a[kr];
            t->b[k] = rt->b[kr];
            t->bias[k] = rt->bias[kr];
            t->c[k] = rt->c[kr] + (int64_t)rt->a[kr] * (bx0 - rt->bx0) +
                      (int64_t)rt->b[kr] * (by0 - rt->by0);
            t->tl = (t->tl & ~RAST_DRAW_TL(k)) | (rt->tl & RAST_DRAW_TL(kr) ? RAST_DRAW_TL(k) : 0);
        }
    }
    t->bx0 = bx0;
    t->by0 = by0;
    t->bx1 = t->bx1 + 1 < rt->bx1 ? t->bx1 + 1 : rt->bx1;
    t->by1 = t->by1 + 1 < rt->by1 ? t->by1 + 1 : rt->by1;
}

/*
 * A sub-triangle drawn per pixel instead of split (PIECE_WIDE) leaves whole the edges that fail
 * their test, while the neighbour across each of them splits it: the neighbour's split points,
 * rounded to 1/16 px, lie within 1/32 px per axis (sqrt 2 / 32 px) of the exact edge, and so do
 * the edge's own rounded ends: the neighbour's polyline stays within sqrt 2 / 16 = 0.088 px of
 * this side's line, and pixel centres between the two would belong to neither. Those sides
 * (never an input edge: a piece's side on one takes the input edge's own function) are widened
 * by (|a| + |b|) 3 / 32 >= 0.094 |grad E|, i.e. >= 0.094 px: such centres are drawn twice (both
 * within the bound, at the input triangle's depths), none is left out; the widened piece is
 * clipped to the input triangle (clip_root), so the outline stays the unsplit one.
 */
enum piece_kind { PIECE_PIXELS, PIECE_GOURAUD, PIECE_WIDE };

static void
widen_split_sides(struct setup_tri *t, const struct setup_vertex sv[3], unsigned split_mask)
{
    int k;

    for (k = 0; k < 3; k++) {
        int i = (int)(t->v[k] - sv);
        int n = (int)(t->v[(k + 1) % 3] - sv);
        int edge = (i + 1) % 3 == n ? i : n; /* v[edge] -> v[edge + 1] in plan_draw's order */
        int32_t a = t->a[k] < 0 ? -t->a[k] : t->a[k];
        int32_t b = t->b[k] < 0 ? -t->b[k] : t->b[k];

        if (split_mask & (1u << edge)) {
            t->c[k] += ((int64_t)a + b) * 3 / 32 + 1;
        }
    }
}

/* One piece: a TRI with the vertices' Q9.6 colours, or per pixel (widened: PIECE_WIDE). */
static int
piece(struct plan_run *r, const int v[3], enum piece_kind kind, unsigned split_mask)
{
    struct setup_vertex sv[3];
    struct setup_tri t;
    int16_t q6[3][3];
    int err;
    int k;

    for (k = 0; k < 3; k++) {
        to_sv(&pool[v[k]], &sv[k]);
        memcpy(q6[k], pool[v[k]].q6, sizeof(q6[k]));
    }
    /* a TRI piece needs no kept depth plane (the TRI writer computes it at the moved bbox) */
    err = kind == PIECE_GOURAUD ? setup_triangle_tri(&t, sv, &r->cfg)
                                : setup_triangle(&t, sv, &r->cfg);
    if (err != 0 || t.bx0 >= t.bx1 || t.by0 >= t.by1) {
        return err < 0 ? err : 0;
    }
    if (t.swapped == r->root.swapped) {
        on_root_edges(r, &t, sv, v); /* also grows the bbox by the pixel widening may need */
        if (kind == PIECE_WIDE) {
            widen_split_sides(&t, sv, split_mask);
        }
    }
    if (kind != PIECE_GOURAUD) {
        r->clip_root = kind == PIECE_WIDE;
        err = per_pixel(r, &t);
        r->clip_root = 0;
        return err;
    }
    err = setup_emit_tri_q6(r->j->dev, &t, (const int16_t(*)[3])q6);
    if (err == 0) {
        count_piece(r->j);
    }
    return err;
}

/*
 * The covered pixel centres of a triangle whose bbox has at most PLAN_SMALL_BOX pixels (setup's
 * own edge functions, the rasterizer's rule): their count, offsets in px[] (i + 8 j, row-major);
 * -1 for a larger bbox (or one wider than 8 px), and for the rare triangle whose edge values
 * or twice-area d do not fit few_pixels' 32-bit arithmetic (d >= 2^16, 128 px^2: a clipped
 * one, or a long sliver): it then takes the general path.
 */
#define PLAN_FEW_D (1 << 16)
static int
small_cover(const struct setup_tri *t, uint8_t px[PLAN_SMALL_BOX])
{
    int w = t->bx1 - t->bx0;
    int h = t->by1 - t->by0;
    int32_t e0, e1, e2;
    int n = 0;
    int x;
    int y;
    int k;

    if (w * h > PLAN_SMALL_BOX || w > 8 || t->d >= PLAN_FEW_D) {
        return -1;
    }
    for (k = 0; k < 3; k++) {
        /* |c| < 2^29 and |a|, |b| = 16 |dy|, 16 |dx| < 2^20 (Q12.4 vertices): every value below
         * (x <= 7, y <= 31) stays within int32 */
        if ((uint64_t)(t->c[k] + (1 << 29)) >= (1u << 30)) {
            return -1;
        }
    }
    e0 = (int32_t)t->c[0] + t->bias[0];
    e1 = (int32_t)t->c[1] + t->bias[1];
    e2 = (int32_t)t->c[2] + t->bias[2];
    for (y = 0; y < h; y++) {
        int32_t f0 = e0;
        int32_t f1 = e1;
        int32_t f2 = e2;

        for (x = 0; x < w; x++) {
            if ((f0 | f1 | f2) >= 0) {
                px[n++] = (uint8_t)(x + 8 * y);
            }
            f0 += t->a[0];
            f1 += t->a[1];
            f2 += t->a[2];
        }
        e0 += t->b[0];
        e1 += t->b[1];
        e2 += t->b[2];
    }
    return n;
}

/*
 * The lerp normal at a covered pixel centre (Q2.30, as the normal planes give it) from the
 * barycentrics: edge k's value e[k] there (unbiased, in [0, d]) weighs the vertex opposite to
 * it, nv[k], so N = sum e[k] nv[k] 2^16 / d, exact up to setup's reciprocal of d (relative error
 * < 2^-29) and one floor. |sum| <= d max|n| < 2^31 (d < PLAN_FEW_D, Q1.14 components).
 */
static void
few_normal(const struct setup_tri *t, const int32_t nv[3][3], const int32_t e[3], int32_t n[3])
{
    /* (sum recip) >> sh with sh = rshift - 12 = bits(d) + 15 in [16, 31] (d < 2^16): the two
     * words of the product, shifted as 32-bit words */
    unsigned sh = t->rshift - 12;
    int c;

    for (c = 0; c < 3; c++) {
        int32_t sum = e[0] * nv[0][c] + e[1] * nv[1][c] + e[2] * nv[2][c];
        int64_t p = (int64_t)sum * t->recip;

        n[c] = (int32_t)((uint32_t)(p >> 32) << (32 - sh) | (uint32_t)p >> sh);
    }
}

/*
 * A triangle of a few pixel centres: each pixel exactly (span_duff on its own normal); cheaper than
 * lighting three vertices, and within the per-pixel kernel's bound. No normal planes: each
 * run's first normal (and, once, the normal's x increment) from the barycentrics; pixels
 * next to each other in a row are one run, one PIXELS command.
 */
static int
few_pixels(struct plan_run *r, const uint8_t px[PLAN_SMALL_BOX], int n)
{
    const struct setup_tri *t = &r->root;
    struct duff_plane pl;
    int32_t nv[3][3];
    int32_t n0[3];
    int32_t dn[3];
    int32_t e[3];
    struct duff_target o = {r->j->dev, t, NULL, r->j->st};
    int err = 0;
    int i;
    int k;

    for (k = 0; k < 3; k++) {
        const q1_14_t *vn = r->j->v[t->v[(k + 2) % 3] - r->rsv].n;

        nv[k][0] = vn[0];
        nv[k][1] = vn[1];
        nv[k][2] = vn[2];
    }
    r->j->t = t;
    /* the normal's x increment, the same for every run (the normal is affine): the same sum
     * over the edges' x increments a_k (sum a_k = 0; |a_k| = 16 |dy| < 2^14 in a box of <=
     * PLAN_SMALL_BOX px, so |sum a_k nv_k| < 3 2^28, in few_normal's range); only runs of
     * two or more pixels use it */
    dn[0] = dn[1] = dn[2] = 0;
    for (i = 0; i + 1 < n; i++) {
        if (px[i + 1] == px[i] + 1 && (px[i] & 7) != 7) {
            few_normal(t, (const int32_t(*)[3])nv, t->a, dn);
            break;
        }
    }
    span_duff_prepare(&pl, &r->j->env, dn);
    for (i = 0; i < n && err == 0;) {
        int x = px[i] & 7;
        int y = px[i] >> 3;
        int w = 1;

        while (i + w < n && px[i + w] == px[i] + w && (px[i] + w) >> 3 == y) {
            w++;
        }
        for (k = 0; k < 3; k++) {
            e[k] = (int32_t)t->c[k] + t->a[k] * x + t->b[k] * y;
        }
        few_normal(t, (const int32_t(*)[3])nv, e, n0);
        err = span_duff_emit(&pl, n0, t->by0 + y, t->bx0 + x, w, &o);
        i += w;
    }
    return err;
}

/* Split the pieces of one stack entry: children pushed on stk (<= 4). */
struct plan_tri {
    uint16_t v[3];
    uint8_t depth;
};

static int
len_q4(const struct pv *p, const struct pv *q)
{
    int32_t dx = p->x - q->x;
    int32_t dy = p->y - q->y;

    dx = dx < 0 ? -dx : dx;
    dy = dy < 0 ? -dy : dy;
    return dx > dy ? dx : dy;
}

static int
push(struct plan_tri *stk, int sp, int a, int b, int c, int depth)
{
    stk[sp].v[0] = (uint16_t)a;
    stk[sp].v[1] = (uint16_t)b;
    stk[sp].v[2] = (uint16_t)c;
    stk[sp].depth = (uint8_t)depth;
    return sp + 1;
}

/* Children of v by the split mask (bit k: edge v[k] -> v[k+1] split at m[k]). */
static int
split(struct plan_tri *stk, int sp, const int v[3], const int m[3], unsigned mask, int d)
{
    int k;

    if (mask == 7) {
        sp = push(stk, sp, v[0], m[0], m[2], d);
        sp = push(stk, sp, m[0], v[1], m[1], d);
        sp = push(stk, sp, m[2], m[1], v[2], d);
        return push(stk, sp, m[0], m[1], m[2], d);
    }
    for (k = 0; k < 3; k++) {
        int a = v[k];
        int b = v[(k + 1) % 3];
        int c = v[(k + 2) % 3];

        if (mask == 1u << k) {
            sp = push(stk, sp, a, m[k], c, d);
            return push(stk, sp, m[k], b, c, d);
        }
        if (mask == ((1u << k) | (1u << (k + 1) % 3))) {
            int mk = m[k];
            int ml = m[(k + 1) % 3];

            sp = push(stk, sp, mk, b, ml, d);
            /* the quad a, mk, ml, c along its shorter diagonal (an interior edge: free) */
            if (len_q4(&pool[a], &pool[ml]) <= len_q4(&pool[mk], &pool[c])) {
                sp = push(stk, sp, a, mk, ml, d);
                return push(stk, sp, a, ml, c, d);
            }
            sp = push(stk, sp, a, mk, c, d);
            return push(stk, sp, mk, ml, c, d);
        }
    }
    return sp;
}

/*
 * The split points of side (a, b) by the edges' own rule (split at the midpoint while the part
 * fails its test and is long enough: what subdivision gives that side, so the triangle across
 * it gets the same points), in order from a (a excluded, b included) at ch[], with their
 * parameters along the side (2^-31 units) at t[]. Returns how many.
 */
#define PLAN_T_ONE (1u << 31)
static int
side_points(struct plan_run *r, int a, int b, int depth, uint16_t *ch, uint32_t *t)
{
    struct {
        uint16_t p, q;
        uint8_t depth;
        uint32_t tp, tq;
    } st[PLAN_DEPTH_MAX + 2];
    int sp = 1;
    int n = 0;

    st[0].p = (uint16_t)a;
    st[0].q = (uint16_t)b;
    st[0].depth = (uint8_t)depth;
    st[0].tp = 0;
    st[0].tq = PLAN_T_ONE;
    while (sp > 0) {
        __typeof__(st[0]) s = st[--sp];
        struct pe e;

        edge_info(&pool[s.p], &pool[s.q], &e, r->rsqrt_n);
        if (e.longish && !edge_pass(r->tab, &e) && s.depth < PLAN_DEPTH_MAX &&
            r->npool + 3 <= PLAN_POOL && n + sp + 2 < PLAN_ZIP_MAX) {
            int m = midpoint(r, s.p, s.q);
            uint32_t tm = s.tp + ((s.tq - s.tp) >> 1);

            /* the far half below the near one: in order from a */
            st[sp].p = (uint16_t)m;
            st[sp].q = s.q;
            st[sp].depth = (uint8_t)(s.depth + 1);
            st[sp].tp = tm;
            st[sp].tq = s.tq;
            sp++;
            st[sp].p = s.p;
            st[sp].q = (uint16_t)m;
            st[sp].depth = (uint8_t)(s.depth + 1);
            st[sp].tp = s.tp;
            st[sp].tq = tm;
            sp++;
        } else {
            ch[n] = s.q;
            t[n] = s.tq;
            n++;
        }
    }
    return n;
}

/*
 * A triangle (b, v1, v2) whose two sides from b fail and whose third side passes: the normals
 * change along one direction (a band of a cylinder, a long thin triangle). Midpoint subdivision
 * would halve it in both directions at every level, into pieces as thin as the triangle is long
 * and thin; instead both failing sides get their own split points (side_points: the same as
 * subdivision would give them) and the triangle is zipped between the two chains, each new
 * triangle joining the points nearest in parameter, so its cross sides run parallel to the
 * passing side (e.g. the bench's `large`: vertical strips). The triangles are pushed at depth
 * d; every one goes through the usual tests (an interior side that fails is split, the same
 * way from both triangles that share it). (b, v1, v2) has the orientation of the triangle.
 * Returns the new stack depth (only the input triangle is zipped, on an empty stack: the
 * < 2 PLAN_ZIP_MAX triangles and the depth-first subdivision of each fit PLAN_STACK).
 */
static int
zipper(struct plan_run *r, struct plan_tri *stk, int sp, int b, int v1, int v2, int d)
{
    static uint16_t c1[PLAN_ZIP_MAX], c2[PLAN_ZIP_MAX];
    static uint32_t t1[PLAN_ZIP_MAX], t2[PLAN_ZIP_MAX];
    int n1 = side_points(r, b, v1, d - 1, c1, t1);
    int n2 = side_points(r, b, v2, d - 1, c2, t2);
    int i = 0;
    int k = 0;

    sp = push(stk, sp, b, c1[0], c2[0], d);
    while (i < n1 - 1 || k < n2 - 1) {
        if (k == n2 - 1 || (i < n1 - 1 && t1[i + 1] <= t2[k + 1])) {
            sp = push(stk, sp, c1[i], c1[i + 1], c2[k], d);
            i++;
        } else {
            sp = push(stk, sp, c1[i], c2[k + 1], c2[k], d);
            k++;
        }
    }
    return sp;
}

int
plan_draw(struct tri_job *j)
{
    static struct plan_run run;
    struct plan_run *r = &run;
    static struct plan_tri stk[PLAN_STACK];
    int sp;
    int err;
    int k;

    j->st->method = SHADE_GOURAUD;
    r->j = j;
    r->have_npl = 0;
    for (k = 0; k < 3; k++) {
        r->rsv[k] = (struct setup_vertex){j->v[k].x, j->v[k].y, j->v[k].z >> 8, 0, 0, 0};
    }
    err = setup_triangle(&r->root, r->rsv, j->cfg);
    if (err != 0) {
        return err < 0 ? err : 0;
    }
    if (r->root.bx0 >= r->root.bx1 || r->root.by0 >= r->root.by1) {
        return 0;
    }
    {
        uint8_t px[PLAN_SMALL_BOX];
        int n = small_cover(&r->root, px);

        if (n == 0) {
            return 0; /* no pixel centre: nothing to draw, no evaluation at all */
        }
        if (n > 0 && n <= PLAN_FEW_PIXELS) {
            j->st->method = SHADE_PHONG;
            j->st->pieces = 1;
            return few_pixels(r, px, n);
        }
    }
    {
        const struct plan_table *tb = plan_table_get(j->env.m, j->env.delta);

        r->tab = tb->t;
        r->rsqrt_n = tb->rsqrt_n;
    }
    if (surely_per_pixel(r, j)) {
        j->st->method = SHADE_PHONG;
        j->st->pieces = 1;
        return per_pixel(r, &r->root);
    }
    tri_unit_normals(j);
    for (k = 0; k < 3; k++) {
        /* root setup edge k runs from rsv[a] to rsv[b]: input edge min(a, b) unless {0, 2} */
        int a = (int)(r->root.v[k] - r->rsv);
        int b = (int)(r->root.v[(k + 1) % 3] - r->rsv);

        r->redge[(a + 1) % 3 == b ? a : b] = k;
    }
    r->cfg = *j->cfg;
    r->cfg.cull = SETUP_CULL_NONE;
    for (k = 0; k < 3; k++) {
        struct pv *p = &pool[k];
        int c;

        p->x = j->v[k].x * (1 << 12);
        p->y = j->v[k].y * (1 << 12);
        p->z = j->v[k].z;
        p->zq = p->z;
        p->on = (uint8_t)(1u << k | 1u << (k + 2) % 3);
        for (c = 0; c < 3; c++) {
            p->ns[c] = (int32_t)j->v[k].n[c] * (1 << PLAN_NS_SHIFT);
            p->nu[c] = j->nu[k][c];
        }
        pv_light(j, p, 1, NULL);
    }
    r->npool = 3;
    if (++mid_gen == 0) {
        memset(mids, 0, sizeof(mids));
        mid_gen = 1;
    }
    sp = push(stk, 0, 0, 1, 2, 0);
    while (sp > 0) {
        struct plan_tri t = stk[--sp];
        int v[3] = {t.v[0], t.v[1], t.v[2]};
        const struct pv *pv3[3] = {&pool[v[0]], &pool[v[1]], &pool[v[2]]};
        struct pe e[3];
        int m[3] = {0, 0, 0};
        unsigned mask = 0;
        int room = t.depth < PLAN_DEPTH_MAX && r->npool + 3 <= PLAN_POOL;
        int zip;

        for (k = 0; k < 3; k++) {
            edge_info(pv3[k], pv3[(k + 1) % 3], &e[k], r->rsqrt_n);
        }
        /* A spread over 90 degrees (H11) has its wide edges split without a test (edge_pass)
         * until the pieces' bound, skew included, holds; what stays small and wide, or costs
         * more in pieces than per pixel, goes per pixel (cheaper_per_pixel). */
        /* an edge that fails its own test is split, whatever the triangle: its neighbour across
         * it decides the same (or, drawn per pixel, overlaps it: PIECE_WIDE) */
        for (k = 0; k < 3; k++) {
            if (e[k].longish && !edge_pass(r->tab, &e[k])) {
                mask |= 1u << k;
            }
        }
        zip = t.depth == 0 && room && (mask == 3 || mask == 5 || mask == 6);
        if (t.depth == 0 && !tri_pass(r->tab, pv3, e) &&
            cheaper_per_pixel(r->tab, pv3, e, r->root.d, zip)) {
            j->st->method = SHADE_PHONG;
            j->st->pieces = 1;
            return per_pixel(r, &r->root);
        }
        if (t.depth == 0) {
            for (k = 0; k < 3; k++) {
                pv_colour(j, &pool[k], pool[k].nu);
            }
        }
        if (t.depth > 0 && mask != 0 && !tri_pass(r->tab, pv3, e) &&
            cheaper_per_pixel(r->tab, pv3, e, area2(pv3), 0)) {
            /* a highlight core or the kink: per pixel beats the pieces it would take */
            err = piece(r, v, PIECE_WIDE, mask);
            count_piece(j);
            if (err != 0) {
                return err;
            }
            continue;
        }
        if (!room) {
            mask = 0;
        }
        if (zip) {
            /* two sides fail, the third passes: b = their shared vertex */
            int kb = mask == 3 ? 1 : (mask == 6 ? 2 : 0);

            j->st->method = SHADE_ADAPTIVE;
            sp = zipper(r, stk, sp, v[kb], v[(kb + 1) % 3], v[(kb + 2) % 3], t.depth + 1);
            continue;
        }
        for (k = 0; k < 3; k++) {
            if (mask & (1u << k)) {
                m[k] = midpoint(r, v[k], v[(k + 1) % 3]);
            }
        }
        if (mask != 0) {
            j->st->method = SHADE_ADAPTIVE;
            sp = split(stk, sp, v, m, mask, t.depth + 1);
            continue;
        }
        if (tri_pass(r->tab, pv3, e)) {
            if (t.depth == 0) {
                int16_t q6[3][3];

                for (k = 0; k < 3; k++) {
                    memcpy(q6[k], pool[k].q6, sizeof(q6[k]));
                }
                err = setup_emit_tri_q6(j->dev, &r->root, (const int16_t(*)[3])q6);
                if (err == 0) {
                    count_piece(j);
                }
            } else {
                err = piece(r, v, PIECE_GOURAUD, 0);
            }
        } else if (room && e[0].longish && e[1].longish && e[2].longish) {
            /* every edge passes, the whole does not (a highlight inside): its centroid */
            int g = centroid(r, v);

            j->st->method = SHADE_ADAPTIVE;
            sp = push(stk, sp, v[0], v[1], g, t.depth + 1);
            sp = push(stk, sp, v[1], v[2], g, t.depth + 1);
            sp = push(stk, sp, v[2], v[0], g, t.depth + 1);
            continue;
        } else if (t.depth == 0) {
            j->st->method = SHADE_PHONG;
            j->st->pieces = 1;
            return per_pixel(r, &r->root);
        } else {
            err = piece(r, v, PIECE_PIXELS, 0);
            count_piece(j);
        }
        if (err != 0) {
            return err;
        }
    }
    return 0;
}
