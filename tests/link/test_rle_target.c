/*
 * tests/link/test_rle_target.c - the READBACK_RLE pixel code on the rv32 target: what coding a
 * frame's rectangle costs the device, and that the target's decoder gives it back. The image
 * is a shaded sphere like a rendered frame's: Lambert intensity from the sphere's normal
 * (integer square root), times a material colour, rounded, on a black clear, 320x240 with the
 * sphere 200 px across; the rectangle is its bounding box. The encoder's cost is measured in
 * retired instructions per rectangle pixel (timer_instret64) and bounded at 160: measured 123
 * (4.99 M for the 201 x 201 rectangle, most of it coded pixels: a run pixel costs the prediction
 * and a compare, a coded one the op and the table besides). For comparison, printed: the
 * framebuffer CRC-32C that NO_FB_CRC saves, 3.07 M for 320 x 240 (10 a byte); the v1.0 readback
 * of the whole framebuffer also cost the link about 30 instructions a byte sent (COBS and
 * CRC-32C of every frame) for 307,200 bytes, the coded one for 30,893.
 */
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "firmware/link/crc32c.h"
#include "firmware/link/rle.h"
#include "hal/timer.h"
#include "tests/target/check.h"

#define W 320
#define H 240
#define R 100 /* the sphere's radius, pixels */
#define CX 160
#define CY 120

static _Alignas(4) uint8_t fb[W * H * 4], copy[W * H * 4];
static uint8_t code[W * H * 5];

static uint32_t
isqrt(uint32_t v)
{
    uint32_t r = 0, bit = 1u << 30;

    while (bit > v) {
        bit >>= 2;
    }
    while (bit != 0) {
        if (v >= r + bit) {
            v -= r + bit;
            r = (r >> 1) + bit;
        } else {
            r >>= 1;
        }
        bit >>= 2;
    }
    return r;
}

static void
shade_sphere(void)
{
    static const uint32_t rgb[3] = {200, 150, 90};

    memset(fb, 0, sizeof(fb));
    for (int y = 0; y < H; y++) {
        for (int x = 0; x < W; x++) {
            int dx = x - CX, dy = y - CY;
            int32_t d2 = R * R - dx * dx - dy * dy;
            uint8_t *p = fb + (y * W + x) * 4;

            if (d2 < 0) {
                continue;
            }
            /* light (-1, -1, 2)/sqrt(6): n.l = (-dx - dy + 2 z) / (R sqrt 6), in Q8 */
            int32_t nl = (-dx - dy + 2 * (int32_t)isqrt((uint32_t)d2)) * 256 / (R * 245 / 100);
            nl = nl < 0 ? 0 : nl > 256 ? 256 : nl;
            for (int c = 0; c < 3; c++) {
                p[2 - c] = (uint8_t)((rgb[c] * (uint32_t)(26 + nl * 230 / 256) + 128) >> 8);
            }
        }
    }
}

int
main(void)
{
    struct rle_rect r = {CX - R, CY - R, 2 * R + 1, 2 * R + 1, W};
    struct rle_state e, d;
    size_t n = 0, k;
    uint64_t t0, instr;
    uint32_t px = r.w * r.h;

    shade_sphere();
    t0 = timer_instret64();
    rle_enc_init(&e, fb, &r);
    while ((k = rle_enc_fill(&e, fb, code + n, 234)) > 0) {
        n += k;
    }
    instr = timer_instret64() - t0;
    CHECK(instr <= 160u * px, "coding the %lux%lu rectangle: %lu instructions, %lu a pixel "
          "(bound 160), %lu bytes for %lu pixels", (unsigned long)r.w, (unsigned long)r.h,
          (unsigned long)instr, (unsigned long)(instr / px), (unsigned long)n,
          (unsigned long)px);
    t0 = timer_instret64();
    (void)crc32c(fb, sizeof(fb));
    instr = timer_instret64() - t0;
    printf("# the CRC-32C of the %dx%d framebuffer: %lu instructions\n", W, H,
           (unsigned long)instr);
    memset(copy, 0, sizeof(copy));
    rle_dec_init(&d, &r);
    CHECK(rle_dec_feed(&d, copy, code, n) == 0 && rle_done(&d) && memcmp(copy, fb, sizeof(fb)) == 0,
          "the target's decoder gives the frame back byte for byte");
    return check_done();
}
