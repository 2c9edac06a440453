/*
 * host-tools/tristream/devmodel.c - the frame rendered by the firmware's code on the host
 * (see devmodel.h).
 */
#include "host-tools/tristream/devmodel.h"

#include <errno.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#include "firmware/app/frame.h"
#include "firmware/app/scene.h"
#include "firmware/link/crc32c.h"
#include "hal/dma.h"
#include "firmware/app/readback.h"
#include "host-tools/tristream/rlerx.h"
#include "host-tools/tristream/tool.h"

/* Pixels around a triangle's bounding box that its drawing is searched for changes in (the
 * split methods' pieces stay inside the triangle; the final full comparison catches any
 * pixel outside the margin, and the prune then gives up). */
#define OWNER_MARGIN 2

/* Probes the model, applies F's state and begins the frame. Returns 0 or an EXIT_* code. */
static int
start(const struct stream *f, struct scene *sc, uint8_t *bpp, uint8_t *format)
{
    uint32_t id, version;
    uint16_t max_w, max_h;
    size_t i;
    int rc;

    /* Each frame_init takes its buffers from the DMA pool anew; the tool renders a few frames
     * (the prune's passes, then the frame), and nothing else of the tool uses the pool. */
    dma_reset();
    rc = frame_init(&id, &version);
    if (rc) {
        return tool_error(EXIT_DEVICE, "model: the rasterizer model did not probe: %s",
                          strerror(-rc));
    }
    frame_limits(&max_w, &max_h, bpp, format);
    scene_init(sc);
    for (i = 0; i < (size_t)f->nitems; i++) {
        rc = scene_apply(sc, &f->item[i], max_w, max_h);
        if (rc) {
            return tool_error(EXIT_DEVICE,
                              "model: scene state item %u refused (error %d; the model's "
                              "framebuffer is at most %ux%u)",
                              f->item[i].type, rc, max_w, max_h);
        }
    }
    rc = frame_begin(sc, f->begin_flags);
    if (rc) {
        return tool_error(EXIT_DEVICE, "model: frame_begin failed: %s", strerror(-rc));
    }
    return 0;
}

static int
draw(const struct scene *sc, const struct stream *f, size_t i)
{
    int rc = frame_draw(sc, &f->tri[i]);

    if (rc) {
        return tool_error(EXIT_DEVICE, "model: triangle %zu rejected (error %d)", i, rc);
    }
    return 0;
}

int
devmodel_render(const struct stream *f, struct session_result *r)
{
    struct scene sc;
    uint8_t bpp, format;
    const uint8_t *fb;
    size_t i, len;
    int rc;

    memset(r, 0, sizeof(*r));
    rc = start(f, &sc, &bpp, &format);
    for (i = 0; rc == 0 && i < f->ntri; i++) {
        rc = draw(&sc, f, i);
    }
    if (rc) {
        return rc;
    }
    rc = frame_end(&r->fr);
    if (rc) {
        return tool_error(EXIT_DEVICE, "model: frame_end failed: %s", strerror(-rc));
    }
    /* What firmware/app/app.c adds to frame_end's figures for FRAME_RESULT. */
    r->fr.frame_id = 1;
    r->fr.status = MSG_FR_OK;
    r->fr.tri_count = (uint32_t)f->ntri;
    r->fr.stream_crc = f->stream_crc;
    fb = frame_fb(&len);
    r->fb = tool_calloc(len, 1);
    memcpy(r->fb, fb, len);
    r->fb_len = len;
    r->fb_w = sc.width;
    r->fb_h = sc.height;
    r->fb_bpp = bpp;
    r->fb_format = format;
    if (crc32c(r->fb, r->fb_len) != r->fr.fb_crc) {
        return tool_error(EXIT_MISMATCH, "model: frame_end's CRC does not match the framebuffer");
    }
    r->fb_crc_checked = 1;
    return 0;
}

int
devmodel_readback(struct session_result *r)
{
    struct readback rb;
    struct msg_rle_req q = {r->fr.frame_id, 0};
    struct rle_rx x;
    uint8_t p[LINK_MAX_PAYLOAD], type = 0, *copy;
    uint32_t detail = 0;
    int n, got = 0;

    if (r->fb_bpp != 4) {
        return 0; /* READBACK_RLE codes 4-byte pixels: a device would send READBACK_DATA */
    }
    readback_rle_init(&rb);
    readback_rle_frame_begin(&rb, (uint16_t)r->fb_w, (uint16_t)r->fb_h);
    readback_rle_frame_end(&rb, r->fr.frame_id, (uint16_t)r->fb_w, (uint16_t)r->fb_h);
    if (readback_rle_request(&rb, &q, &detail) != 0) {
        return tool_error(EXIT_INTERNAL, "model: the readback refused its own frame");
    }
    copy = tool_calloc(r->fb_len, 1);
    rle_rx_start(&x, copy, (uint16_t)r->fb_w, (uint16_t)r->fb_h, r->fr.frame_id, 0);
    while (got == 0 && (n = readback_rle_next(&rb, MSG_RLE_CHUNK, p, &type)) > 0) {
        struct link_msg m = {type, 0, (uint16_t)n, p};

        got = rle_rx_msg(&x, &m);
    }
    if (got != 1 || memcmp(copy, r->fb, r->fb_len) != 0) {
        free(copy);
        return tool_error(EXIT_MISMATCH, "model: the READBACK_RLE answer does not give back the "
                          "framebuffer (%s)", got < 0 ? x.err : "it differs");
    }
    free(copy);
    r->readback_bytes = rle_rx_bytes(&x);
    r->readback_rle = 1;
    return 0;
}

