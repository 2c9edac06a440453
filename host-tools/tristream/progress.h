/*
 * host-tools/tristream/progress.h - the one-line progress bars of `render` on a terminal: the
 * triangles streamed, then the framebuffer read back.
 */
#ifndef TRISTREAM_PROGRESS_H
#define TRISTREAM_PROGRESS_H

#include <stddef.h>
#include <stdint.h>

/* Redraws "[####    ] sent/total sent, acked acked, N tri/s, R retx" on stderr; final ends
 * the line. Callers decide whether stderr is a terminal (progress_wanted). */
void progress_draw(size_t sent, size_t acked, size_t total, double tris_per_s, uint32_t retx,
                   int final);

/* Redraws "[####    ] readback got/total KB, R KB/s" (bytes below 10 KB) on stderr; final
 * ends the line. */
void progress_draw_readback(size_t got, size_t total, double bytes_per_s, int final);

/* The same bar for any byte count: "[####    ] WHAT got/total KB, R KB/s" (a retained mesh's
 * upload: WHAT "upload"). */
void progress_draw_bytes(const char *what, size_t got, size_t total, double bytes_per_s,
                         int final);

/* 1 when stderr is a terminal and TRISTREAM_NO_PROGRESS is not set. */
int progress_wanted(void);

#endif
