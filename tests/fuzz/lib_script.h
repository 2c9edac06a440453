/*
 * tests/fuzz/lib_script.h - the link event-script interpreter shared by the session harnesses
 * (fz_dev_cmds: the device is the target; fz_host_replies: the host is the target).
 *
 * A pair of real endpoints is brought to a session; then the fuzzer's bytes are read as a
 * script of operations on the target endpoint: CRC-correct frames of the peer's types with
 * in-window or mutated seq/ack/credit/session/flags, raw bytes, time steps that run the real
 * channel between the two endpoints, application consumption (the harness's app callback),
 * application sends, resets, pings and line errors. Endpoint invariants (fz_link_check) are
 * checked after every operation. Script format: tests/fuzz/README.md.
 */
#ifndef TESTS_FUZZ_LIB_SCRIPT_H
#define TESTS_FUZZ_LIB_SCRIPT_H

#include <stddef.h>
#include <stdint.h>

#include "firmware/link/link.h"

struct fz_script {
    enum link_role target_role;
    const uint8_t *rx_types; /* reliable types the target receives (the peer sends)   */
    size_t n_rx_types;
    const uint8_t *tx_types; /* reliable types the target's application sends         */
    size_t n_tx_types;
    /* The target's application: one delivered message (then released by the interpreter). */
    void (*app)(struct link *l, const struct link_msg *m, uint32_t now);
    /* Called once the session is up, before the script (may be NULL). */
    void (*app_reset)(void);
    /* A target with its own application (the firmware's command handler): when ep_init is set,
     * the interpreter talks to the target only through these, as the firmware's main loop
     * does, and app is not used (the target consumes its messages inside ep_tx). ep_init
     * (re)initializes the target and returns its endpoint, for the invariant checks. */
    struct link *(*ep_init)(uint32_t now);
    void (*ep_rx)(const uint8_t *b, size_t n, uint32_t now);
    int (*ep_tx)(uint32_t now, uint8_t *out, size_t cap);
};

/* Runs the script in data[0..size) against a fresh pair of endpoints. */
void fz_script_run(const struct fz_script *s, const uint8_t *data, size_t size);

#endif /* TESTS_FUZZ_LIB_SCRIPT_H */
