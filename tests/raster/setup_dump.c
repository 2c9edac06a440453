/*
 * tests/raster/setup_dump.c: prints a CRC-32C of every TRI command word, every setup plane
 * (normal-like wide attributes, the kept depth plane; setup_planes3_orig must give the same
 * planes, else it prints FAIL and exits 1), every Q9.6 TRI (setup_triangle_tri +
 * setup_emit_tri_q6: its 32-bit numerators and mulh start values against the int64 ones) and
 * every span of the span iterator (its 32-bit divisions against the 64-bit ones) that setup produces for 20000 deterministic random
 * triangles: small ones, slivers, huge ones, H3 range-limit vertices (+-32767 subpixels),
 * extreme colours and depths. Built twice, with setup's 32-bit fast paths and with
 * -DSETUP_WIDE_ONLY (the 64-bit reference paths); tests/raster/setup32.sh requires the two
 * outputs to be equal, i.e. the fast paths bit-identical to the 64-bit ones.
 */
#include <stdio.h>

#include "hal/gen/rast_regs.h"
#include "tests/raster/rtest.h"

#define NTRI 20000
#define W    64
#define H    48

static int32_t
coord(uint32_t *s, int cls, int32_t c, int size)
{
    switch (cls) {
    case 0: /* anywhere in Q12.4 */
        return (int32_t)(rtest_rand(s) % 65535u) - 32767;
    case 1: /* at the limits */
        return (rtest_rand(s) & 1) ? 32767 - (int32_t)(rtest_rand(s) & 3)
                                   : -32767 + (int32_t)(rtest_rand(s) & 3);
    default: /* around c within size px */
        return c + (int32_t)(rtest_rand(s) % (uint32_t)(size * 16 + 1)) - size * 8;
    }
}

int
main(void)
{
    struct rtest r;
    uint32_t seed = 2024, crc = 0, words[RAST_TRI_WORDS + 12];
    int tris = 0, planes = 0, q6tris = 0;
    long spans = 0;

    if (rtest_open(&r, W, H, 4096) != 0) {
        printf("FAIL open\n");
        return 1;
    }
    /* the software setup's TRI words (setup_draw() would send TRI_V to the model's setup unit,
     * which test_rast_setup_unit compares with these) */
    r.dev.caps &= ~RAST_CAPS_SETUP;
    r.cfg.zflags = RAST_DRAW_ZTEST | RAST_DRAW_ZWRITE;
    for (int i = 0; i < NTRI; i++) {
        struct setup_vertex v[3];
        struct setup_tri t;
        int cls = i % 8 == 0 ? 0 : i % 8 == 1 ? 1 : 2;
        int size = i % 8 == 2 ? 2000 : 1 + (int)(rtest_rand(&seed) % 64u);
        int32_t cx = (int32_t)(rtest_rand(&seed) % (W * 16)), cy = (int32_t)(rtest_rand(&seed) % (H * 16));

        for (int k = 0; k < 3; k++) {
            uint32_t c = rtest_rand(&seed);

            v[k].x = coord(&seed, cls, cx, size);
            v[k].y = coord(&seed, cls, cy, i % 8 == 3 ? 1 : size); /* class 3: slivers */
            v[k].z = (i & 16) ? rtest_rand(&seed) & 0xffffffu : (c & 1) ? 0xffffffu : c & 0xffu;
            v[k].r = (uint8_t)((i & 32) ? (c >> 8) : (c & 256) ? 255 : 0);
            v[k].g = (uint8_t)(c >> 16);
            v[k].b = (uint8_t)(c >> 24);
        }
        if (setup_draw(&r.dev, v, &r.cfg) == 0) {
            uint32_t end = r.dev.tail == 0 ? r.dev.ring_words : r.dev.tail;

            crc ^= rtest_crc(&r.dev.ring[end - RAST_TRI_WORDS], RAST_TRI_WORDS * 4) + (uint32_t)i;
            crc = crc * 0x9e3779b1u;
            tris++;
        }
        /* the Q9.6 TRI (adaptive pieces): int16 colours, any in the first half, [0, 2^15) after */
        if (setup_triangle_tri(&t, v, &r.cfg) == 0 && t.bx0 < t.bx1 && t.by0 < t.by1) {
            int16_t q6[3][3];

            for (int k = 0; k < 3; k++) {
                for (int c = 0; c < 3; c++) {
                    uint32_t x = rtest_rand(&seed);

                    q6[k][c] = (int16_t)(i < NTRI / 2 ? x : (x & 1) ? x & 0x7fffu : (x & 2) ? 0x7fff : 0);
                }
            }
            if (setup_emit_tri_q6(&r.dev, &t, (const int16_t(*)[3])q6) == 0) {
                uint32_t end = r.dev.tail == 0 ? r.dev.ring_words : r.dev.tail;

                crc ^= rtest_crc(&r.dev.ring[end - RAST_TRI_WORDS], RAST_TRI_WORDS * 4) + (uint32_t)i;
                crc = crc * 0x9e3779b1u;
                q6tris++;
            }
        }
        if (setup_triangle(&t, v, &r.cfg) == 0 && t.bx0 < t.bx1 && t.by0 < t.by1) {
            struct setup_plane p, p3[3];
            int32_t av[3][3]; /* [vertex][component] */
            int n = 0;

            for (int c = 0; c < 3; c++) {
                /* Q1.14-like values (|a| < 2^15): wide numerators */
                int32_t a[3] = {(int32_t)(rtest_rand(&seed) % 32767u) - 16383,
                                (int32_t)(rtest_rand(&seed) % 32767u) - 16383,
                                (int32_t)(rtest_rand(&seed) & 1) * 32767 - 16383};

                setup_plane_orig(&t, a, &p);
                words[n++] = (uint32_t)p.at0;
                words[n++] = (uint32_t)p.dx;
                words[n++] = (uint32_t)p.dy;
                av[0][c] = a[0];
                av[1][c] = a[1];
                av[2][c] = a[2];
            }
            /* the three-plane form must give the same planes */
            setup_planes3_orig(&t, av[0], av[1], av[2], p3);
            for (int c = 0; c < 3; c++) {
                if ((uint32_t)p3[c].at0 != words[3 * c] || (uint32_t)p3[c].dx != words[3 * c + 1] ||
                    (uint32_t)p3[c].dy != words[3 * c + 2]) {
                    printf("FAIL setup_planes3_orig differs from setup_plane_orig (triangle %d)\n", i);
                    return 1;
                }
            }
            words[n++] = (uint32_t)t.z.at0;
            words[n++] = (uint32_t)t.z.dx;
            words[n++] = (uint32_t)t.z.dy;
            crc ^= rtest_crc(words, (size_t)n * 4) + (uint32_t)i;
            crc = crc * 0x9e3779b1u;
            planes++;
            {
                struct setup_span_iter it;
                struct setup_span sp;

                setup_span_begin(&it, &t);
                while (setup_span_next(&it, &sp)) {
                    words[0] = (uint32_t)sp.y << 16 | (uint16_t)sp.x0;
                    words[1] = (uint32_t)sp.x1;
                    crc ^= rtest_crc(words, 8) + (uint32_t)i;
                    crc = crc * 0x9e3779b1u;
                    spans++;
                }
            }
        }
    }
    if (rast_finish(&r.dev) != 0) {
        printf("FAIL device error\n");
        return 1;
    }
    printf("setup %d tris %d planes %ld spans %d q6-tris crc %08x\n", tris, planes, spans, q6tris,
           (unsigned)crc);
    return 0;
}
