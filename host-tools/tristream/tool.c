/*
 * host-tools/tristream/tool.c - error reporting and checked allocation (see tool.h).
 */
#include "host-tools/tristream/tool.h"

#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <time.h>

const char *tool_progname = "tristream";

static void
vreport(const char *kind, const char *fmt, va_list ap)
{
    fprintf(stderr, "%s: %s", tool_progname, kind);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
}

int
tool_error(int code, const char *fmt, ...)
{
    va_list ap;

    va_start(ap, fmt);
    vreport("", fmt, ap);
    va_end(ap);
    return code;
}

void
tool_warn(const char *fmt, ...)
{
    va_list ap;

    va_start(ap, fmt);
    vreport("warning: ", fmt, ap);
    va_end(ap);
}

static void
out_of_memory(size_t n, size_t size)
{
    fprintf(stderr, "tristream: out of memory (%zu x %zu bytes)\n", n, size);
    exit(EXIT_INTERNAL);
}

void *
tool_calloc(size_t n, size_t size)
{
    void *p = calloc(n ? n : 1, size ? size : 1);

    if (!p) {
        out_of_memory(n, size);
    }
    return p;
}

void *
tool_realloc_array(void *p, size_t n, size_t size)
{
    void *q;

    if (size && n > SIZE_MAX / size) {
        out_of_memory(n, size);
    }
    q = realloc(p, (n * size) != 0 ? n * size : 1);
    if (!q) {
        out_of_memory(n, size);
    }
    return q;
}

void *
tool_grow(void *p, size_t count, size_t *cap, size_t first, size_t size)
{
    if (count < *cap) {
        return p;
    }
    *cap = *cap ? *cap * 2 : first;
    return tool_realloc_array(p, *cap, size);
}

double
tool_now_s(void)
{
    struct timespec ts;

    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}
