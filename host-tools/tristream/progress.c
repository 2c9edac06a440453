/*
 * host-tools/tristream/progress.c - terminal progress bars (see progress.h).
 */
#include "host-tools/tristream/progress.h"

#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#define BAR 24

/* '#' up to done, '-' up to sent, ' ' after (of total; a total of 0 is a full bar). */
static void
bar(char out[BAR + 1], size_t done, size_t sent, size_t total)
{
    size_t i, fill = total ? done * BAR / total : BAR, part = total ? sent * BAR / total : BAR;

    for (i = 0; i < BAR; i++) {
        out[i] = i < fill ? '#' : (i < part ? '-' : ' ');
    }
    out[BAR] = '\0';
}

void
progress_draw(size_t sent, size_t acked, size_t total, double tris_per_s, uint32_t retx,
              int final)
{
    char b[BAR + 1];

    bar(b, acked, sent, total);
    fprintf(stderr, "\r[%s] %zu/%zu sent, %zu acked, %.0f tri/s, %lu retx \033[K%s", b, sent,
            total, acked, tris_per_s, (unsigned long)retx, final ? "\n" : "");
    fflush(stderr);
}

void
progress_draw_bytes(const char *what, size_t got, size_t total, double bytes_per_s, int final)
{
    char b[BAR + 1];

    bar(b, got, got, total);
    if (total >= 10000) {
        fprintf(stderr, "\r[%s] %s %zu/%zu KB, %.1f KB/s \033[K%s", b, what, got / 1000,
                total / 1000, bytes_per_s / 1000.0, final ? "\n" : "");
    } else {
        fprintf(stderr, "\r[%s] %s %zu/%zu bytes, %.0f bytes/s \033[K%s", b, what, got, total,
                bytes_per_s, final ? "\n" : "");
    }
    fflush(stderr);
}

void
progress_draw_readback(size_t got, size_t total, double bytes_per_s, int final)
{
    progress_draw_bytes("readback", got, total, bytes_per_s, final);
}

int
progress_wanted(void)
{
    return isatty(2) && !getenv("TRISTREAM_NO_PROGRESS");
}
