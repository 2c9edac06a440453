/*
 * host-tools/tristream/progress.c - terminal progress bar (see progress.h).
 */
#include "host-tools/tristream/progress.h"

#include <stdio.h>
#include <stdlib.h>
#include <unistd.h>

#define BAR 24

void
progress_draw(size_t sent, size_t acked, size_t total, double tris_per_s, uint32_t retx,
              int final)
{
    char bar[BAR + 1];
    size_t i, fill = total ? acked * BAR / total : BAR;

    for (i = 0; i < BAR; i++) {
        bar[i] = i < fill ? '#' : (i < (total ? sent * BAR / total : BAR) ? '-' : ' ');
    }
    bar[BAR] = '\0';
    fprintf(stderr, "\r[%s] %zu/%zu sent, %zu acked, %.0f tri/s, %lu retx \033[K%s", bar, sent,
            total, acked, tris_per_s, (unsigned long)retx, final ? "\n" : "");
    fflush(stderr);
}

int
progress_wanted(void)
{
    return isatty(2) && !getenv("TRISTREAM_NO_PROGRESS");
}
