/*
 * firmware/shade/plan_table.c - the thresholds T(psi^2) of the adaptive method's bound
 * (plan_table.h) from the material's power table, and the psi^2 buckets.
 */
#include "firmware/shade/plan_table.h"

#include "firmware/fixed/fxmath.h"
#include "firmware/shade/eval.h"

/* The envelope's grid: every PLAN_GRID_STEP-th entry of the material's power table. */
#define PLAN_GRID_STEP 4
#define PLAN_GRID      (SHADE_POW_LUT_SIZE / PLAN_GRID_STEP)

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
void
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

int
plan_psi2_bucket(uint64_t psi2)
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
