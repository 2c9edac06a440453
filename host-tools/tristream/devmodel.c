/*
 * host-tools/tristream/devmodel.c - the frame rendered by the firmware's code on the host
 * (see devmodel.h).
 */
#include "host-tools/tristream/devmodel.h"

#include <errno.h>
#include <string.h>

#include "firmware/app/frame.h"
#include "firmware/app/scene.h"
#include "firmware/link/crc32c.h"
#include "host-tools/tristream/tool.h"

int
devmodel_render(const struct stream *f, struct session_result *r)
{
    struct scene sc;
    uint32_t id, version;
    uint16_t max_w, max_h;
    uint8_t bpp, format;
    const uint8_t *fb;
    size_t i, len;
    int rc;

    memset(r, 0, sizeof(*r));
    rc = frame_init(&id, &version);
    if (rc) {
        return tool_error(EXIT_DEVICE, "model: the rasterizer model did not probe: %s",
                          strerror(-rc));
    }
    frame_limits(&max_w, &max_h, &bpp, &format);
    scene_init(&sc);
    for (i = 0; i < (size_t)f->nitems; i++) {
        rc = scene_apply(&sc, &f->item[i], max_w, max_h);
        if (rc) {
            return tool_error(EXIT_DEVICE,
                              "model: scene state item %u refused (error %d; the model's "
                              "framebuffer is at most %ux%u)",
                              f->item[i].type, rc, max_w, max_h);
        }
    }
    rc = frame_begin(&sc, f->begin_flags);
    if (rc) {
        return tool_error(EXIT_DEVICE, "model: frame_begin failed: %s", strerror(-rc));
    }
    for (i = 0; i < f->ntri; i++) {
        rc = frame_draw(&sc, &f->tri[i]);
        if (rc) {
            return tool_error(EXIT_DEVICE, "model: triangle %zu rejected (error %d)", i, rc);
        }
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
    return 0;
}
