/*
 * host-tools/tristream/rlerx.c - the host's end of READBACK_RLE (see rlerx.h).
 */
#include "host-tools/tristream/rlerx.h"

#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "firmware/link/crc32c.h"

static int refuse(struct rle_rx *x, const char *fmt, ...) __attribute__((format(printf, 2, 3)));

static int
refuse(struct rle_rx *x, const char *fmt, ...)
{
    va_list ap;

    va_start(ap, fmt);
    vsnprintf(x->err, sizeof(x->err), fmt, ap);
    va_end(ap);
    return -1;
}

void
rle_rx_start(struct rle_rx *x, uint8_t *fb, uint16_t fb_w, uint16_t fb_h, uint32_t frame_id,
             uint32_t base_id)
{
    memset(x, 0, sizeof(*x));
    x->fb = fb;
    x->fb_w = fb_w;
    x->fb_h = fb_h;
    x->frame_id = frame_id;
    x->base_id = base_id;
    x->code_crc = CRC32C_INIT;
}

static int
on_region(struct rle_rx *x, const struct link_msg *m)
{
    struct msg_rle_region *g = &x->reg;
    struct rle_rect r;

    if (x->have_region || msg_rle_region_get(m->payload, m->len, g) != 0) {
        return refuse(x, x->have_region ? "a second READBACK_REGION in one answer"
                                        : "a malformed READBACK_REGION (%u bytes)", m->len);
    }
    if (g->frame_id != x->frame_id) {
        return refuse(x, "READBACK_REGION for frame %lu, frame %lu was asked",
                      (unsigned long)g->frame_id, (unsigned long)x->frame_id);
    }
    if (g->fb_w != x->fb_w || g->fb_h != x->fb_h) {
        return refuse(x, "READBACK_REGION of a %ux%u framebuffer, the frame was %ux%u", g->fb_w,
                      g->fb_h, x->fb_w, x->fb_h);
    }
    if (g->base_id != 0 && g->base_id != x->base_id) {
        return refuse(x, "READBACK_REGION relative to frame %lu, which this host does not hold "
                      "(it holds %lu)", (unsigned long)g->base_id, (unsigned long)x->base_id);
    }
    if ((uint32_t)g->x0 + g->w > g->fb_w || (uint32_t)g->y0 + g->h > g->fb_h) {
        return refuse(x, "READBACK_REGION rectangle %ux%u at (%u, %u) overruns the %ux%u "
                      "framebuffer", g->w, g->h, g->x0, g->y0, g->fb_w, g->fb_h);
    }
    if (g->base_id == 0) {
        for (size_t i = 0; i < (size_t)x->fb_w * x->fb_h; i++) {
            wire_put32(x->fb + 4 * i, g->fill);
        }
    }
    r = (struct rle_rect){g->x0, g->y0, g->h ? g->w : 0u, g->h, g->fb_w};
    rle_dec_init(&x->dec, &r);
    x->have_region = 1;
    return 0;
}

int
rle_rx_msg(struct rle_rx *x, const struct link_msg *m)
{
    if (m->type == LINK_T_READBACK_REGION) {
        return on_region(x, m);
    }
    if (m->type == LINK_T_READBACK_RLE_DATA) {
        struct msg_rle_data d;

        if (!x->have_region) {
            return refuse(x, "READBACK_RLE_DATA before its READBACK_REGION");
        }
        if (msg_rle_data_get(m->payload, m->len, &d) != 0) {
            return refuse(x, "a malformed READBACK_RLE_DATA (%u bytes)", m->len);
        }
        if (d.offset != x->code_len) {
            return refuse(x, "READBACK_RLE_DATA at code offset %lu, %lu bytes were received",
                          (unsigned long)d.offset, (unsigned long)x->code_len);
        }
        if (rle_dec_feed(&x->dec, x->fb, d.data, d.n) != 0) {
            return refuse(x, "READBACK_RLE_DATA at code offset %lu does not decode inside the "
                          "%ux%u rectangle (an op cut short, or pixels past its end)",
                          (unsigned long)d.offset, x->reg.w, x->reg.h);
        }
        x->code_crc = crc32c_update(x->code_crc, d.data, d.n);
        x->code_len += d.n;
        return 0;
    }
    if (m->type == LINK_T_READBACK_RLE_END) {
        struct msg_rle_end e;

        if (!x->have_region || msg_rle_end_get(m->payload, m->len, &e) != 0) {
            return refuse(x, x->have_region ? "a malformed READBACK_RLE_END (%u bytes)"
                                            : "READBACK_RLE_END before its READBACK_REGION",
                          m->len);
        }
        if (e.frame_id != x->frame_id || e.code_len != x->code_len ||
            e.code_crc != (x->code_crc ^ CRC32C_XOROUT)) {
            return refuse(x, "READBACK_RLE_END for frame %lu says %lu code bytes with CRC %08lx; "
                          "%lu arrived with CRC %08lx", (unsigned long)e.frame_id,
                          (unsigned long)e.code_len, (unsigned long)e.code_crc,
                          (unsigned long)x->code_len,
                          (unsigned long)(x->code_crc ^ CRC32C_XOROUT));
        }
        if (!rle_done(&x->dec)) {
            return refuse(x, "the readback's code ended before the rectangle's last pixel");
        }
        x->done = 1;
        return 1;
    }
    return 2;
}

void
rle_rx_progress(const struct rle_rx *x, size_t *done, size_t *total)
{
    *total = x->have_region ? (size_t)x->dec.r.w * x->dec.r.h : 0;
    *done = x->have_region ? (size_t)x->dec.y * x->dec.r.w + x->dec.x : 0;
}

size_t
rle_rx_bytes(const struct rle_rx *x)
{
    return (x->have_region ? MSG_READBACK_REGION_SIZE : 0u) + x->code_len +
           (x->done ? MSG_READBACK_RLE_END_SIZE : 0u);
}
