/*
 * tests/fuzz/lib_msg.h - the payload decoder oracle (lib_msg.c) shared by the fuzz harnesses.
 */
#ifndef TESTS_FUZZ_LIB_MSG_H
#define TESTS_FUZZ_LIB_MSG_H

#include <stddef.h>
#include <stdint.h>

/* Decodes payload p[0..len) of a frame of this type and checks the decoder's promises.
 * Returns 1 (decoded), 0 (rejected) or -1 (no decoder for the type). Aborts on a violation. */
int fz_msg_check(uint8_t type, const uint8_t *p, size_t len);

#endif /* TESTS_FUZZ_LIB_MSG_H */
