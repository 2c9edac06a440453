/*
 * tests/link/test_rle.c - the READBACK_RLE pixel code (firmware/link/rle.h): every image coded
 * and decoded in chunks of random sizes gives back its rectangle bit for bit and leaves the
 * pixels outside it alone; hard images (one colour, the first pixel's colour, noise with
 * random x bytes, one pixel changed, full-width rows, smooth gradients, a 1x1 and an empty
 * rectangle); the code's size where it is known (a run is 1 byte per 62 pixels); and bad
 * streams refused: an op cut short, a run or pixel past the rectangle, bytes after its end,
 * and random garbage never written outside the rectangle.
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "firmware/link/rle.h"
#include "tests/target/check.h"
#include "tests/target/rng.h"

#define W 97
#define H 61
#define GUARD 0xA5u

static _Alignas(4) uint8_t src[W * H * 4], dst[W * H * 4];
static uint8_t code[W * H * 5 + 64];

static void
put_px(uint8_t *fb, uint32_t x, uint32_t y, uint32_t px)
{
    uint8_t *p = fb + (y * W + x) * 4u;

    p[0] = (uint8_t)px;
    p[1] = (uint8_t)(px >> 8);
    p[2] = (uint8_t)(px >> 16);
    p[3] = (uint8_t)(px >> 24);
}

/* Codes r of src in chunks of random caps (RLE_FILL_MIN..238); returns the code length. */
static size_t
encode(struct rng *g, const struct rle_rect *r, size_t *chunks)
{
    struct rle_state e;
    size_t n = 0, k;

    rle_enc_init(&e, src, r);
    *chunks = 0;
    while ((k = rle_enc_fill(&e, src, code + n, (size_t)rng_range(g, RLE_FILL_MIN, 238))) > 0) {
        n += k;
        (*chunks)++;
    }
    return n;
}

/* Decodes code[0..n) in one piece into a dst filled with GUARD. Returns rle_dec_feed's result
 * and sets *done. */
static int
decode(const struct rle_rect *r, size_t n, int *done)
{
    struct rle_state d;
    int rc;

    memset(dst, GUARD, sizeof(dst));
    rle_dec_init(&d, r);
    rc = rle_dec_feed(&d, dst, code, n);
    *done = rle_done(&d);
    return rc;
}

/* The rectangle equals src's, and everything outside it is still GUARD. */
static int
same(const struct rle_rect *r)
{
    for (uint32_t y = 0; y < H; y++) {
        for (uint32_t x = 0; x < W; x++) {
            int in = x >= r->x0 && x < r->x0 + r->w && y >= r->y0 && y < r->y0 + r->h;
            const uint8_t *a = src + (y * W + x) * 4u, *b = dst + (y * W + x) * 4u;

            for (int c = 0; c < 4; c++) {
                if (in ? a[c] != b[c] : b[c] != GUARD) {
                    return 0;
                }
            }
        }
    }
    return 1;
}

/* Round trip of r; also decodes the encoder's own chunks one by one (the device's messages). */
static int
round_trip(struct rng *g, const struct rle_rect *r, size_t *len)
{
    struct rle_state e, d;
    uint8_t chunk[238];
    size_t chunks, k;
    int done, ok;

    *len = encode(g, r, &chunks);
    ok = decode(r, *len, &done) == 0 && done && same(r);
    memset(dst, GUARD, sizeof(dst));
    rle_enc_init(&e, src, r);
    rle_dec_init(&d, r);
    while (ok && (k = rle_enc_fill(&e, src, chunk, (size_t)rng_range(g, RLE_FILL_MIN, 238))) > 0) {
        ok = rle_dec_feed(&d, dst, chunk, k) == 0;
    }
    return ok && rle_done(&d) && same(r);
}

static struct rle_rect
full(void)
{
    struct rle_rect r = {0, 0, W, H, W};

    return r;
}

static void
fill(uint32_t px)
{
    for (uint32_t y = 0; y < H; y++) {
        for (uint32_t x = 0; x < W; x++) {
            put_px(src, x, y, px);
        }
    }
}

