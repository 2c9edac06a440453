/*
 * tests/faultproxy/faults.h - the seeded byte-stream fault model of the fault-injecting proxy
 * (faultproxy.c), sans-IO so it is unit tested on its own (test_faults.c).
 *
 * Per byte, in this order: drop (probability drop); bit flips, each bit independently with
 * probability ber (drawn as geometric gaps between flipped bits, so the rate is exact even at
 * 1e-9); a burst (probability burst) that replaces this byte and the next 0..burst_max-1 with
 * random bytes; an insertion (probability insert) of one random byte after it. Stalls are
 * decided per chunk: with probability stall, the direction holds its bytes for
 * U[1, stall_ms] ms. Everything comes from one stream of tests/target/rng.h seeded per
 * direction, so a seed reproduces the same faults on the same byte stream.
 */
#ifndef TESTS_FAULTPROXY_FAULTS_H
#define TESTS_FAULTPROXY_FAULTS_H

#include <stddef.h>
#include <stdint.h>

#include "tests/target/rng.h"

struct fault_cfg {
    double ber;         /* bit error rate                                   */
    double drop;        /* per byte                                         */
    double insert;      /* per byte                                         */
    double burst;       /* per byte: start of a burst of random bytes       */
    unsigned burst_max; /* longest burst, bytes (>= 1)                      */
    double stall;       /* per chunk                                        */
    unsigned stall_ms;  /* longest stall, ms (>= 1)                         */
};

struct fault_stats {
    uint64_t bytes_in, bytes_out, bit_flips, drops, inserts, bursts, burst_bytes, stalls;
};

struct fault_chan {
    struct fault_cfg cfg;
    struct rng rng;
    uint64_t next_flip;  /* bits to pass before the next flipped bit */
    unsigned burst_left; /* bytes of the current burst still to replace */
    struct fault_stats st;
};

/* Sets up a direction; dir distinguishes the two directions' random streams. */
void fault_init(struct fault_chan *c, const struct fault_cfg *cfg, uint64_t seed, unsigned dir);

/* Largest output for n input bytes (insertions): the out buffer of fault_apply needs this. */
#define FAULT_OUT_MAX(n) (2u * (n))

/* Applies the faults to in[0..n) and writes the result to out (capacity >= FAULT_OUT_MAX(n)).
 * Returns the output length. */
size_t fault_apply(struct fault_chan *c, const uint8_t *in, size_t n, uint8_t *out);

/* Per chunk: 0, or how many ms this direction must hold its bytes. */
unsigned fault_stall(struct fault_chan *c);

/* Parses "name=value,..." (ber, drop, insert, burst, burst_max, stall, stall_ms) into cfg
 * (fields not named keep their value). Returns 0 or -1 with a message in err. */
int fault_parse(struct fault_cfg *cfg, const char *spec, char *err, size_t errlen);

#endif /* TESTS_FAULTPROXY_FAULTS_H */
