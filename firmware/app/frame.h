/*
 * firmware/app/frame.h - render one frame: begin (clear), draw triangles, end (fence, CRC,
 * statistics). No link inside: the firmware's command handler (firmware/app/app.c) and the
 * host tool's `render --model` path (HAL_MMIO_MODEL, rasterizer model behind the mmio seam)
 * call the same functions.
 *
 * Each triangle goes through the shading engineer's firmware/shade (one call per triangle),
 * which uses firmware/setup and the hal/rast driver to put commands in the rasterizer ring.
 * Every wait is bounded. Integer only.
 */
#ifndef FIRMWARE_APP_FRAME_H
#define FIRMWARE_APP_FRAME_H

#include <stddef.h>
#include <stdint.h>

#include "firmware/app/scene.h"
#include "firmware/link/msg.h"

/* Budget for the end-of-frame fence wait, in retired instructions of polling. */
#define FRAME_FENCE_TIMEOUT 200000000u

/* Probe the rasterizer (ID/VERSION), allocate nothing (static framebuffer), return 0 or a
 * negative errno (-ENODEV: wrong ID, -EPROTO: unsupported VERSION major). *id/*version get
 * what was read (for HELLO_ACK). max_w/max_h: the framebuffer capacity in pixels. */
int frame_init(uint32_t *id, uint32_t *version);
void frame_limits(uint16_t *max_w, uint16_t *max_h, uint8_t *bpp, uint8_t *format);

/* Start frame frame_id with the scene's viewport, clearing colour and/or depth per flags
 * (MSG_BEGIN_*). Starting a frame again (same id, replay after a reset) restarts it. */
int frame_begin(const struct scene *s, uint32_t frame_id, uint8_t flags);

/* Draw one triangle of the current frame. Adds it to the stream count and stream CRC (over
 * rec[0..rec_len), the wire bytes of the record) even when it is rejected, so END_FRAME's
 * digest checks what arrived. Returns 0, or a positive LINK_E_* reject code (bad material,
 * coordinates outside the guard band, too many triangles, no frame open). */
int frame_draw(const struct scene *s, const struct msg_tri *t, const uint8_t *rec,
               size_t rec_len);

/* Finish the frame: wait (bounded) for the rasterizer's fence, read its PERF counters and
 * status, compute the framebuffer CRC-32C; fill res (everything but frame_id checks, which
 * the caller compares with END_FRAME). Returns 0 or a negative errno (-ETIMEDOUT, -EIO). */
int frame_end(struct msg_frame_result *res);

/* Instructions spent in link work during the frame (the caller brackets its link calls with
 * frame_link_enter/exit so that FRAME_RESULT.cpu_instr excludes them). */
void frame_link_enter(void);
void frame_link_exit(void);

/* The framebuffer bytes (rows top to bottom, width * bpp bytes each), for READBACK and the
 * host's PNG writer; *len = width * height * bpp of the current viewport. */
const uint8_t *frame_fb(size_t *len);

/* Current frame id, tri count and running stream CRC (for END_FRAME checks). */
uint32_t frame_current_id(void);
uint32_t frame_tri_count(void);
uint32_t frame_stream_crc(void);
int frame_is_open(void);

#endif /* FIRMWARE_APP_FRAME_H */
