/*
 * firmware/shade/brdf.c - the specular functions and their per-material constants.
 *
 * Owns every BRDF of enum shade_brdf: the exact power, the interpolated power table, cos^k with
 * the re-fitted alpha(n) (docs/METHODS.md 5), Schlick, modified Schlick (6), the quadratic and
 * cubic in sigma (7), and Lyon (12). All take lambda = |N - H|^2 / 2 (Q2.30).
 */
#include "firmware/shade/brdf.h"

#include "firmware/fixed/fxmath.h"
#include "firmware/fixed/tables.h"

/* u = n lambda at the end of the power table: (1 - lambda)^n <= e^-16 beyond (4e-5 level). */
#define POW_U_MAX_LOG2 4
/* cos LUT position (Q.16) of an angle theta (Q2.30 rad): theta * (1024 / (pi/2)) * 2^16,
 * computed as (theta * COS_IDX_MULT) >> 32 with COS_IDX_MULT = round(2048 / pi * 2^18). */
#define COS_IDX_MULT 170891318u
/* 1.4: below it k = 1 is better than k = 3 (docs/METHODS.md 5 crossover), Q16.16 */
#define COSK_K1_BELOW Q16_C(1.4)
/* docs/METHODS.md 7 constants: kappa2(n) = 2.81 - 1.62/n (exact at n = 2, 2.49 at n = 5 against
 * the per-n minimax 2.46, 2.81 for large n); cubic kappa = 3.992, c1 = -3.565, c2 = 4.660,
 * c3 = -1 - c1 - c2 (so P3(1) = 0 exactly), coefficients Q4.28 */
#define POLY2_KAPPA_Q16   Q16_C(2.81)
#define POLY2_KAPPA_N_Q32 6957847020ll /* round(1.62 * 2^32): kappa2 -= 1.62 / n */
#define POLY3_KAPPA_Q16   Q16_C(3.992)
static const int32_t poly3_c1 = -956972401; /* round(-3.565 * 2^28) */
static const int32_t poly3_c2 = 1250909225; /* round(4.660 * 2^28)  */
static const int32_t poly3_c3 = -562372280; /* -2^28 - c1 - c2 (-2.095) */

static q2_30_t
square_n(q2_30_t v, unsigned times)
{
    while (times-- != 0) {
        v = q30_mul(v, v);
    }
    return v;
}

static q2_30_t
spec_cosk(const struct shade_material *m, q2_30_t lambda)
{
    /* gamma = 2 asin(sqrt(lambda / 2)) = c (1 + lambda/12 + ...), c = sqrt(2 lambda) */
    uint64_t two_l = (uint64_t)(uint32_t)lambda << 31; /* 2 lambda in Q4.60 */
    q2_30_t c;
    q2_30_t gamma;
    int64_t theta;
    q2_30_t v;
    uint32_t pos;
    uint32_t i;
    int sh;
    uint32_t r;

    if (lambda <= 0) {
        return Q30_ONE;
    }
    r = fx_rsqrt64(two_l, 1, &sh);
    /* sqrt(x) = x * rsqrt(x): (2 lambda) * r * 2^-sh, in Q2.30 */
    c = (q2_30_t)(((uint64_t)(uint32_t)lambda * 2u * r) >> (sh - 30));
    {
        /* asin series in lambda: 1/12, 3/160, 5/896, 35/18432 (error < 2e-4 rad at lambda = 1) */
        int64_t l2 = ((int64_t)lambda * lambda) >> 30;
        int64_t l3 = (l2 * lambda) >> 30;
        int64_t l4 = (l3 * lambda) >> 30;
        int64_t f = lambda / 12 + l2 * 3 / 160 + l3 * 5 / 896 + l4 * 35 / 18432;

        gamma = c + q30_mul(c, (q2_30_t)f);
    }
    theta = (int64_t)(((uint64_t)(uint32_t)gamma * m->cosk_alpha) >> 24);
    if (theta >= 2 * (int64_t)Q30_ONE) {
        return 0; /* alpha gamma >= 2 > pi/2: outside the compact support */
    }
    pos = (uint32_t)(((uint64_t)theta * COS_IDX_MULT) >> 32);
    i = pos >> 16;
    if (i >= FX_COS_LUT_SIZE) {
        return 0; /* alpha gamma >= pi/2 gives 0 (docs/METHODS.md 5), index clamped */
    }
    v = fx_cos_lut[i] +
        (int32_t)(((int64_t)(fx_cos_lut[i + 1] - fx_cos_lut[i]) * (int32_t)(pos & 0xffffu)) >> 16);
    if (m->cosk_k == 3) {
        v = q30_mul(q30_mul(v, v), v);
    }
    return v;
}

/* x / (n lambda + x), x = 1 - lambda: the (modified) Schlick quotient for an n in Q16.16. */
static q2_30_t
schlick_quot(q16_16_t n, q2_30_t lambda)
{
    q2_30_t x = Q30_ONE - lambda;
    int64_t den = (((int64_t)n * lambda) >> 16) + x; /* Q2.30 scale, > 0 */

    if (x <= 0) {
        return 0;
    }
    return (q2_30_t)(((int64_t)x << 30) / den);
}

