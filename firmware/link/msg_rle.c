/*
 * firmware/link/msg_rle.c - READBACK_RLE payload codecs (see msg_rle.h). Fixed layouts are
 * read at their exact size; a longer payload (a later minor version's) is accepted and its
 * known prefix read, as FRAME_RESULT's is.
 */
#include "firmware/link/msg_rle.h"

#include <errno.h>

static int
need(size_t cap, size_t n)
{
    return (cap < n || n > LINK_MAX_PAYLOAD) ? -EMSGSIZE : (int)n;
}

int
msg_rle_req_put(uint8_t *p, size_t cap, const struct msg_rle_req *m)
{
    int n = need(cap, MSG_READBACK_RLE_REQ_SIZE);

    if (n > 0) {
        wire_put32(p + MSG_READBACK_RLE_REQ_FRAME_ID, m->frame_id);
        wire_put32(p + MSG_READBACK_RLE_REQ_BASE_ID, m->base_id);
    }
    return n;
}

int
msg_rle_req_get(const uint8_t *p, size_t len, struct msg_rle_req *m)
{
    if (len < MSG_READBACK_RLE_REQ_SIZE) {
        return -EBADMSG;
    }
    m->frame_id = wire_get32(p + MSG_READBACK_RLE_REQ_FRAME_ID);
    m->base_id = wire_get32(p + MSG_READBACK_RLE_REQ_BASE_ID);
    return 0;
}

int
msg_rle_region_put(uint8_t *p, size_t cap, const struct msg_rle_region *m)
{
    int n = need(cap, MSG_READBACK_REGION_SIZE);

    if (n > 0) {
        wire_put32(p + MSG_READBACK_REGION_FRAME_ID, m->frame_id);
        wire_put32(p + MSG_READBACK_REGION_BASE_ID, m->base_id);
        wire_put32(p + MSG_READBACK_REGION_FILL, m->fill);
        wire_put16(p + MSG_READBACK_REGION_X0, m->x0);
        wire_put16(p + MSG_READBACK_REGION_Y0, m->y0);
        wire_put16(p + MSG_READBACK_REGION_W, m->w);
        wire_put16(p + MSG_READBACK_REGION_H, m->h);
        wire_put16(p + MSG_READBACK_REGION_FB_W, m->fb_w);
        wire_put16(p + MSG_READBACK_REGION_FB_H, m->fb_h);
    }
    return n;
}

int
msg_rle_region_get(const uint8_t *p, size_t len, struct msg_rle_region *m)
{
    if (len < MSG_READBACK_REGION_SIZE) {
        return -EBADMSG;
    }
    m->frame_id = wire_get32(p + MSG_READBACK_REGION_FRAME_ID);
    m->base_id = wire_get32(p + MSG_READBACK_REGION_BASE_ID);
    m->fill = wire_get32(p + MSG_READBACK_REGION_FILL);
    m->x0 = wire_get16(p + MSG_READBACK_REGION_X0);
    m->y0 = wire_get16(p + MSG_READBACK_REGION_Y0);
    m->w = wire_get16(p + MSG_READBACK_REGION_W);
    m->h = wire_get16(p + MSG_READBACK_REGION_H);
    m->fb_w = wire_get16(p + MSG_READBACK_REGION_FB_W);
    m->fb_h = wire_get16(p + MSG_READBACK_REGION_FB_H);
    return 0;
}

int
msg_rle_data_put(uint8_t *p, size_t cap, uint32_t offset, size_t n)
{
    int len = need(cap, MSG_RLE_HDR + n);

    if (len > 0) {
        wire_put32(p + MSG_READBACK_RLE_HDR_OFFSET, offset);
    }
    return len;
}

int
msg_rle_data_get(const uint8_t *p, size_t len, struct msg_rle_data *m)
{
    if (len < MSG_RLE_HDR || len > LINK_MAX_PAYLOAD) {
        return -EBADMSG;
    }
    m->offset = wire_get32(p + MSG_READBACK_RLE_HDR_OFFSET);
    m->n = (uint16_t)(len - MSG_RLE_HDR);
    m->data = p + MSG_RLE_HDR;
    return 0;
}

int
msg_rle_end_put(uint8_t *p, size_t cap, const struct msg_rle_end *m)
{
    int n = need(cap, MSG_READBACK_RLE_END_SIZE);

    if (n > 0) {
        wire_put32(p + MSG_READBACK_RLE_END_FRAME_ID, m->frame_id);
        wire_put32(p + MSG_READBACK_RLE_END_CODE_LEN, m->code_len);
        wire_put32(p + MSG_READBACK_RLE_END_CODE_CRC, m->code_crc);
    }
    return n;
}

int
msg_rle_end_get(const uint8_t *p, size_t len, struct msg_rle_end *m)
{
    if (len < MSG_READBACK_RLE_END_SIZE) {
        return -EBADMSG;
    }
    m->frame_id = wire_get32(p + MSG_READBACK_RLE_END_FRAME_ID);
    m->code_len = wire_get32(p + MSG_READBACK_RLE_END_CODE_LEN);
    m->code_crc = wire_get32(p + MSG_READBACK_RLE_END_CODE_CRC);
    return 0;
}
