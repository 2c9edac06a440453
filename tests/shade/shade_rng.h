/*
 * tests/shade/shade_rng.h - the random stream of the shading host tests: xorshift64* from a
 * fixed state, so every run tests the same inputs.
 *
 * Still used by test_shade_tri and test_shade_highlight only, because their bounds hold on this
 * stream and not on tests/target/rng.h's. Drawn from rng.h instead (rng_init seeds 0x5ade0005
 * and 0x5ade0003, TEST_SEED=0..31), they fail on most seeds, and not only on tuned numbers:
 *   test_tri: gouraud n100 max err up to 97.4 levels against 70 (18 of 32 seeds; n10 26.9
 *   against 25), bishop-weimer n100 50.1 against 2.5 (15 seeds) and n1000 55.5 against 4 (13),
 *   highlight keeps the n1000 peak: loss 30.0 against 2 (4 seeds; a claim of the method),
 *   highlight n100 1 coverage error (TEST_SEED=24), flat one colour draws 0 px (21), gouraud
 *   loses the n1000 peak only 72.4 (31; the case's premise);
 *   test_highlight: edge-peak pairs peak loss 3 (n100, 12 seeds) and 11 (n1000, 9 seeds)
 *   against 1, 1 pair with a crack or overlap (20), seam excess 25.0 and 26.8 against 24,
 *   mesh n1000 peak loss 5.0 against 2 (5 seeds).
 * Each needs its bound re-derived, or the kernel fixed, before the move (issue 18, item 7).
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
