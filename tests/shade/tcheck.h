/*
 * tests/shade/tcheck.h - the check/summary convention of docs/TEAM.md for the shading host tests:
 * one "ok ..."/"FAIL ..." line per check and a closing "N passed, N failed" line.
 */
#ifndef TESTS_SHADE_TCHECK_H
#define TESTS_SHADE_TCHECK_H

#include <stdio.h>

static int tcheck_pass;
static int tcheck_fail;

#define TCHECK(cond, ...)                                                                          \
    do {                                                                                           \
        if (cond) {                                                                                \
            tcheck_pass++;                                                                         \
            printf("ok ");                                                                         \
        } else {                                                                                   \
            tcheck_fail++;                                                                         \
            printf("FAIL ");                                                                       \
        }                                                                                          \
        printf(__VA_ARGS__);                                                                       \
        printf("\n");                                                                              \
    } while (0)

static inline int
tcheck_done(void)
{
    printf("%d passed, %d failed\n", tcheck_pass, tcheck_fail);
    return tcheck_fail != 0;
}

/* Deterministic xorshift64* generator, so every run tests the same inputs. */
static unsigned long long tcheck_rng_state = 0x9e3779b97f4a7c15ull;

static inline unsigned long long
tcheck_rand64(void)
{
    unsigned long long x = tcheck_rng_state;

    x ^= x >> 12;
    x ^= x << 25;
    x ^= x >> 27;
    tcheck_rng_state = x;
    return x * 0x2545f4914f6cdd1dull;
}

/* Uniform double in [lo, hi). */
static inline double
tcheck_uniform(double lo, double hi)
{
    return lo + (hi - lo) * (double)(tcheck_rand64() >> 11) / 9007199254740992.0;
}

#endif /* TESTS_SHADE_TCHECK_H */