/* The pixel box [x0, x1) x [y0, y1) around triangle T, clipped to w x h. */
static void
tri_box(const struct msg_tri *t, int w, int h, int box[4])
{
    int lo[2] = {INT32_MAX, INT32_MAX}, hi[2] = {INT32_MIN, INT32_MIN}, k, a;

    for (k = 0; k < 3; k++) {
        int c[2] = {t->v[k].x, t->v[k].y};

        for (a = 0; a < 2; a++) {
            lo[a] = c[a] < lo[a] ? c[a] : lo[a];
            hi[a] = c[a] > hi[a] ? c[a] : hi[a];
        }
    }
    /* Q12.4 to whole pixels (floor and ceil, negative values included), widened. */
    box[0] = (lo[0] >> 4) - OWNER_MARGIN;
    box[1] = (lo[1] >> 4) - OWNER_MARGIN;
    box[2] = ((hi[0] + 15) >> 4) + OWNER_MARGIN;
    box[3] = ((hi[1] + 15) >> 4) + OWNER_MARGIN;
    box[0] = box[0] < 0 ? 0 : box[0];
    box[1] = box[1] < 0 ? 0 : box[1];
    box[2] = box[2] > w ? w : box[2];
    box[3] = box[3] > h ? h : box[3];
}

/* Draws F one triangle at a time; owner[p]: the last triangle that changed pixel p's colour or
 * depth (-1: none). *crc: the whole frame's framebuffer CRC. Returns 0 or an EXIT_* code. */
static int
owners(const struct stream *f, int32_t *owner, uint32_t *crc)
{
    struct msg_frame_result res;
    struct scene sc;
    uint8_t bpp, format;
    uint32_t *cfb = NULL, *czb = NULL;
    const uint32_t *fb, *zb;
    size_t i, len, npx = (size_t)f->width * f->height, p;
    int rc, x, y, box[4];

    memset(&res, 0, sizeof(res));
    rc = start(f, &sc, &bpp, &format);
    if (rc == 0 && bpp != 4) {
        rc = tool_error(EXIT_INTERNAL, "model: %u bytes per pixel, the owner pass needs 4", bpp);
    }
    if (rc == 0 && frame_sync() != 0) {
        rc = tool_error(EXIT_DEVICE, "model: the rasterizer did not finish the clear");
    }
    if (rc) {
        return rc;
    }
    fb = (const uint32_t *)(const void *)frame_fb(&len);
    zb = frame_zb();
    cfb = tool_calloc(npx, sizeof(*cfb));
    czb = tool_calloc(npx, sizeof(*czb));
    memcpy(cfb, fb, npx * sizeof(*cfb));
    memcpy(czb, zb, npx * sizeof(*czb));
    for (p = 0; p < npx; p++) {
        owner[p] = -1;
    }
    for (i = 0; rc == 0 && i < f->ntri; i++) {
        rc = draw(&sc, f, i);
        if (rc == 0 && frame_sync() != 0) {
            rc = tool_error(EXIT_DEVICE, "model: the rasterizer stopped at triangle %zu", i);
        }
        tri_box(&f->tri[i], f->width, f->height, box);
        for (y = box[1]; rc == 0 && y < box[3]; y++) {
            for (x = box[0]; x < box[2]; x++) {
                p = (size_t)y * f->width + x;
                if (fb[p] != cfb[p] || zb[p] != czb[p]) {
                    owner[p] = (int32_t)i;
                    cfb[p] = fb[p];
                    czb[p] = zb[p];
                }
            }
        }
    }
    if (rc == 0 && (memcmp(cfb, fb, npx * 4) != 0 || memcmp(czb, zb, npx * 4) != 0)) {
        rc = tool_error(EXIT_INTERNAL, "model: a triangle wrote pixels more than %d px outside "
                        "its bounding box", OWNER_MARGIN);
    }
    free(cfb);
    free(czb);
    if (rc == 0 && frame_end(&res) != 0) {
        rc = tool_error(EXIT_DEVICE, "model: frame_end failed");
    }
    *crc = res.fb_crc;
    return rc;
}

int
devmodel_prune(const struct stream *f, struct stream *kept, uint32_t *crc)
{
    size_t npx = (size_t)f->width * f->height, p;
    int32_t *owner = tool_calloc(npx ? npx : 1, sizeof(*owner));
    uint8_t *keep = tool_calloc(f->ntri ? f->ntri : 1, 1);
    struct session_result r;
    int rc;

    memset(kept, 0, sizeof(*kept));
    rc = owners(f, owner, crc);
    for (p = 0; rc == 0 && p < npx; p++) {
        if (owner[p] >= 0) {
            keep[owner[p]] = 1;
        }
    }
    if (rc == 0) {
        stream_subset(f, keep, kept);
        rc = devmodel_render(kept, &r);
        free(r.fb);
    }
    if (rc == 0 && r.fr.fb_crc != *crc) {
        rc = tool_error(EXIT_INTERNAL, "model: the %zu triangles that own a pixel render to fb "
                        "crc %08lx, the whole frame to %08lx", kept->ntri,
                        (unsigned long)r.fr.fb_crc, (unsigned long)*crc);
    }
    if (rc) {
        stream_free(kept);
    }
    free(keep);
    free(owner);
    return rc;
}
