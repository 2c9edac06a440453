/*
 * host-tools/tristream/rlerx.h - the host's end of READBACK_RLE (TRILINK v1.1,
 * firmware/link/msg_rle.h): the answer to one READBACK_RLE_REQ applied to the host's copy of
 * the framebuffer. The REGION is checked against what was asked (frame, base, size), the code
 * chunks must follow each other exactly and decode inside the rectangle (firmware/link/rle.h),
 * and the END's length and CRC-32C must match the code received. Any other answer is refused
 * with a message saying what was wrong; the copy is then not complete (the caller asks again
 * or gives up), never silently wrong.
 */
#ifndef TRISTREAM_RLERX_H
#define TRISTREAM_RLERX_H

#include <stddef.h>
#include <stdint.h>

#include "firmware/link/link.h"
#include "firmware/link/msg_rle.h"
#include "firmware/link/rle.h"

struct rle_rx {
    uint8_t *fb;            /* the copy: fb_w x fb_h pixels of 4 bytes */
    uint16_t fb_w, fb_h;
    uint32_t frame_id, base_id; /* asked */
    int have_region, done;
    struct msg_rle_region reg;
    struct rle_state dec;
    uint32_t code_len, code_crc; /* received so far; CRC-32C state */
    char err[200];          /* why the answer was refused */
};

/* Starts reading frame_id into fb (fb_w x fb_h x 4 bytes). base_id != 0: fb holds that
 * frame's picture, which the device may send changes against. */
void rle_rx_start(struct rle_rx *x, uint8_t *fb, uint16_t fb_w, uint16_t fb_h, uint32_t frame_id,
                  uint32_t base_id);

/* The next message of the answer. Returns 0 (taken), 1 (the copy is complete), -1 (refused:
 * x->err says why) or 2 (not a READBACK_RLE message: the caller's). */
int rle_rx_msg(struct rle_rx *x, const struct link_msg *m);

/* The answer's progress: pixels decoded and the rectangle's pixels (0 before the REGION). */
void rle_rx_progress(const struct rle_rx *x, size_t *done, size_t *total);

/* Bytes of the answer's payloads so far: REGION, code, END (what READBACK_DATA's framebuffer
 * bytes are compared with). */
size_t rle_rx_bytes(const struct rle_rx *x);

#endif
