/*
 * hal/rast_cmd.h: the rasterizer's command stream, the contract between firmware/setup (which
 * writes commands), hal/rast.c (which owns the ring) and model/ (which executes them).
 *
 * Commands live in a ring of 32-bit little-endian words in RAM that the device fetches (like a
 * DMA command processor). RING_HEAD/RING_TAIL are word offsets into the ring. A command never
 * straddles the end of the ring: the driver pads with a NOP to the end instead (a command whose
 * length runs past the end is error PAST_RING).
 *
 * Word 0 of every command is the header:
 *     bits  7:0  opcode (RAST_OP_*)
 *     bits 15:8  reserved, must be 0 (else BAD_OPCODE)
 *     bits 31:16 length in words, header included (>= 1; a wrong length for the opcode is BAD_LENGTH)
 *
 * Coordinates and formats (the fill rule, shared with firmware/setup/setup.h):
 *   - Screen space, x right, y down, origin at the framebuffer's top-left corner. Pixel (i, j)
 *     has its centre at (i + 0.5, j + 0.5). Vertices are Q12.4 (RAST_VERTEX_FRAC: 1/16 px), int16
 *     in [RAST_VERTEX_MIN, RAST_VERTEX_MAX] (+-2048 px).
 *   - Edge function of edge k, in units of (1/16 px)^2, evaluated at pixel centres:
 *         E_k(i, j) = C_k + A_k * (i - x0) + B_k * (j - y0)
 *     where (x0, y0) is the bbox origin and C_k the unbiased value there (int64). A pixel is
 *     covered when E_k + bias_k >= 0 for k = 0, 1, 2, with bias_k = 0 on a top or left edge
 *     (TL bit set) and -1 otherwise: the top-left rule, exact on integers.
 *     Setup orients every triangle so that the interior is E > 0 and E_0 + E_1 + E_2 = D
 *     (twice the area, D > 0) at every point: the Sierpinski units rely on it.
 *   - Attributes R, G, B (Q8.16) and Z (Q24.7, i.e. 24-bit depth with 7 fraction bits) are
 *     int32 plane values: V(i, j) = S + DX * (i - x0) + DY * (j - y0), evaluated with wrapping
 *     32-bit arithmetic (so intermediate overflow is harmless when the value at a covered pixel
 *     is in range). The output is truncated and clamped: colour = clamp(V >> 16, 0, 255),
 *     depth = clamp(V >> 7, 0, 0xffffff). Setup adds half an LSB to S so truncation rounds.
 *   - Depth: 24-bit unsigned, smaller is nearer; the z buffer holds one 32-bit word per pixel
 *     (depth in bits 23:0, stride FB_WIDTH * 4). ZTEST passes when new < stored (LESS);
 *     ZWRITE stores the new depth of every pixel that passes.
 *   - Clipping: pixels outside SCISSOR and outside the framebuffer are never written. Guard
 *     band: bbox coordinates must lie in [-RAST_GUARD_PX, RAST_GUARD_PX], |A|, |B| <=
 *     RAST_GUARD_AB and |C| < RAST_GUARD_C, else the TRI is rejected with error GUARD_BAND.
 */
#ifndef HAL_RAST_CMD_H
#define HAL_RAST_CMD_H

#include <stdint.h>

enum rast_op {
    RAST_OP_NOP = 0x00,    /* len >= 1; the other words are skipped (padding) */
    RAST_OP_TRI = 0x01,    /* len == RAST_TRI_WORDS */
    RAST_OP_SPAN = 0x02,   /* len == RAST_SPAN_WORDS */
    RAST_OP_PIXELS = 0x03, /* len == RAST_PIXELS_HDR_WORDS + count */
    RAST_OP_CLEAR = 0x04,  /* len == RAST_CLEAR_WORDS */
    RAST_OP_FENCE = 0x05,  /* len == RAST_FENCE_WORDS */
    RAST_OP_TRI_V = 0x06,  /* len == RAST_TRI_V_WORDS; interface 1.2, only where CAPS.SETUP */
};

#define RAST_CMD_HDR(op, len)  ((uint32_t)(op) | ((uint32_t)(len) << 16))
#define RAST_CMD_OP(hdr)       ((hdr) & 0xffu)
#define RAST_CMD_LEN(hdr)      ((hdr) >> 16)
#define RAST_CMD_MAX_WORDS     0xffffu

