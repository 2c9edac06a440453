/*
 * tests/fuzz/lib_file.h - a fuzz input as a file, for loaders that take a path (lib_file.c).
 */
#ifndef TESTS_FUZZ_LIB_FILE_H
#define TESTS_FUZZ_LIB_FILE_H

#include <stddef.h>
#include <stdint.h>

/* Writes data to <private tmp dir>/input<ext> (replacing the previous one); returns the path. */
const char *fz_file_put(const uint8_t *data, size_t size, const char *ext);

#endif /* TESTS_FUZZ_LIB_FILE_H */