static q2_30_t
spec_poly3(const struct shade_material *m, q2_30_t lambda)
{
    int64_t sigma = ((int64_t)lambda * m->poly3_k) >> 16;
    int64_t p;

    if (sigma >= Q30_ONE) {
        return 0;
    }
    /* Horner in Q4.28: ((c3 s + c2) s + c1) s + 1 */
    p = poly3_c3;
    p = ((p * sigma) >> 30) + poly3_c2;
    p = ((p * sigma) >> 30) + poly3_c1;
    p = ((p * sigma) >> 30) + ((int64_t)1 << 28);
    if (p <= 0) {
        return 0;
    }
    return (q2_30_t)(p << 2);
}

q2_30_t
brdf_spec_other(const struct shade_material *m, enum shade_brdf b, q2_30_t lambda)
{
    if (lambda < 0) {
        lambda = 0; /* rounding of |N - H|^2 / 2 can't go below 0 */
    }
    if (lambda >= Q30_ONE) {
        return 0; /* N.H <= 0 */
    }
    switch (b) {
    case SHADE_BRDF_EXACT:
        return fx_pow_q30(Q30_ONE - lambda, m->p.n);
    case SHADE_BRDF_TABLE:
        return brdf_spec_table(m, lambda);
    case SHADE_BRDF_COSK:
        return spec_cosk(m, lambda);
    case SHADE_BRDF_SCHLICK:
        return schlick_quot(m->p.n, lambda);
    case SHADE_BRDF_SCHLICK_MOD:
        return square_n(schlick_quot(m->smod_np, lambda), m->smod_p);
    case SHADE_BRDF_POLY2: {
        int64_t sigma = ((int64_t)lambda * m->poly2_k) >> 16;

        return sigma >= Q30_ONE ? 0 : q30_mul(Q30_ONE - (q2_30_t)sigma, Q30_ONE - (q2_30_t)sigma);
    }
    case SHADE_BRDF_POLY3:
        return spec_poly3(m, lambda);
    case SHADE_BRDF_LYON: {
        int64_t t = Q30_ONE - (((int64_t)lambda * m->lyon_beta) >> 16);

        return t <= 0 ? 0 : square_n((q2_30_t)t, m->lyon_q);
    }
    default:
        return 0;
    }
}

static unsigned
floor_log2_q16(q16_16_t n)
{
    return (unsigned)(31 - q_clz32((uint32_t)n)) - 16u;
}

void
brdf_prepare(struct shade_material *m)
{
    q16_16_t n = m->p.n;
    unsigned lg = floor_log2_q16(n); /* n >= 1 so lg >= 0 */
    int i;

    /* power table over lambda in [0, min(1, 16/n)] */
    if (n >= (Q16_ONE << POW_U_MAX_LOG2)) {
        /* SIZE 2^16 / (16 / n) = n_q16 * SIZE / 16 */
        m->pow_mult = (uint32_t)n << (SHADE_POW_LUT_BITS - POW_U_MAX_LOG2);
    } else {
        m->pow_mult = (uint32_t)1 << (SHADE_POW_LUT_BITS + 16);
    }
    for (i = 0; i <= SHADE_POW_LUT_SIZE; i++) {
        q2_30_t lam;

        if (n >= (Q16_ONE << POW_U_MAX_LOG2)) {
            lam = (q2_30_t)((((int64_t)i << (30 + 16 + POW_U_MAX_LOG2 - SHADE_POW_LUT_BITS)) +
                             n / 2) /
                            n);
        } else {
            lam = (q2_30_t)((int64_t)i << (30 - SHADE_POW_LUT_BITS));
        }
        m->pow_lut[i] = fx_pow_q30(Q30_ONE - lam, n);
    }

    /* cos^k: k = 1 with the Taylor scale sqrt(n) below the crossover, else k = 3 with the
     * closed-form minimax alpha(n) = (0.9232 + 0.23/n) sqrt(n/3) (docs/METHODS.md 5). */
    if (n < COSK_K1_BELOW) {
        m->cosk_k = 1;
        m->cosk_alpha = fx_isqrt64((uint64_t)(uint32_t)n << 32); /* UQ8.24 */
    } else {
        uint32_t root = fx_isqrt64(((uint64_t)(uint32_t)n << 32) / 3); /* sqrt(n/3) UQ8.24 */
        uint32_t fac = (uint32_t)Q16_C(0.9232) + (uint32_t)(987842478u / (uint32_t)n);

        m->cosk_k = 3;
        m->cosk_alpha = (uint32_t)(((uint64_t)root * fac) >> 16);
    }

    /* modified Schlick: p = max(0, floor(log2 n) - 2), n_p = n / 2^p */
    m->smod_p = (uint8_t)(lg >= 2 ? lg - 2 : 0);
    m->smod_np = n >> m->smod_p;

    {
        int64_t kappa2 = POLY2_KAPPA_Q16 - (POLY2_KAPPA_N_Q32 / n); /* Q16.16 */

        m->poly2_k = (q16_16_t)((((int64_t)n << 16) + kappa2 / 2) / kappa2);
    }
    m->poly3_k = (q16_16_t)((((int64_t)n << 16) + POLY3_KAPPA_Q16 / 2) / POLY3_KAPPA_Q16);

    /* Lyon: q = floor(log2 n) (0 below 2, H13), beta = n / 2^q */
    m->lyon_q = (uint8_t)lg;
    m->lyon_beta = n >> lg;
}
