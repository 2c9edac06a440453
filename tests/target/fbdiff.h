/*
 * tests/target/fbdiff.h - comparing two XRGB8888 framebuffers in host tests: the pixels that
 * differ, the largest channel difference and the lit (non-black) pixels of the first. Header
 * only (static inline), for tests/vertex/test_frame.c and tests/mesh/test_retained_frame.c.
 */
#ifndef TESTS_TARGET_FBDIFF_H
#define TESTS_TARGET_FBDIFF_H

#include <stddef.h>
#include <stdint.h>
#include <stdlib.h>

/* len bytes of a and b (whole pixels of 4 bytes, B, G, R, X); returns the differing pixels */
static inline size_t
fb_diff(const uint8_t *a, const uint8_t *b, size_t len, int *maxd, size_t *lit)
{
    size_t n = 0;

    *maxd = 0;
    *lit = 0;
    for (size_t i = 0; i + 3 < len; i += 4) {
        int d = 0;

        for (int k = 0; k < 3; k++) {
            int e = abs(a[i + k] - b[i + k]);

            d = e > d ? e : d;
        }
        n += d != 0;
        *lit += (a[i] | a[i + 1] | a[i + 2]) != 0;
        *maxd = d > *maxd ? d : *maxd;
    }
    return n;
}

#endif
