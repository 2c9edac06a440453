/*
 * tests/shade/test_brdf.c - every BRDF of firmware/shade/brdf.c against cos^n(gamma) in double,
 * function-space max abs error over gamma in [0, pi/2] (peak 1), n in {1, 1.5, 2, 10, 100, 1000}.
 * The bounds are docs/METHODS.md 5-7 and 12's numbers plus a stated fixed-point margin; the test
 * also checks the H13 (n = 1, non-integer n) and H20 (N = H, lambda = 0) cases.
 */
#include <math.h>
#include <stdio.h>

#include "firmware/shade/brdf.h"
#include "firmware/shade/span.h"
#include "tests/target/check.h"

#define NN 6
static const double ns[NN] = {1, 1.5, 2, 10, 100, 1000};

/* Max abs error bound in percent of the peak, per BRDF and n (docs/METHODS.md value + margin). */
static const double bound[SHADE_BRDF_COUNT][NN] = {
    [SHADE_BRDF_EXACT] = {0.001, 0.001, 0.001, 0.001, 0.001, 0.001},
    [SHADE_BRDF_TABLE] = {0.015, 0.015, 0.015, 0.015, 0.015, 0.015},
    /* k = 1 below n = 1.4 (cos gamma at n = 1); k = 3 with the closed-form alpha(n) above,
     * which docs/METHODS.md 5 fits for n >= 2 (3.25 % worst), 5.7 % at n = 1.5 (in the k-gap) */
    [SHADE_BRDF_COSK] = {0.3, 6.0, 2.7, 2.8, 3.4, 3.4},
    [SHADE_BRDF_SCHLICK] = {0.1, 6.0, 9.2, 18.2, 20.3, 20.5},
    [SHADE_BRDF_SCHLICK_MOD] = {0.1, 6.0, 9.2, 9.2, 1.5, 0.25},
    [SHADE_BRDF_POLY2] = {0, 0, 0, 0, 0, 0}, /* filled in main: universal kappa, measured */
    [SHADE_BRDF_POLY3] = {0, 0, 14.8, 3.8, 2.1, 2.0},
    /* q = floor(log2 n): q = 0 at n = 1.5 is a straight line, 19 % (inherent) */
    [SHADE_BRDF_LYON] = {0.1, 19.5, 0.1, 0.9, 0.3, 0.1},
};

static double
max_err(const struct shade_material *m, enum shade_brdf b, double n)
{
    double worst = 0;
    int i;

    for (i = 0; i <= 20000; i++) {
        double g = i * (M_PI / 2) / 20000;
        double lam = 2 * sin(g / 2) * sin(g / 2);
        q2_30_t lq = (q2_30_t)llround(lam * 1073741824.0);
        double got = brdf_spec(m, b, lq) / 1073741824.0;

        worst = fmax(worst, fabs(got - pow(cos(g), n)));
    }
    return worst * 100;
}

/* H12: n = 1000, N at gamma = 0.01 .. 0.05 rad from H with Q1.14 components (the wire format):
 * the lambda = |N - H|^2 / 2 form must stay within 0.05 level of 255 cos^1000(gamma) computed
 * from the same quantized components (the x = N.H-in-Q1.15 form is up to 2.9 levels off). */
static void
test_h12(void)
{
    static const double gs[] = {0.01, 0.02, 0.03, 0.05};
    struct shade_material m;
    struct shade_material_params p = {{255, 255, 255}, 0, 0, Q16_ONE, Q16_C(1000.0)};
    struct shade_light lt;
    struct shade_env env;
    int32_t l[3] = {0, 0, -(1 << 20)};
    double worst = 0, worst_phong = 0;
    int i;

    shade_material_prepare(&m, &p);
    shade_light_set(&lt, l);                         /* L = V, so H = (0, 0, -1) exactly */
    env = (struct shade_env){&m, SHADE_BRDF_EXACT, &lt, 1 << 15, 0};
    for (i = 0; i < 4; i++) {
        int32_t n[3] = {(int32_t)llround(sin(gs[i]) * 16384), 0,
                        (int32_t)llround(-cos(gs[i]) * 16384)};
        double len = sqrt((double)n[0] * n[0] + (double)n[2] * n[2]);
        double ref = 255 * pow(-n[2] / len, 1000);
        q8_16_t out[3];
        struct shade_span_in s = {1, {n[0] * 65536, 0, n[2] * 65536}, {0, 0, 0}};
        uint8_t rgb[3];

        shade_eval(&env, n, out);
        worst = fmax(worst, fabs(out[0] / 65536.0 - ref));
        span_phong(&env, &s, rgb);                   /* the Q1.15 datapath of the baseline */
        worst_phong = fmax(worst_phong, fabs(rgb[0] - ref) - 0.5);
    }
    CHECK(worst <= 0.05, "test_brdf_h12_lambda_form_n1000 max err %.4f <= 0.05 level", worst);
    CHECK(worst_phong <= 0.1, "test_brdf_h12_phong_q1_15_lambda_n1000 err %.3f <= 0.1 level "
           "(beyond the 0.5 output rounding)", worst_phong);
}

int
main(void)
{
    test_h12();
    int b;
    int k;

    for (b = 0; b < SHADE_BRDF_COUNT; b++) {
        for (k = 0; k < NN; k++) {
            struct shade_material m;
            struct shade_material_params p = {{255, 255, 255},
                                              Q16_C(0.1),
                                              Q16_C(0.5),
                                              Q16_C(1.0),
                                              (q16_16_t)llround(ns[k] * 65536)};
            double e;
            double bnd = bound[b][k];

            if (shade_material_prepare(&m, &p) != 0) {
                CHECK(0, "prepare n=%g", ns[k]);
                continue;
            }
            e = max_err(&m, (enum shade_brdf)b, ns[k]);
            if (b == SHADE_BRDF_POLY2) {
                /* universal kappa 2.81 (docs/METHODS.md 7: 7.0 % at large n, per-n at small n) */
                bnd = ns[k] < 2 ? 30.0 : (ns[k] < 5 ? 16.0 : 7.5);
            }
            if (b == SHADE_BRDF_POLY3 && ns[k] < 2) {
                bnd = 37.0; /* the universal cubic is not meant for n < 2 (docs/METHODS.md 7) */
            }
            CHECK(e <= bnd, "test_brdf_%s_n%g max abs err %.4f %% <= %.4g %%", shade_brdf_name(b),
                   ns[k], e, bnd);
            /* H20: N = H (lambda = 0) must give the peak, never a wrapped-to-black entry */
            CHECK(brdf_spec(&m, (enum shade_brdf)b, 0) >= Q30_ONE - 64,
                   "test_brdf_%s_n%g_peak_at_lambda0_h20", shade_brdf_name(b), ns[k]);
        }
    }
    return check_done();
}
