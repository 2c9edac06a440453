/*
 * tests/target/rng.h: the one pseudo-random generator of the tests, host and target:
 * xoshiro256** (Blackman and Vigna, 2018), its state seeded from a 64-bit seed by splitmix64,
 * so every seed (0 included) gives a full-period stream and nearby seeds unrelated streams.
 *
 * Tests draw from fixed seeds, so every run tests the same inputs and a failure reproduces.
 * rng_init names a test's stream and prints its seed ("# rng NAME: seed 0x..."); with
 * TEST_SEED=S in the environment (host tests) it adds S to the seed (rng_test_seed), to explore
 * other inputs: the printed line then shows the seed in use, and the same TEST_SEED repeats the
 * run. rng_seed sets a stream quietly (derived streams, and programs that take --seed and replay
 * recorded seeds: tests/link/sim.c's regressions depend on this exact sequence).
 * Integer only, except rng_unit and rng_uniform (host tests).
 */
#ifndef TESTS_TARGET_RNG_H
#define TESTS_TARGET_RNG_H

#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>

struct rng {
    uint64_t s[4];
};

static inline uint64_t
rng_rotl(uint64_t x, int k)
{
    return (x << k) | (x >> (64 - k));
}

/* The state from a seed: four splitmix64 outputs (never all zero). */
static inline void
rng_seed(struct rng *r, uint64_t seed)
{
    for (int i = 0; i < 4; i++) {
        uint64_t z;

        seed += 0x9E3779B97F4A7C15ull;
        z = seed;
        z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
        z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
        r->s[i] = z ^ (z >> 31);
    }
}

/* 64 random bits. */
static inline uint64_t
rng_next(struct rng *r)
{
    uint64_t *s = r->s, out = rng_rotl(s[1] * 5, 7) * 9, t = s[1] << 17;

    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rng_rotl(s[3], 45);
    return out;
}

/* 32 random bits (the high half: xoshiro's best bits). */
static inline uint32_t
rng_u32(struct rng *r)
{
    return (uint32_t)(rng_next(r) >> 32);
}

/* Uniform in [0, n), n >= 1 (by remainder: the bias is below n / 2^64). */
static inline uint64_t
rng_below(struct rng *r, uint64_t n)
{
    return rng_next(r) % n;
}

/* Uniform in [lo, hi] (lo <= hi, the span at most 2^32). */
static inline int64_t
rng_range(struct rng *r, int64_t lo, int64_t hi)
{
    return lo + (int64_t)rng_below(r, (uint64_t)(hi - lo) + 1u);
}

/* Uniform double in [0, 1), 53 bits. Host tests only (no floating point on the target). */
static inline double
rng_unit(struct rng *r)
{
    return (double)(rng_next(r) >> 11) * (1.0 / 9007199254740992.0);
}

/* Uniform double in [lo, hi). Host tests only. */
static inline double
rng_uniform(struct rng *r, double lo, double hi)
{
    return lo + (hi - lo) * rng_unit(r);
}

/* A test's fixed seed plus TEST_SEED from the environment when that is set. */
static inline uint64_t
rng_test_seed(uint64_t seed)
{
    const char *env = getenv("TEST_SEED");

    return env != NULL && *env != '\0' ? seed + strtoull(env, NULL, 0) : seed;
}

/* Seeds a test's stream from rng_test_seed(seed), prints the seed used and returns it. */
static inline uint64_t
rng_init(struct rng *r, const char *name, uint64_t seed)
{
    uint64_t used = rng_test_seed(seed);

    rng_seed(r, used);
    /* Two 32-bit halves: the target's integer-only printf need not know long long. */
    printf("# rng %s: seed 0x%08x%08x%s\n", name, (unsigned)(used >> 32), (unsigned)used,
           used != seed ? " (TEST_SEED added)" : "");
    return used;
}

#endif /* TESTS_TARGET_RNG_H */
