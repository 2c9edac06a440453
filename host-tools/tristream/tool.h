/*
 * host-tools/tristream/tool.h - exit codes and error reporting shared by every tristream module.
 *
 * Each module reports a failure once, on stderr, as "tristream: <what>", and returns one of the
 * documented exit codes below; main() passes the code on unchanged. The codes are part of the
 * tool's interface (README.md, `tristream --help`) and scripts test them.
 */
#ifndef TRISTREAM_TOOL_H
#define TRISTREAM_TOOL_H

#include <stddef.h>

enum tool_exit {
    EXIT_OK = 0,
    EXIT_INTERNAL = 1, /* out of memory, a bug, an unexpected system error */
    EXIT_USAGE = 2,    /* bad command line */
    EXIT_INPUT = 3,    /* scene missing, unsupported, malformed, empty, bad coordinates */
    EXIT_OUTPUT = 4,   /* an output file cannot be written */
    EXIT_LINK = 5,     /* port cannot be opened, nothing listening, no answer, link lost */
    EXIT_DEVICE = 6,   /* the device refused a command or reported an error */
    EXIT_MISMATCH = 7, /* result differs: CRC mismatch, error above --max-err */
};

/* Prints "tristream: <fmt>" and a newline on stderr; returns code so callers can write
 * `return tool_error(EXIT_INPUT, "...")`. */
int tool_error(int code, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

/* The name messages start with ("tristream"; other programs that link these modules, such as
 * the bench, set their own). */
extern const char *tool_progname;

/* Warning on stderr (does not change the exit code). */
void tool_warn(const char *fmt, ...) __attribute__((format(printf, 1, 2)));

/* calloc/realloc that exit with EXIT_INTERNAL on failure or on n * size overflow. */
void *tool_calloc(size_t n, size_t size);
void *tool_realloc_array(void *p, size_t n, size_t size);

/* Room for one more element in a growable array of count elements of size bytes with capacity
 * *cap: p itself while count < *cap, else p grown to twice *cap (first when *cap is 0), *cap
 * updated. Exits like tool_realloc_array when out of memory. */
void *tool_grow(void *p, size_t count, size_t *cap, size_t first, size_t size);

/* The monotonic clock in seconds (for bounds and frame times). */
double tool_now_s(void);

#endif
