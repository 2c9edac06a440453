/*
 * tests/shade/test_fixed.c - firmware/fixed against double math: every table entry, the square
 * roots (exact), rsqrt/normalize (H16: |N|^2 just below 1), log2/exp2/pow over n in [1, 1000],
 * and the CORDIC angles. Bounds are the ones fxmath.h states.
 */
#include <math.h>
#include <stdint.h>
#include <stdlib.h>

#include "firmware/fixed/fxmath.h"
#include "firmware/fixed/tables.h"
#include "tests/target/check.h"
#include "tests/target/rng.h"

/* The test's random inputs (seeded in main; TEST_SEED varies them). */
static struct rng rng;

static void
test_tables(void)
{
    int bad = 0;
    int i;

    for (i = 0; i < FX_CORDIC_ITERS; i++) {
        bad +=
            fx_cordic_atan[i] != (uint32_t)llround(atan(ldexp(1, -i)) / (2 * M_PI) * 4294967296.0);
    }
    bad += FX_TWO_PI_Q30 != (int64_t)llround(2 * M_PI * ldexp(1, 30));
    for (i = 0; i < FX_RSQRT_LUT_SIZE; i++) {
        bad += fx_rsqrt_lut[i] != (uint32_t)llround(ldexp(1, 31) / sqrt((i + 64 + 0.5) / 64));
    }
    for (i = 1; i <= FX_EXP2_BITS; i++) {
        bad += fx_exp2_neg_lut[i - 1] != (uint32_t)llround(ldexp(1, 30) * pow(2, -ldexp(1, -i)));
    }
    for (i = 0; i <= FX_COS_LUT_SIZE; i++) {
        bad +=
            fx_cos_lut[i] != (int32_t)llround(ldexp(1, 30) * cos(i * M_PI / 2 / FX_COS_LUT_SIZE));
    }
    CHECK(bad == 0, "test_fixed_tables_match_their_formulas (%d mismatches)", bad);
}

/* fx_sqrt_q60_up: an upper bound within 2^-12 + 3 */
static void
test_sqrt_up(void)
{
    int bad = 0;
    int i;

    for (i = 0; i < 200000; i++) {
        uint64_t x = rng_next(&rng) >> (rng_next(&rng) % 64);
        uint64_t v = fx_sqrt_q60_up(x);
        uint64_t r = fx_isqrt64(x);

        bad += !((unsigned __int128)v * v >= x && v <= r + (r >> 12) + 3);
    }
    bad += fx_sqrt_q60_up(0) != 0;
    CHECK(bad == 0, "test_fixed_sqrt_q60_up_is_a_tight_upper_bound (%d wrong of 200k)", bad);
}

static void
test_isqrt(void)
{
    int bad = 0;
    int i;

    for (i = 0; i < 200000; i++) {
        uint64_t x = rng_next(&rng) >> (rng_next(&rng) % 64);
        uint32_t r32 = fx_isqrt32((uint32_t)x);
        uint64_t r = fx_isqrt64(x);

        bad +=
            !((uint64_t)r32 * r32 <= (uint32_t)x && ((uint64_t)r32 + 1) * (r32 + 1) > (uint32_t)x);
        bad += !(r * r <= x && (r + 1) * (r + 1) > x);
    }
    bad += fx_isqrt64(~0ull) != 0xffffffffu;
    bad += fx_isqrt32(0) != 0 || fx_isqrt32(0xffffffffu) != 0xffffu;
    CHECK(bad == 0, "test_fixed_isqrt_is_exact_floor (%d wrong of 400k)", bad);

}

static void
test_rsqrt(void)
{
    double worst2 = 0, worst1 = 0, worst32 = 0;
    int i;

    for (i = 0; i < 100000; i++) {
        uint64_t x = (rng_next(&rng) >> (rng_next(&rng) % 63)) | 1;

        if (i & 1) {
            x >>= 32;
            x |= 1;
        }
        int sh;
        uint32_t r2 = fx_rsqrt64(x, 2, &sh);
        double e2 = fabs(ldexp(r2, -sh) * sqrt((double)x) - 1);
        uint32_t r1 = fx_rsqrt64(x, 1, &sh);
        double e1 = fabs(ldexp(r1, -sh) * sqrt((double)x) - 1);

        worst2 = fmax(worst2, e2);
        if ((x >> 32) == 0 && x != 0) {
            int hs;
            uint32_t r32 = fx_rsqrt32((uint32_t)x, &hs);

            worst32 = fmax(worst32, fabs(ldexp(r32, hs - 31) * sqrt(x / 1073741824.0) - 1));
        }
        worst1 = fmax(worst1, e1);
    }
    CHECK(worst2 < ldexp(1, -29), "test_fixed_rsqrt_2newton_rel_err %.3g < 2^-29", worst2);
    CHECK(worst1 < ldexp(1, -15), "test_fixed_rsqrt_1newton_rel_err %.3g < 2^-15", worst1);
    CHECK(worst32 < ldexp(1, -15), "test_fixed_rsqrt32_rel_err %.3g < 2^-15", worst32);
}

static double
normalize_err(const int32_t v[3])
{
    int32_t o[3];
    double l = sqrt((double)v[0] * v[0] + (double)v[1] * v[1] + (double)v[2] * v[2]);
    double e = 0;
    int i;

    fx_normalize3(v, o);
    for (i = 0; i < 3; i++) {
        e = fmax(e, fabs(o[i] - v[i] / l * 1073741824.0));
    }
    return e;
}

