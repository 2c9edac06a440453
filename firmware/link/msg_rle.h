/*
 * firmware/link/msg_rle.h - the TRILINK v1.1 READBACK_RLE payloads (devices with
 * MSG_FEAT_READBACK_RLE): the request, the region, the code chunks and the end, in host form,
 * with their encoders and bounds-checked decoders (the contract of msg.h: encoders return the
 * length or -EMSGSIZE, decoders 0 or -EBADMSG and never read past len). Layouts are in
 * firmware/link/msg_layout.def; the exchange is firmware/link/PROTOCOL.md section 7 and the
 * pixel code firmware/link/rle.h.
 *
 *   host: READBACK_RLE_REQ(frame, base)
 *   device: READBACK_REGION(frame, base or 0, fill, rectangle), READBACK_RLE_DATA x n (the
 *           rectangle's code, whole ops), READBACK_RLE_END(frame, code length, code CRC-32C)
 *
 * Every answer is absolute or names its base: base 0 means "outside the rectangle every pixel
 * is fill" (a frame that cleared its colour, or a rectangle of the whole framebuffer); a
 * non-zero base is the request's own, which the device grants only when the frame was drawn
 * on exactly that frame's picture. So a repeated or replayed request always gives a result
 * that is right on what the host said it holds.
 */
#ifndef FIRMWARE_LINK_MSG_RLE_H
#define FIRMWARE_LINK_MSG_RLE_H

#include <stddef.h>
#include <stdint.h>

#include "firmware/link/msg.h"

struct msg_rle_req {
    uint32_t frame_id;
    uint32_t base_id; /* 0: the host holds no earlier frame */
};

struct msg_rle_region {
    uint32_t frame_id;
    uint32_t base_id;
    uint32_t fill;
    uint16_t x0, y0, w, h;
    uint16_t fb_w, fb_h;
};

/* READBACK_RLE_DATA: header (layout READBACK_RLE_HDR), then up to MSG_RLE_CHUNK code bytes. */
#define MSG_RLE_HDR   MSG_READBACK_RLE_HDR_SIZE
#define MSG_RLE_CHUNK (LINK_MAX_PAYLOAD - MSG_RLE_HDR) /* 234 */
struct msg_rle_data {
    uint32_t offset;
    uint16_t n;
    const uint8_t *data; /* decode: points into the payload */
};

struct msg_rle_end {
    uint32_t frame_id;
    uint32_t code_len;
    uint32_t code_crc;
};

int msg_rle_req_put(uint8_t *p, size_t cap, const struct msg_rle_req *m);
int msg_rle_region_put(uint8_t *p, size_t cap, const struct msg_rle_region *m);
/* Writes the header for a chunk at code offset `offset`; the n code bytes go at p + MSG_RLE_HDR.
 * Returns MSG_RLE_HDR + n or -EMSGSIZE. */
int msg_rle_data_put(uint8_t *p, size_t cap, uint32_t offset, size_t n);
int msg_rle_end_put(uint8_t *p, size_t cap, const struct msg_rle_end *m);

int msg_rle_req_get(const uint8_t *p, size_t len, struct msg_rle_req *m);
int msg_rle_region_get(const uint8_t *p, size_t len, struct msg_rle_region *m);
int msg_rle_data_get(const uint8_t *p, size_t len, struct msg_rle_data *m);
int msg_rle_end_get(const uint8_t *p, size_t len, struct msg_rle_end *m);

#endif /* FIRMWARE_LINK_MSG_RLE_H */
