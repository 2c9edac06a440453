/*
 * tests/link/frame_sim.c - the simulated rasterizer behind firmware/app/frame.h for the
 * channel simulator: "drawing" a triangle folds it into an FNV-1a 64 hash, and the 16-byte
 * framebuffer holds that hash and the count, so the host can check, from FRAME_RESULT's
 * fb_crc alone, that exactly the triangles it sent were drawn, once each, in order.
 */
#include "firmware/app/frame.h"

#include <errno.h>
#include <string.h>

#include "firmware/link/crc32c.h"
#include "firmware/link/wire.h"
#include "tests/link/sim_tri.h"

static uint64_t hash;
static uint32_t count;
static uint8_t fb[SIM_FB_W * SIM_FB_H * SIM_FB_BPP];

int
frame_init(uint32_t *id, uint32_t *version)
{
    *id = 0x53494D31u; /* "SIM1" */
    *version = 0x00010001u;
    return 0;
}

void
frame_limits(uint16_t *max_w, uint16_t *max_h, uint8_t *bpp, uint8_t *format)
{
    *max_w = SIM_FB_W;
    *max_h = SIM_FB_H;
    *bpp = SIM_FB_BPP;
    *format = 0;
}

int
frame_begin(const struct scene *s, uint8_t flags)
{
    (void)s;
    (void)flags;
    hash = SIM_FNV_INIT;
    count = 0;
    memset(fb, 0, sizeof(fb));
    return 0;
}

int
frame_draw(const struct scene *s, const struct msg_tri *t)
{
    (void)s;
    if (t->format == MSG_TRI_FMT_LIT && t->material >= MSG_MAX_MATERIALS) {
        return LINK_E_BAD_MATERIAL;
    }
    hash = sim_tri_hash(hash, t);
    count++;
    return 0;
}

int
frame_end(struct msg_frame_result *res)
{
    wire_put64(fb, hash);
    wire_put32(fb + 8, count);
    wire_put32(fb + 12, 0);
    res->fb_crc = crc32c(fb, sizeof(fb));
    res->tris_drawn = count;
    res->fb_w = SIM_FB_W;
    res->fb_h = SIM_FB_H;
    return 0;
}

void
frame_link_enter(void)
{
}

void
frame_link_exit(void)
{
}

const uint8_t *
frame_fb(size_t *len)
{
    *len = sizeof(fb);
    return fb;
}

/* The whole 16-byte framebuffer (the hash and the count), over a cleared black picture. */
const struct frame_region *
frame_region(void)
{
    static const struct frame_region whole = {0, 0, SIM_FB_W, SIM_FB_H, 1, 0};

    return &whole;
}
