/*
 * firmware/app/readback.c - READBACK_RLE on the device (see readback.h).
 */
#include "firmware/app/readback.h"

#include <string.h>

#include "firmware/app/frame.h"
#include "firmware/link/crc32c.h"

enum { PH_IDLE, PH_REGION, PH_DATA, PH_END };

void
readback_rle_init(struct readback *r)
{
    memset(r, 0, sizeof(*r));
}

void
readback_rle_frame_begin(struct readback *r, uint16_t w, uint16_t h)
{
    r->frame_base = (r->fb_w == w && r->fb_h == h) ? r->fb_id : 0u;
    r->fb_id = 0;
    r->phase = PH_IDLE;
}

void
readback_rle_frame_end(struct readback *r, uint32_t frame_id, uint16_t w, uint16_t h)
{
    r->fb_id = frame_id;
    r->fb_w = w;
    r->fb_h = h;
}

int
readback_rle_request(struct readback *r, const struct msg_rle_req *q, uint32_t *detail)
{
    const struct frame_region *fr = frame_region();
    struct msg_rle_region *g = &r->reg;
    struct rle_rect rect;

    if (r->fb_id == 0 || q->frame_id != r->fb_id) {
        *detail = r->fb_id;
        return LINK_E_NO_SUCH_FRAME;
    }
    memset(g, 0, sizeof(*g));
    g->frame_id = r->fb_id;
    g->fb_w = r->fb_w;
    g->fb_h = r->fb_h;
    if (fr->cleared || (q->base_id != 0 && q->base_id == r->frame_base)) {
        g->base_id = fr->cleared ? 0u : q->base_id;
        g->fill = fr->fill;
        if (fr->x0 < fr->x1 && fr->y0 < fr->y1) {
            g->x0 = fr->x0;
            g->y0 = fr->y0;
            g->w = (uint16_t)(fr->x1 - fr->x0);
            g->h = (uint16_t)(fr->y1 - fr->y0);
        }
    } else {
        g->w = r->fb_w; /* no base the host holds: the whole picture */
        g->h = r->fb_h;
    }
    rect = (struct rle_rect){g->x0, g->y0, g->w, g->h, r->fb_w};
    rle_enc_init(&r->enc, NULL, &rect);
    r->code_len = 0;
    r->code_crc = CRC32C_INIT;
    r->phase = PH_REGION;
    return 0;
}

int
readback_rle_active(const struct readback *r)
{
    return r->phase != PH_IDLE;
}

void
readback_rle_stop(struct readback *r)
{
    r->phase = PH_IDLE;
}

int
readback_rle_next(struct readback *r, uint32_t chunk, uint8_t *p, uint8_t *type)
{
    size_t len, k;
    int n;

    if (chunk > MSG_RLE_CHUNK) {
        chunk = MSG_RLE_CHUNK;
    }
    switch (r->phase) {
    case PH_REGION:
        *type = LINK_T_READBACK_REGION;
        r->phase = PH_DATA;
        return msg_rle_region_put(p, LINK_MAX_PAYLOAD, &r->reg);
    case PH_DATA:
        k = rle_enc_fill(&r->enc, frame_fb(&len), p + MSG_RLE_HDR, chunk);
        if (k > 0) {
            *type = LINK_T_READBACK_RLE_DATA;
            n = msg_rle_data_put(p, LINK_MAX_PAYLOAD, r->code_len, k);
            r->code_crc = crc32c_update(r->code_crc, p + MSG_RLE_HDR, k);
            r->code_len += (uint32_t)k;
            return n;
        }
        r->phase = PH_END; /* the rectangle is coded */
        /* fall through */
    case PH_END: {
        struct msg_rle_end e = {r->reg.frame_id, r->code_len, r->code_crc ^ CRC32C_XOROUT};

        *type = LINK_T_READBACK_RLE_END;
        r->phase = PH_IDLE;
        return msg_rle_end_put(p, LINK_MAX_PAYLOAD, &e);
    }
    default:
        return 0;
    }
}

void
readback_rle_pump(struct readback *r, struct link *l, uint32_t chunk)
{
    while (r->phase != PH_IDLE && link_send_space(l) > 0) {
        uint8_t p[LINK_MAX_PAYLOAD], type = 0;
        int n = readback_rle_next(r, chunk, p, &type);

        /* The window had room, so this cannot fail; if it does, stop: the host's readback
         * then fails its bound and asks again, nothing is half applied. */
        if (n <= 0 || link_send(l, type, p, (size_t)n) < 0) {
            r->phase = PH_IDLE;
            return;
        }
    }
}