static void
test_random(struct rng *g)
{
    unsigned fails = 0, first = 0, n = 2000;

    for (unsigned t = 0; t < n; t++) {
        struct rle_rect r;
        size_t len;
        uint32_t base = rng_u32(g), kind = (uint32_t)rng_below(g, 4);

        r.stride = W;
        r.x0 = (uint32_t)rng_below(g, W);
        r.y0 = (uint32_t)rng_below(g, H);
        r.w = (uint32_t)rng_range(g, 0, W - r.x0);
        r.h = (uint32_t)rng_range(g, 0, H - r.y0);
        /* a mix of smooth areas, repeats, small and large steps, and x bytes */
        for (uint32_t y = 0; y < H; y++) {
            for (uint32_t x = 0; x < W; x++) {
                uint32_t px;

                if (kind == 0) {
                    px = rng_u32(g);
                } else if (kind == 1) {
                    px = base + (uint32_t)rng_below(g, 3) * 0x010101u;
                } else if (kind == 2) {
                    px = rng_below(g, 4) == 0 ? rng_u32(g) & 0x00FFFFFFu : base & 0x00FFFFFFu;
                } else {
                    px = (base & 0xFF000000u) | ((x * 3u + y) & 0xFFu) << 16 |
                         ((x + y * 2u) & 0xFFu) << 8 | ((x * 5u) & 0xFFu);
                }
                put_px(src, x, y, px);
            }
        }
        if (!round_trip(g, &r, &len) && fails++ == 0) {
            first = t;
        }
    }
    CHECK(fails == 0, "%u random images and rectangles round-trip in random chunks (%u failed, "
          "first %u)", n, fails, first);
}

static void
test_hard(struct rng *g)
{
    struct rle_rect r = full(), one = {5, 7, 1, 1, W}, none = {3, 3, 0, 5, W};
    size_t len, px = (size_t)W * H;
    int ok;

    fill(0x00000000u);
    ok = round_trip(g, &r, &len);
    CHECK(ok && len == (px + RLE_RUN_MAX - 1) / RLE_RUN_MAX,
          "all the first pixel's colour (0): runs only, %zu bytes for %zu pixels", len, px);
    fill(0x00336699u);
    ok = round_trip(g, &r, &len);
    CHECK(ok && len <= 4 + (px + RLE_RUN_MAX - 1) / RLE_RUN_MAX,
          "all one colour: one RGB op and runs, %zu bytes", len);
    fill(0x7F336699u);
    ok = round_trip(g, &r, &len);
    CHECK(ok && len <= 5 + (px + RLE_RUN_MAX - 1) / RLE_RUN_MAX,
          "all one colour with x = 0x7f: one XRGB op and runs, %zu bytes", len);
    put_px(src, 40, 30, 0x7F336698u);
    ok = round_trip(g, &r, &len);
    CHECK(ok, "one pixel changed (by 1 in blue) round-trips, %zu bytes", len);
    for (size_t i = 0; i < sizeof(src); i++) {
        src[i] = (uint8_t)rng_u32(g);
    }
    ok = round_trip(g, &r, &len);
    CHECK(ok && len <= px * 5, "noise, x bytes random: %zu bytes for %zu "
          "pixels (at most 5 a pixel)", len, px);
    for (uint32_t y = 0; y < H; y++) {
        for (uint32_t x = 0; x < W; x++) {
            put_px(src, x, y, (y & 1) ? 0x00FFFFFFu : (x * 2u) << 8);
        }
    }
    r.y0 = 10;
    r.h = 20;
    ok = round_trip(g, &r, &len);
    CHECK(ok, "full-width rows (alternating white and a ramp), rows 10-29: "
          "%zu bytes", len);
    for (uint32_t y = 0; y < H; y++) {
        for (uint32_t x = 0; x < W; x++) {
            put_px(src, x, y, (x + y) << 16 | (x + y) << 8 | (x + y));
        }
    }
    r = full();
    ok = round_trip(g, &r, &len);
    CHECK(ok && len <= px + 4u * H, "a smooth gradient (steps of 1): %zu bytes, at most one "
          "a pixel plus an RGB op a row start", len);
    ok = round_trip(g, &one, &len);
    CHECK(ok && len >= 1, "a 1x1 rectangle: %zu bytes", len);
    ok = round_trip(g, &none, &len);
    CHECK(ok && len == 0, "an empty rectangle: no bytes (%zu)", len);
}

