/*
 * tests/faultproxy/test_faults.c - unit tests of the proxy's fault model (faults.h): no fault
 * means no change; a seed reproduces its faults; every measured rate (bit flips at BER 1e-3
 * and 1e-6, drops, insertions, bursts, stalls) matches its setting within stated bounds of
 * about 4 to 5 standard deviations; the statistics equal what the output shows; spec parsing.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tests/faultproxy/faults.h"
#include "tests/target/check.h"
#include "tests/target/rng.h"


#define N (1u << 20)
static uint8_t in[N], out[FAULT_OUT_MAX(N)], out2[FAULT_OUT_MAX(N)];

static void
fill(uint64_t seed)
{
    struct rng r;

    rng_seed(&r, seed);
    for (size_t i = 0; i < N; i++) {
        in[i] = (uint8_t)(rng_next(&r) >> 56);
    }
}

static int
within(double v, double want, double rel)
{
    return v >= want * (1.0 - rel) && v <= want * (1.0 + rel);
}

static void
test_clean(void)
{
    struct fault_cfg c = {0};
    struct fault_chan ch;
    size_t n;

    fault_init(&ch, &c, 1, 0);
    n = fault_apply(&ch, in, N, out);
    CHECK(n == N && memcmp(in, out, N) == 0, "no faults configured: 1 MiB passes unchanged");
    CHECK(ch.st.bit_flips + ch.st.drops + ch.st.inserts + ch.st.bursts == 0 &&
              fault_stall(&ch) == 0,
          "no faults configured: no fault counted, no stall");
}

static void
test_seed(void)
{
    struct fault_cfg c = {.ber = 1e-4, .drop = 1e-4, .insert = 1e-4, .burst = 1e-5,
                          .burst_max = 8};
    struct fault_chan a, b;
    size_t na, nb;

    fault_init(&a, &c, 42, 0);
    fault_init(&b, &c, 42, 0);
    na = fault_apply(&a, in, N, out);
    nb = fault_apply(&b, in, N, out2);
    CHECK(na == nb && memcmp(out, out2, na) == 0, "same seed and direction: same faults");
    fault_init(&b, &c, 43, 0);
    nb = fault_apply(&b, in, N, out2);
    CHECK(na != nb || memcmp(out, out2, na) != 0, "another seed: other faults");
    fault_init(&b, &c, 42, 1);
    nb = fault_apply(&b, in, N, out2);
    CHECK(na != nb || memcmp(out, out2, na) != 0, "other direction: other faults");
}

static void
test_ber(double ber, unsigned reps, double rel)
{
    struct fault_cfg c = {.ber = ber};
    struct fault_chan ch;
    uint64_t diff = 0;
    double want = ber * 8.0 * N * reps;

    fault_init(&ch, &c, 7, 0);
    for (unsigned r = 0; r < reps; r++) {
        size_t n = fault_apply(&ch, in, N, out);

        if (n != N) {
            break;
        }
        for (size_t i = 0; i < N; i++) {
            diff += (uint64_t)__builtin_popcount(in[i] ^ out[i]);
        }
    }
    CHECK(diff == ch.st.bit_flips, "BER %g: the output differs in exactly the %llu counted bits",
          ber, (unsigned long long)ch.st.bit_flips);
    CHECK(within((double)diff, want, rel), "BER %g: %llu flips in %.3g bits, expected %.0f +-%.0f%%",
          ber, (unsigned long long)diff, 8.0 * N * reps, want, rel * 100);
}

static void
test_drop_insert(void)
{
    struct fault_cfg d = {.drop = 1e-3}, i = {.insert = 1e-3};
    struct fault_chan ch;
    size_t n;

    fault_init(&ch, &d, 9, 0);
    n = fault_apply(&ch, in, N, out);
    CHECK(n == N - ch.st.drops && within((double)ch.st.drops, 1e-3 * N, 0.15),
          "drop 1e-3: %llu drops of %u bytes (expected %.0f +-15%%), output %zu bytes",
          (unsigned long long)ch.st.drops, N, 1e-3 * N, n);
    fault_init(&ch, &i, 9, 0);
    n = fault_apply(&ch, in, N, out);
    CHECK(n == N + ch.st.inserts && within((double)ch.st.inserts, 1e-3 * N, 0.15),
          "insert 1e-3: %llu insertions (expected %.0f +-15%%), output %zu bytes",
          (unsigned long long)ch.st.inserts, 1e-3 * N, n);
}

static void
test_burst(void)
{
    struct fault_cfg c = {.burst = 1e-4, .burst_max = 16};
    struct fault_chan ch;
    size_t n;
    double mean;

    fault_init(&ch, &c, 11, 0);
    n = fault_apply(&ch, in, N, out);
    mean = ch.st.bursts ? (double)ch.st.burst_bytes / (double)ch.st.bursts : 0.0;
    CHECK(n == N && within((double)ch.st.bursts, 1e-4 * N, 0.4),
          "burst 1e-4: %llu bursts (expected %.0f +-40%%)", (unsigned long long)ch.st.bursts,
          1e-4 * N);
    CHECK(within(mean, 8.5, 0.25), "burst_max 16: mean burst %.2f bytes (expected 8.5 +-25%%)",
          mean);
}

static void
test_stall(void)
{
    struct fault_cfg c = {.stall = 0.1, .stall_ms = 50};
    struct fault_chan ch;
    unsigned n = 0, bad = 0;

    fault_init(&ch, &c, 13, 0);
    for (int i = 0; i < 10000; i++) {
        unsigned s = fault_stall(&ch);

        n += s > 0;
        bad += s > 50;
    }
    CHECK(within(n, 1000, 0.15) && bad == 0 && n == ch.st.stalls,
          "stall 0.1: %u stalls of 10000 chunks (expected 1000 +-15%%), all <= 50 ms", n);
}

static void
test_parse(void)
{
    struct fault_cfg c = {0};
    char err[128];

    CHECK(fault_parse(&c, "ber=1e-4,drop=2e-5,insert=3e-5,burst=1e-6,burst_max=16,stall=0.01,"
                          "stall_ms=40", err, sizeof(err)) == 0 &&
              c.ber == 1e-4 && c.drop == 2e-5 && c.insert == 3e-5 && c.burst == 1e-6 &&
              c.burst_max == 16 && c.stall == 0.01 && c.stall_ms == 40,
          "a full spec parses into every field");
    CHECK(fault_parse(&c, "ber=2", err, sizeof(err)) != 0 &&
              fault_parse(&c, "flip=1e-3", err, sizeof(err)) != 0 &&
              fault_parse(&c, "ber", err, sizeof(err)) != 0 &&
              fault_parse(&c, "ber=x", err, sizeof(err)) != 0 &&
              fault_parse(&c, "burst_max=0", err, sizeof(err)) != 0,
          "bad specs are refused (probability > 1, unknown name, no value, junk, zero burst)");
}

int
main(void)
{
    fill(12345);
    test_clean();
    test_seed();
    test_ber(1e-3, 1, 0.05);  /* 8.4e3 expected, sd 92: +-5% is 4.6 sd */
    test_ber(1e-6, 10, 0.4);  /* 84 expected, sd 9.2: +-40% is 3.7 sd */
    test_drop_insert();       /* 1049 expected, sd 32: +-15% is 4.9 sd */
    test_burst();             /* 105 expected, sd 10: +-40% is 4.1 sd */
    test_stall();             /* 1000 expected, sd 30: +-15% is 5 sd */
    test_parse();
    return check_done();
}
