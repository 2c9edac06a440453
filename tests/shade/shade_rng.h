/*
 * tests/shade/shade_rng.h - the random stream of the shading host tests: xorshift64* from a
 * fixed state, so every run tests the same inputs.
 *
 * Not yet tests/target/rng.h (the generator of the other tests) because these tests' error
 * bounds were measured on this stream and do not hold on others: on four streams of
 * tests/target/rng.h, test_shade_fixed failed 0-2 of its 14 checks (normalize, H16 normalize
 * and sincos 2.02-2.08 ulp against 2) and test_shade_tri 2-3 of its 39 (gouraud n100 max err
 * 80-88 against 70 levels on all four; bishop-weimer n100 3.6, 4.3 and 76 against 2.5, n1000
 * 5.5 against 4; highlight n1000 peak loss 3.5 against 2). Moving them over needs those bounds
 * re-derived first (issue 18, item 7).
 */
#ifndef TESTS_SHADE_SHADE_RNG_H
#define TESTS_SHADE_SHADE_RNG_H

static unsigned long long shade_rng_state = 0x9e3779b97f4a7c15ull;

static inline unsigned long long
shade_rand64(void)
{
    unsigned long long x = shade_rng_state;

    x ^= x >> 12;
    x ^= x << 25;
    x ^= x >> 27;
    shade_rng_state = x;
    return x * 0x2545f4914f6cdd1dull;
}

/* Uniform double in [lo, hi). */
static inline double
shade_uniform(double lo, double hi)
{
    return lo + (hi - lo) * (double)(shade_rand64() >> 11) / 9007199254740992.0;
}

#endif /* TESTS_SHADE_SHADE_RNG_H */
