/*
 * firmware/link/rle.h - the pixel code of READBACK_RLE (TRILINK v1.1, PROTOCOL.md section 7):
 * a rectangle of an XRGB8888 framebuffer as a byte stream of run-length and small-difference
 * ops, encoded on the device in chunks and decoded on the host. Shared by the firmware, the
 * host tool and the tests, like msg.c; integer only, no allocation, bounded work per byte.
 *
 * A pixel is the little-endian 32-bit word of its 4 framebuffer bytes: x (bits 31:24, the
 * unused byte, kept exactly), r (23:16), g (15:8), b (7:0). Pixels are coded row by row, left
 * to right, top row first, each against its prediction P from the rectangle's pixels already
 * coded: per channel the plane through the left, upper and upper-left pixels, left + up -
 * upper-left clamped to 0..255 (x: the left pixel's), the left pixel in the top row, the upper
 * one in the left column, 0 for the first. Shaded surfaces are close to planes, which the predictor continues exactly,
 * so most of a frame is runs, and most of the rest is the rounding of the shading: one
 * channel off by one, two such pixels a byte (PAIR). A table of 52 pixels seen (RLE_HASH)
 * codes edges back to a colour met before. The ops (after the QOI image format's, with its
 * "previous pixel" replaced by P and its alpha by the x byte); all wrap mod 256, x is P's
 * unless given:
 *
 *   0x00 + i (i < 52)     INDEX  the pixel is table[i]
 *   0x34 + 7 a + b        PAIR   this pixel is P + STEP[a] (a > 0), the next one its own
 *                                P + STEP[b]; STEP = none, r+1, r-1, g+1, g-1, b+1, b-1
 *   0x65 + 9 r + 3 g + b  DIFF   r, g, b differ from P's by r-1, g-1, b-1 (-1..1 each)
 *   10gggggg rrrrbbbb     LUMA   g differs by gggggg-32 (-32..31); r by that + rrrr-8, b by
 *                                that + bbbb-8 (-8..7)
 *   11nnnnnn (n < 62)     RUN    n+1 pixels (1..62), each its own prediction
 *   11111110 r g b        RGB    r, g, b given
 *   11111111 b g r x      XRGB   the whole pixel, little-endian
 *
 * Every pixel coded by PAIR, DIFF, LUMA, RGB or XRGB is stored in table[RLE_HASH(pixel)]. A stream ends
 * when the rectangle's last pixel is coded; the encoder never splits an op across two
 * rle_enc_fill() outputs (each READBACK_RLE_DATA message holds whole ops), and the decoder
 * refuses an op cut at the end of its input, a run or op past the rectangle, and bytes after
 * its end. Tests: tests/link/test_rle.c (round trips on random and hard images, bad streams).
 */
#ifndef FIRMWARE_LINK_RLE_H
#define FIRMWARE_LINK_RLE_H

#include <stddef.h>
#include <stdint.h>

#define RLE_OP_MAX   5u  /* the longest op: XRGB */
#define RLE_FILL_MIN 6u  /* rle_enc_fill's smallest useful cap: a pending RUN and one op */
#define RLE_RUN_MAX  62u
#define RLE_TABLE    52u
#define RLE_STEPS    7u  /* a PAIR's residuals per pixel */
#define RLE_HASH(px) ((((px) >> 16 & 0xFFu) * 3u + ((px) >> 8 & 0xFFu) * 5u + ((px) & 0xFFu) * 7u + \
                       ((px) >> 24) * 11u) % RLE_TABLE)

/* A rectangle of a framebuffer of 32-bit pixels: w x h pixels from (x0, y0), rows stride
 * pixels apart. The framebuffers given to the coder are 4-byte aligned (pixels are read as
 * words). */
struct rle_rect {
    uint32_t x0, y0, w, h, stride;
};

struct rle_state {
    uint32_t table[RLE_TABLE];
    uint32_t x, y;  /* the next pixel of the rectangle (y == h: all coded) */
    uint32_t run;   /* encoder: pixels equal to prev not yet coded; decoder: unused */
    struct rle_rect r;
};

/* Encoder over the framebuffer bytes fb (4 per pixel, read little-endian). */
void rle_enc_init(struct rle_state *e, const uint8_t *fb, const struct rle_rect *r);

/* Codes the next pixels into out (at most cap bytes, whole ops) and returns the bytes written:
 * 0 once the stream is complete (rle_done). cap < RLE_FILL_MIN writes nothing. */
size_t rle_enc_fill(struct rle_state *e, const uint8_t *fb, uint8_t *out, size_t cap);

/* Decoder into the framebuffer bytes fb (the caller's copy, 4 bytes per pixel). */
void rle_dec_init(struct rle_state *d, const struct rle_rect *r);

/* Decodes n bytes of whole ops into fb. 0, or -EBADMSG: an op cut short, a run or pixel past the
 * rectangle's end, a reserved code (none: every byte value is an op), or bytes after the end.
 * After an error the state is unusable (start again with rle_dec_init). */
int rle_dec_feed(struct rle_state *d, uint8_t *fb, const uint8_t *in, size_t n);

/* 1 when every pixel of the rectangle has been decoded (or coded). */
int rle_done(const struct rle_state *s);

#endif /* FIRMWARE_LINK_RLE_H */
