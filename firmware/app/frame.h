/*
 * firmware/app/frame.h - render one frame: begin (clear), draw triangles, end (fence,
 * framebuffer CRC, statistics). No link inside: the firmware's command handler
 * (firmware/app/app.c, which also keeps the frame id, triangle count and stream CRC) and the
 * host tool's `render --model` path (HAL_MMIO_MODEL, rasterizer model behind the mmio seam)
 * call the same functions.
 *
 * frame.c draws each triangle through the shading engineer's firmware/shade (one
 * shade_triangle call per triangle), which uses firmware/setup and the hal/rast driver to put
 * commands into the rasterizer ring. Every wait is bounded. Integer only.
 */
#ifndef FIRMWARE_APP_FRAME_H
#define FIRMWARE_APP_FRAME_H

#include <stddef.h>
#include <stdint.h>

#include "firmware/app/scene.h"
#include "firmware/link/msg.h"

/* Probe the rasterizer (ID/VERSION) and set up the static framebuffer, z buffer and ring.
 * Returns 0 or a negative errno (-ENODEV: wrong ID, -EPROTO: unsupported VERSION major);
 * *id / *version get what was read (reported in HELLO_ACK). */
int frame_init(uint32_t *id, uint32_t *version);

/* The framebuffer capacity: max width and height, bytes per pixel, format (hal/rast FB_FORMAT
 * value). */
void frame_limits(uint16_t *max_w, uint16_t *max_h, uint8_t *bpp, uint8_t *format);

/* Start a frame with the scene's viewport, clearing colour and/or depth per flags
 * (MSG_BEGIN_*; MSG_BEGIN_NO_FB_CRC: frame_end leaves fb_crc 0). Returns 0 or a negative errno
 * (the rasterizer could not be programmed). */
int frame_begin(const struct scene *s, uint8_t flags);

/* Draw one triangle with the scene's method, light and material. Returns 0 (drawn or culled)
 * or a positive LINK_E_* reject code: LINK_E_BAD_MATERIAL (index >= MSG_MAX_MATERIALS),
 * LINK_E_BAD_COORD (outside the guard band), LINK_E_BAD_STATE (the shading kernels refused
 * the scene's light/material), LINK_E_BUSY (the rasterizer stayed full or failed). */
int frame_draw(const struct scene *s, const struct msg_tri *t);

/* Finish the frame: wait (bounded) for the rasterizer's fence, read its PERF counters and
 * status, compute the framebuffer CRC-32C unless frame_begin had MSG_BEGIN_NO_FB_CRC (then
 * fb_crc is 0). Fills fb_crc, cpu_instr (instructions retired inside frame_begin, frame_draw
 * and frame_end: the rendering, and the CRC when computed), link_instr (inside the
 * frame_link brackets), rast_cycles, rast_pixels, rast_status, fb_w,
 * fb_h, tris_drawn; leaves the other fields alone. Returns 0, -ETIMEDOUT or -EIO. */
int frame_end(struct msg_frame_result *res);

/* Bracket link work, counted in FRAME_RESULT.link_instr (nesting not supported). */
void frame_link_enter(void);
void frame_link_exit(void);

#ifdef HAL_MMIO_MODEL
/* Host builds only (the target image does not carry them). Ring the doorbell and wait
 * (bounded) until the rasterizer has executed every command queued
 * so far. A frame does not need it (frame_end waits); the host tool's ownership pass
 * (host-tools/tristream/devmodel.c) calls it after each triangle to see that triangle's
 * pixels. Returns 0, -ENODEV (no frame_init), -ETIMEDOUT or -EIO. */
int frame_sync(void);

/* The z buffer of the current viewport: width * height words, rows top to bottom. */
const uint32_t *frame_zb(void);
#endif

/* What the current frame can have written (READBACK_RLE, firmware/app/readback.c): the
 * rectangle [x0, x1) x [y0, y1) holding every pixel a triangle of the frame may have touched
 * (their bounding boxes, clipped to the framebuffer; empty: x0 >= x1), and whether the frame
 * began by clearing the colour, to fill (the pixel as stored: 0x00RRGGBB), so that every pixel
 * outside the rectangle is fill. Valid from frame_begin to the next frame_begin. */
struct frame_region {
    uint16_t x0, y0, x1, y1;
    uint8_t cleared;
    uint32_t fill;
};
const struct frame_region *frame_region(void);

/* The framebuffer bytes (rows top to bottom, width * bpp bytes each, no padding) of the
 * current viewport; *len = width * height * bpp. */
const uint8_t *frame_fb(size_t *len);

#endif /* FIRMWARE_APP_FRAME_H */