static void
test_bad(struct rng *g)
{
    struct rle_rect r = {10, 10, 8, 4, W}, big = full();
    struct rle_state d;
    int done;
    size_t len, chunks;
    static const uint8_t run_past[] = {0xC0 | 31, 0xC0 | 0}; /* 32 + 1 pixels of 32 */
    static const uint8_t exact[] = {0xC0 | 31};
    static const uint8_t after[] = {0xC0 | 31, 0x00};
    static const uint8_t cut_rgb[] = {0xFE, 1, 2};
    static const uint8_t cut_xrgb[] = {0xFF, 1, 2, 3};
    static const uint8_t cut_luma[] = {0x80};
    unsigned outside = 0, total = 3000, ok = 0;

    memcpy(code, run_past, sizeof(run_past));
    CHECK(decode(&r, sizeof(run_past), &done) == -EBADMSG, "a run past the rectangle is refused");
    memcpy(code, exact, sizeof(exact));
    CHECK(decode(&r, sizeof(exact), &done) == 0 && done, "a run to the rectangle's end is not");
    memcpy(code, after, sizeof(after));
    CHECK(decode(&r, sizeof(after), &done) == -EBADMSG, "a byte after the last pixel is refused");
    memcpy(code, cut_rgb, sizeof(cut_rgb));
    CHECK(decode(&r, sizeof(cut_rgb), &done) == -EBADMSG, "an RGB op cut short is refused");
    memcpy(code, cut_xrgb, sizeof(cut_xrgb));
    CHECK(decode(&r, sizeof(cut_xrgb), &done) == -EBADMSG, "an XRGB op cut short is refused");
    memcpy(code, cut_luma, sizeof(cut_luma));
    CHECK(decode(&r, sizeof(cut_luma), &done) == -EBADMSG, "a LUMA op cut short is refused");
    rle_dec_init(&d, &r);
    CHECK(rle_dec_feed(&d, dst, code, 0) == 0 && !rle_done(&d), "no bytes: not done");
    /* a stream cut short is not done */
    fill(0);
    for (uint32_t i = 0; i < W; i++) {
        put_px(src, i, 3, rng_u32(g) & 0x00FFFFFFu);
    }
    len = encode(g, &big, &chunks);
    CHECK(len > 10 && decode(&big, len - 5, &done) == 0 && !done, "a stream cut at an op "
          "boundary decodes but is not done");
    /* garbage: never a write outside the rectangle, and never past it */
    for (unsigned t = 0; t < total; t++) {
        size_t n = (size_t)rng_range(g, 1, 300);

        for (size_t i = 0; i < n; i++) {
            code[i] = (uint8_t)rng_u32(g);
        }
        memset(src, GUARD, sizeof(src)); /* only the outside is compared */
        ok += decode(&r, n, &done) == 0;
        for (uint32_t y = 0; y < H; y++) {
            for (uint32_t x = 0; x < W; x++) {
                int in = x >= r.x0 && x < r.x0 + r.w && y >= r.y0 && y < r.y0 + r.h;

                outside += !in && memcmp(dst + (y * W + x) * 4u, "\xA5\xA5\xA5\xA5", 4) != 0;
            }
        }
    }
    CHECK(outside == 0, "%u garbage streams (%u accepted, the rest refused): no byte written "
          "outside the rectangle", total, ok);
}

int
main(void)
{
    struct rng g;

    rng_init(&g, "test_rle", 15);
    test_random(&g);
    test_hard(&g);
    test_bad(&g);
    return check_done();
}
