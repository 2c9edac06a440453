/*
 * tests/fuzz/fuzz.h - what every fuzz harness shares: the libFuzzer entry points, a cursor
 * that carves typed values out of the fuzzer's input, the harness invariant check, and the
 * link helpers (an endpoint brought up to a session, frames built with a correct CRC).
 *
 * One harness source builds two ways: with clang -fsanitize=fuzzer (the fuzzer) and with the
 * plain replay driver tests/fuzz/replay.c (gcc, ASan/UBSan), which runs the committed corpus
 * and every regression input in `make test`.
 */
#ifndef TESTS_FUZZ_FUZZ_H
#define TESTS_FUZZ_FUZZ_H

#include <stddef.h>
#include <stdint.h>

#include "firmware/link/link.h"

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size);
int LLVMFuzzerInitialize(int *argc, char ***argv);

/* A harness invariant that does not hold: prints the message and aborts, which both the fuzzer
 * and the replay driver report as a failure (with the input that caused it). */
#define FZ_CHECK(cond, ...)                                                                     \
    do {                                                                                        \
        if (!(cond)) {                                                                          \
            fz_fail(__FILE__, __LINE__, #cond, __VA_ARGS__);                                    \
        }                                                                                       \
    } while (0)

void fz_fail(const char *file, int line, const char *cond, const char *fmt, ...)
    __attribute__((noreturn, format(printf, 4, 5)));

/* The fuzzer's bytes, consumed front to back. Past the end every read returns 0. */
struct fz_in {
    const uint8_t *p;
    size_t n;
};

uint8_t fz_u8(struct fz_in *in);
uint16_t fz_u16(struct fz_in *in);
uint32_t fz_u32(struct fz_in *in);
/* Points *out at up to want bytes of the input and consumes them; returns how many. */
size_t fz_bytes(struct fz_in *in, size_t want, const uint8_t **out);

/* ---- link helpers ---------------------------------------------------------------------- */

/* Puts every byte l wants to send into sink (may be NULL: discarded); returns the byte count.
 * Bounded: at most 64 frames per call. */
size_t fz_link_drain(struct link *l, uint32_t now, void (*sink)(void *ctx, const uint8_t *b,
                                                                   size_t n), void *ctx);

/* Brings a HOST endpoint and a DEVICE endpoint to a common session by running the real
 * handshake between them (both initialized here). Aborts if it does not come up. */
void fz_link_pair_up(struct link *host, struct link *dev, uint32_t now);

/* Builds a frame with a correct CRC-32C (the fuzzer mutates fields the CRC would otherwise
 * reject: Auterion's lesson) and feeds its wire bytes to l in chunks of chunk bytes (0: all at
 * once). Returns the wire length or a negative errno from the encoder. */
int fz_link_feed_frame(struct link *l, struct link_hdr *h, const uint8_t *payload, size_t len,
                       size_t chunk, uint32_t now);

/* Checks the endpoint invariants that must hold after any input: slot ownership consistent,
 * delivery FIFO and reorder table within bounds, counters plausible. */
void fz_link_check(const struct link *l);

#endif /* TESTS_FUZZ_FUZZ_H */