/* Two int16 in one word: lo in bits 15:0, hi in bits 31:16. */
#define RAST_PACK16(lo, hi)    (((uint32_t)(uint16_t)(int16_t)(lo)) | ((uint32_t)(uint16_t)(int16_t)(hi) << 16))
#define RAST_LO16(w)           ((int16_t)(uint16_t)((w) & 0xffffu))
#define RAST_HI16(w)           ((int16_t)(uint16_t)((w) >> 16))

/* Traversal modes (TRI word 3 bits 1:0). All give the same framebuffer, bit for bit. */
enum rast_mode {
    RAST_MODE_SERIAL = 0,  /* one unit, 1 px/clk */
    RAST_MODE_EVENODD = 1, /* one span, even/odd pixel streams: 2 px/clk (docs/METHODS.md §3) */
    RAST_MODE_SIERP = 2,   /* four units on the midline split (docs/METHODS.md §2) */
};

/* Draw flags (TRI word 3, SPAN word 2 bits 31:16). */
#define RAST_DRAW_MODE_MASK 0x3u
#define RAST_DRAW_ZTEST     (1u << 4)
#define RAST_DRAW_ZWRITE    (1u << 5)
#define RAST_DRAW_TL(k)     (1u << (8 + (k))) /* TRI only: edge k is a top or left edge */
#define RAST_DRAW_TL_MASK   (7u << 8)

/* Attribute order in TRI and SPAN. */
enum rast_attr { RAST_ATTR_R = 0, RAST_ATTR_G, RAST_ATTR_B, RAST_ATTR_Z, RAST_ATTRS };

#define RAST_COLOR_FRAC 16 /* R, G, B are Q8.16 */
#define RAST_Z_FRAC     7  /* Z is Q24.7 */
#define RAST_Z_MAX      0xffffffu

/*
 * The fixed-point contract in numbers, named once: the model (model/rast_tri.c) rejects a TRI
 * outside the guard band with GUARD_BAND; firmware/setup/setup.c derives its vertex range check
 * and its 32-bit fast path from these and proves with _Static_asserts that every TRI it writes is
 * inside the band (its overflow budget).
 */
#define RAST_VERTEX_FRAC 4                  /* vertex x, y are Q12.4: 1/16 px */
#define RAST_VERTEX_MIN  INT16_MIN          /* vertex x, y in subpixels: int16 */
#define RAST_VERTEX_MAX  INT16_MAX
#define RAST_GUARD_PX    2048               /* bbox x0, x1, y0, y1 in [-GUARD_PX, GUARD_PX] */
#define RAST_GUARD_AB    (1 << 21)          /* |A_k|, |B_k| <= RAST_GUARD_AB */
#define RAST_GUARD_C     ((int64_t)1 << 40) /* |C_k| < RAST_GUARD_C */

/*
 * TRI, RAST_TRI_WORDS words:
 *   0      header
 *   1      bbox x: x0 (bits 15:0), x1 (bits 31:16), int16 pixels, half-open [x0, x1)
 *   2      bbox y: y0, y1, likewise
 *   3      flags: mode (1:0), ZTEST (4), ZWRITE (5), TL bits of edges 0..2 (10:8)
 *   4..15  edges k = 0..2, four words each: A_k, B_k (int32), C_k low, C_k high (int64)
 *   16..27 attributes R, G, B, Z, three words each: S, DX, DY (int32)
 *   28..30 vertices v0, v1, v2: x (15:0), y (31:16), Q12.4; edge k runs from v_k to v_(k+1).
 *          Used only by the Sierpinski mode, which splits the triangle at the midpoints of its
 *          edges (the paper: sub-triangle vertices are computed before rasterization).
 */
#define RAST_TRI_BBOX_X 1
#define RAST_TRI_BBOX_Y 2
#define RAST_TRI_FLAGS  3
#define RAST_TRI_EDGE   4  /* + 4 * k */
#define RAST_TRI_ATTR   16 /* + 3 * attr */
#define RAST_TRI_VERT   28 /* + k */
#define RAST_TRI_WORDS  31

/*
 * TRI_V, RAST_TRI_V_WORDS words (interface 1.2, only on a device with CAPS.SETUP; BAD_OPCODE on
 * others): a Gouraud triangle by its vertices. The device's setup unit derives the TRI that
 * firmware/setup would send for it, bit for bit (the shared arithmetic is
 * firmware/setup/derive.h; the unit's contract and cycle cost: model/README.md "The setup unit"),
 * and executes that TRI.
 *   0      header
 *   1      bbox x, as TRI (the clipped bbox: its origin is where the edges and planes start)
 *   2      bbox y, likewise
 *   3      flags: mode (1:0), ZTEST (4), ZWRITE (5); any other bit is BAD_CONFIG
 *   4..6   vertices v0, v1, v2: x (15:0), y (31:16), Q12.4
 *   7..9   their depths, 24-bit (23:0; bits 31:24 ignored)
 *   10..12 their colours 0x00RRGGBB (bits 31:24 ignored)
 * D = (x1 - x0)(y2 - y0) - (x2 - x0)(y1 - y0): D == 0 draws nothing; D < 0 swaps v1 and v2
 * (setup's orientation). The bbox must lie in the guard band, else GUARD_BAND.
 */