static void
test_normalize(void)
{
    double worst = 0, worst_h16 = 0;
    int32_t z[3] = {0, 0, 0}, o[3];
    int i;

    for (i = 0; i < 100000; i++) {
        int sh = (int)(rng_next(&rng) % 20);
        int32_t v[3];
        int j;

        for (j = 0; j < 3; j++) {
            v[j] = (int32_t)((int64_t)(rng_next(&rng) >> 33) - (1ll << 30)) >> sh;
        }
        if (v[0] == 0 && v[1] == 0 && v[2] == 0) {
            continue;
        }
        worst = fmax(worst, normalize_err(v));
    }
    /* H16: Q1.14 normals with |N|^2 slightly below 1 (r > 1.0): the 32-bit Newton overflows. */
    for (i = 0; i < 20000; i++) {
        double a = rng_uniform(&rng, 0, 2 * M_PI), b = rng_uniform(&rng, -1, 1), s = 1 - ldexp(1, -13);
        int32_t v[3] = {(int32_t)(16384 * s * sqrt(1 - b * b) * cos(a)),
                        (int32_t)(16384 * s * sqrt(1 - b * b) * sin(a)), (int32_t)(16384 * s * b)};

        worst_h16 = fmax(worst_h16, normalize_err(v));
    }
    CHECK(worst <= 2.5, "test_fixed_normalize_within_2.5ulp_q30 (worst %.2f ulp)", worst);
    CHECK(worst_h16 <= 2.5, "test_fixed_normalize_h16_short_q1_14_normals (worst %.2f <= 2.5 ulp)",
           worst_h16);
    CHECK(fx_normalize3(z, o) == -1 && o[0] == 0, "test_fixed_normalize_zero_vector_is_refused");
}

static void
test_pow(void)
{
    static const double ns[] = {1, 1.5, 2, 2.5, 3, 7, 10, 31.25, 100, 333.3, 1000};
    double worst = 0, worst_log = 0;
    unsigned i;
    int j;

    for (j = 0; j < 20000; j++) {
        q2_30_t x = (q2_30_t)(rng_next(&rng) % (1u << 30)) + 1;
        double e = fabs(fx_neglog2_q30(x) / 134217728.0 + log2(x / 1073741824.0));

        worst_log = fmax(worst_log, e);
    }
    for (i = 0; i < sizeof(ns) / sizeof(ns[0]); i++) {
        q16_16_t n = (q16_16_t)llround(ns[i] * 65536);
        double nd = n / 65536.0;

        for (j = 0; j < 4000; j++) {
            /* Dense near x = 1, where the lobe of large n lives. */
            double lam = j < 2000 ? rng_uniform(&rng, 0, 12.0 / nd) : rng_uniform(&rng, 0, 1);
            q2_30_t x = (q2_30_t)llround((1 - fmin(lam, 1)) * 1073741824.0);
            double ref = pow(x / 1073741824.0, nd);
            double got = fx_pow_q30(x, n) / 1073741824.0;

            worst = fmax(worst, fabs(got - ref));
        }
    }
    CHECK(worst_log < ldexp(1, -24), "test_fixed_neglog2_abs_err %.3g < 2^-24", worst_log);
    CHECK(worst <= 2e-6, "test_fixed_pow_abs_err_n_1_to_1000 %.3g <= 2e-6 (0.0005 level)", worst);
    CHECK(fx_pow_q30(Q30_ONE, Q16_C(1000.0)) == Q30_ONE && fx_pow_q30(0, Q16_C(1.5)) == 0,
           "test_fixed_pow_endpoints");
}

static void
test_cordic(void)
{
    double worst_a = 0, worst_s = 0;
    int i;

    for (i = 0; i < 50000; i++) {
        double t = rng_uniform(&rng, -M_PI, M_PI), r = ldexp(1, (int)(rng_next(&rng) % 30) + 1);
        int32_t y = (int32_t)(r * sin(t)), x = (int32_t)(r * cos(t));
        double ref = atan2((double)y, (double)x);
        angle_t a = fx_atan2(y, x);
        double got = (int32_t)a * (2 * M_PI / 4294967296.0);
        q2_30_t s, c;
        angle_t b = (angle_t)rng_next(&rng);
        double bt = b * (2 * M_PI / 4294967296.0);

        if (x == 0 && y == 0) {
            continue;
        }
        worst_a = fmax(worst_a, fabs(remainder(got - ref, 2 * M_PI)));
        fx_sincos(b, &s, &c);
        worst_s = fmax(worst_s, fabs(s - sin(bt) * 1073741824.0));
        worst_s = fmax(worst_s, fabs(c - cos(bt) * 1073741824.0));
    }
    CHECK(worst_a <= 1e-7 + 64 * 2 * M_PI / 4294967296.0,
           "test_fixed_atan2_err %.3g rad (incl. input rounding)", worst_a);
    CHECK(worst_s <= 2.5, "test_fixed_sincos_within_2.5ulp_q30 (worst %.2f)", worst_s);
}

int
main(void)
{
    rng_init(&rng, "test_shade_fixed", 0x5ade0001);
    test_tables();
    test_isqrt();
    test_rsqrt();
    test_normalize();
    test_pow();
    test_cordic();
    test_sqrt_up();
    return check_done();
}
