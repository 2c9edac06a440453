/*
 * firmware/app/readback.h - READBACK_RLE on the device (TRILINK v1.1, MSG_FEAT_READBACK_RLE;
 * firmware/link/msg_rle.h): which frame's picture the framebuffer holds and what that frame
 * was drawn on, the answer to READBACK_RLE_REQ (the frame's region: the rectangle its triangles
 * can have touched, coded with firmware/link/rle.h, plus its fill or its base), and the
 * streaming of that answer as the link's send window allows. No I/O: the command handler
 * (firmware/app/app.c) calls it.
 *
 * The picture's identity: BEGIN_FRAME makes it unknown (the frame draws over it, and may be
 * abandoned half drawn); the frame's END_FRAME makes it that frame's. A frame drawn without a
 * colour clear is a change on top of the picture it began on, its base: the device names that
 * base only when the host's request holds the same one, else it sends the whole framebuffer.
 * A cleared frame needs no base (outside its rectangle every pixel is the clear colour).
 */
#ifndef FIRMWARE_APP_READBACK_H
#define FIRMWARE_APP_READBACK_H

#include <stdint.h>

#include "firmware/link/link.h"
#include "firmware/link/msg_rle.h"
#include "firmware/link/rle.h"

struct readback {
    uint32_t fb_id;       /* the frame whose finished picture the framebuffer holds, 0 none */
    uint16_t fb_w, fb_h;  /* its size */
    uint32_t frame_base;  /* the picture the last frame was begun on (0: unknown or resized) */
    uint8_t phase;        /* what goes out next: 0 nothing, REGION, DATA, END */
    struct msg_rle_region reg;
    struct rle_state enc;
    uint32_t code_len, code_crc; /* code sent so far, CRC-32C state over it */
};

void readback_rle_init(struct readback *r);

/* A frame of w x h begins: the framebuffer's picture is about to change. Stops a readback. */
void readback_rle_frame_begin(struct readback *r, uint16_t w, uint16_t h);

/* Frame frame_id finished drawing on a w x h framebuffer: the picture is its own. */
void readback_rle_frame_end(struct readback *r, uint32_t frame_id, uint16_t w, uint16_t h);

/* READBACK_RLE_REQ: starts the answer and returns 0, or returns LINK_E_NO_SUCH_FRAME (the
 * framebuffer does not hold q->frame_id's picture) with *detail = the frame it holds. */
int readback_rle_request(struct readback *r, const struct msg_rle_req *q, uint32_t *detail);

/* 1 while an answer is being sent (the handler keeps later messages waiting: the next frame
 * must not draw over the picture being read). */
int readback_rle_active(const struct readback *r);

/* Stops an answer (a new session: the host asks again for what it still needs). */
void readback_rle_stop(struct readback *r);

/* The answer's next message into p (LINK_MAX_PAYLOAD bytes): its payload length, *type set;
 * 0 when the answer is complete. chunk bounds a code chunk's size (RLE_FILL_MIN ..
 * MSG_RLE_CHUNK; the link's error-rate hint on the device). */
int readback_rle_next(struct readback *r, uint32_t chunk, uint8_t *p, uint8_t *type);

/* Queues the answer's next messages (readback_rle_next) while l has send space. */
void readback_rle_pump(struct readback *r, struct link *l, uint32_t chunk);

#endif /* FIRMWARE_APP_READBACK_H */