#define RAST_TRI_V_BBOX_X 1
#define RAST_TRI_V_BBOX_Y 2
#define RAST_TRI_V_FLAGS  3
#define RAST_TRI_V_XY     4  /* + k */
#define RAST_TRI_V_Z      7  /* + k */
#define RAST_TRI_V_RGB    10 /* + k */
#define RAST_TRI_V_WORDS  13

/*
 * SPAN, RAST_SPAN_WORDS words: a horizontal run of interpolated pixels (no coverage test).
 *   0      header
 *   1      x0 (15:0), y (31:16)
 *   2      count (15:0), flags (31:16: ZTEST, ZWRITE as above, shifted down by 16: use
 *          RAST_SPAN_FLAGS(f))
 *   3..10  R, G, B, Z: S (value at pixel x0), DX, two words each
 * A span that leaves the framebuffer is error SPAN_OUTSIDE (nothing of it is drawn); pixels
 * outside the scissor are skipped.
 */
#define RAST_SPAN_XY     1
#define RAST_SPAN_COUNT  2
#define RAST_SPAN_ATTR   3 /* + 2 * attr */
#define RAST_SPAN_WORDS  11
#define RAST_SPAN_FLAGS(f) ((uint32_t)(f) << 16)

/*
 * PIXELS, header + count words: raw colours for per-pixel shading kernels.
 *   0      header
 *   1      x0 (15:0), y (31:16)
 *   2      count (15:0), flags (31:16: ZTEST, ZWRITE as for SPAN, RAST_SPAN_FLAGS(f))
 *   with ZTEST or ZWRITE (RAST_PIXELS_Z_WORDS more header words, since interface 1.1):
 *   3      Z start: the Q24.7 depth plane value at pixel x0 (half an LSB included, as in TRI)
 *   4      Z DX: its increment per pixel
 *   then   one word per pixel, 0x00RRGGBB (packed 8-bit RGB; bits 31:24 ignored)
 * Pixel x0 + i gets the depth clamp((Zstart + i * ZDX mod 2^32) >> 7, 0, 0xffffff), z-tested
 * and written exactly like a TRI pixel (LESS, PERF_ZREJECT). Setup fills Zstart and ZDX from the
 * triangle's own z plane, so a PIXELS pixel has bit for bit the depth the TRI of the same
 * triangle would give it. Leaving the framebuffer is error SPAN_OUTSIDE; pixels outside the
 * scissor are skipped; other flag bits are BAD_CONFIG.
 */
#define RAST_PIXELS_XY        1
#define RAST_PIXELS_COUNT     2
#define RAST_PIXELS_HDR_WORDS 3 /* without z */
#define RAST_PIXELS_ZS        3
#define RAST_PIXELS_ZDX       4
#define RAST_PIXELS_Z_WORDS   2
/* Header words of a PIXELS command with draw flags f (RAST_DRAW_ZTEST/ZWRITE). */
#define RAST_PIXELS_HDR_LEN(f) \
    (RAST_PIXELS_HDR_WORDS + (((f) & (RAST_DRAW_ZTEST | RAST_DRAW_ZWRITE)) ? RAST_PIXELS_Z_WORDS : 0))
#define RAST_PIXELS_MAX       (RAST_CMD_MAX_WORDS - RAST_PIXELS_HDR_WORDS)

/*
 * CLEAR, RAST_CLEAR_WORDS words: fills the scissor rectangle (within the framebuffer).
 *   1      colour 0x00RRGGBB
 *   2      depth (23:0)
 *   3      what: bit 0 colour, bit 1 depth
 */
#define RAST_CLEAR_COLOR_BIT 1u
#define RAST_CLEAR_DEPTH_BIT 2u
#define RAST_CLEAR_WORDS     4

/*
 * FENCE, RAST_FENCE_WORDS words: word 1 is a value. When the device's modelled time reaches
 * this command, the FENCE register takes the value and IRQ_STATUS.FENCE is set.
 */
#define RAST_FENCE_WORDS 2

#endif /* HAL_RAST_CMD_H */
