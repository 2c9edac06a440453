/*
 * firmware/app/frame.c - one frame on the real rasterizer (see frame.h): CLEAR, one
 * shade_triangle() per triangle (firmware/shade through firmware/setup into the hal/rast
 * ring), FENCE and a bounded wait, PERF deltas, the framebuffer CRC-32C (unless the host said
 * it does not want it) and the frame's drawn region (READBACK_RLE, firmware/app/readback.c).
 *
 * Buffers come from the DMA pool once, at frame_init: a colour buffer and a z buffer of
 * FRAME_MAX_W x FRAME_MAX_H (XRGB8888, 4 bytes per pixel) and the command ring. A frame uses
 * the scene's viewport as the framebuffer size (stride = width * 4, so the bytes the host
 * reads back are contiguous). Prepared materials are cached and re-prepared only when the
 * scene's parameters change. Builds for the target and, with -DHAL_MMIO_MODEL, for the host
 * (the rasterizer model behind the MMIO seam).
 */
#include "firmware/app/frame.h"

#include <errno.h>
#include <string.h>

#include "firmware/link/crc32c.h"
#include "firmware/link/wire.h"
#include "firmware/setup/setup.h"
#include "firmware/shade/shade.h"
#include "hal/dma.h"
#include "hal/gen/rast_regs.h"
#include "hal/mmio.h"
#include "hal/rast.h"
#include "hal/timer.h"
#ifdef HAL_MMIO_MODEL
#include "model/rast_model.h"
#define FRAME_RAST_BASE RAST_MODEL_HOST_BASE
#else
#define FRAME_RAST_BASE BOARD_RAST_BASE
#endif

#define FRAME_MAX_W      640u
#define FRAME_MAX_H      480u
#define FRAME_BPP        4u
#define FRAME_RING_WORDS 16384u

static struct {
    int ready;               /* frame_init succeeded */
    struct rast_dev dev;
    uint32_t *fb, *zb, *ring;
    uint16_t w, h;           /* the framebuffer as programmed */
    struct setup_cfg cfg;
    struct shade_ctx ctx;
    struct shade_material mat[MSG_MAX_MATERIALS];
    struct msg_material mat_src[MSG_MAX_MATERIALS]; /* what mat[i] was prepared from */
    uint8_t mat_ok[MSG_MAX_MATERIALS];              /* 1 prepared, 2 refused, 0 not yet */
    uint64_t render_instr, link_instr, link_at;
    struct rast_perf perf0;
    uint32_t drawn;
    int failed;              /* the rasterizer stopped during this frame */
    int want_crc;            /* BEGIN_FRAME without MSG_BEGIN_NO_FB_CRC */
    struct frame_region region;
} fr;

int
frame_init(uint32_t *id, uint32_t *version)
{
    int err;

    memset(&fr, 0, sizeof(fr));
    *id = 0;
    *version = 0;
    fr.fb = dma_alloc(FRAME_MAX_W * FRAME_MAX_H * FRAME_BPP, 64);
    fr.zb = dma_alloc(FRAME_MAX_W * FRAME_MAX_H * 4u, 64);
    fr.ring = dma_alloc(FRAME_RING_WORDS * 4u, 64);
    if (fr.fb == NULL || fr.zb == NULL || fr.ring == NULL) {
        return -ENOMEM;
    }
    err = rast_probe(&fr.dev, FRAME_RAST_BASE);
    /* Read what answered, even when the probe refuses it, for HELLO_ACK and the log. */
    *id = mmio_read32(FRAME_RAST_BASE + RAST_ID);
    *version = mmio_read32(FRAME_RAST_BASE + RAST_VERSION);
    if (err < 0) {
        return err;
    }
    shade_ctx_init(&fr.ctx);
    fr.ready = 1;
    return 0;
}

void
frame_limits(uint16_t *max_w, uint16_t *max_h, uint8_t *bpp, uint8_t *format)
{
    *max_w = FRAME_MAX_W;
    *max_h = FRAME_MAX_H;
    *bpp = FRAME_BPP;
    *format = RAST_FB_FORMAT_FMT_XRGB8888;
}

/* (Re)program the framebuffer for a w x h viewport. */
static int
program_fb(uint16_t w, uint16_t h)
{
    struct rast_fb fb = {.base = dma_addr(fr.fb), .stride = (uint32_t)w * FRAME_BPP,
                         .format = RAST_FB_FORMAT_FMT_XRGB8888, .width = w, .height = h,
                         .zbase = dma_addr(fr.zb)};
    int err = rast_init(&fr.dev, fr.ring, FRAME_RING_WORDS, &fb);

    if (err < 0) {
        return err;
    }
    fr.w = w;
    fr.h = h;
    fr.cfg = (struct setup_cfg){.scissor = {0, 0, (int16_t)w, (int16_t)h},
                                .cull = SETUP_CULL_NONE, .mode = RAST_MODE_SERIAL,
                                .zflags = RAST_DRAW_ZTEST | RAST_DRAW_ZWRITE};
    return 0;
}

static int
begin(const struct scene *s, uint8_t flags)
{
    struct rast_error e;
    uint32_t *w;
    int32_t dir[3];
    int err;

    fr.drawn = 0;
    fr.failed = 0;
    fr.region = (struct frame_region){.x0 = s->width, .y0 = s->height};
    if (!fr.ready) {
        return -ENODEV;
    }
    if (fr.w != s->width || fr.h != s->height || rast_error_get(&fr.dev, &e) != 0) {
        err = fr.w == 0 ? 0 : rast_recover(&fr.dev);
        if (err == 0) {
            err = program_fb(s->width, s->height);
        }
        if (err < 0) {
            fr.failed = 1;
            return err;
        }
    }
    rast_perf_read(&fr.dev, &fr.perf0);
    fr.ctx.method = (enum shade_method)s->method;
    fr.ctx.brdf = (enum shade_brdf)s->brdf;
    for (int k = 0; k < 3; k++) {
        dir[k] = s->light[0].dir[k];
    }
    if (shade_light_set(&fr.ctx.light, dir) < 0) {
        fr.failed = 1;
        return -EINVAL;
    }
    if ((flags & (MSG_BEGIN_CLEAR_COLOR | MSG_BEGIN_CLEAR_DEPTH)) == 0) {
        return 0;
    }
    err = rast_reserve(&fr.dev, RAST_CLEAR_WORDS, &w);
    if (err < 0) {
        fr.failed = 1;
        return err;
    }
    w[0] = RAST_CMD_HDR(RAST_OP_CLEAR, RAST_CLEAR_WORDS);
    w[1] = ((uint32_t)s->clear_rgb[0] << 16) | ((uint32_t)s->clear_rgb[1] << 8) |
           s->clear_rgb[2];
    w[2] = s->clear_depth >> 8; /* Q0.32 -> the rasterizer's 24-bit depth */
    w[3] = ((flags & MSG_BEGIN_CLEAR_COLOR) ? RAST_CLEAR_COLOR_BIT : 0u) |
           ((flags & MSG_BEGIN_CLEAR_DEPTH) ? RAST_CLEAR_DEPTH_BIT : 0u);
    rast_commit(&fr.dev, RAST_CLEAR_WORDS);
    if (flags & MSG_BEGIN_CLEAR_COLOR) {
        fr.region.cleared = 1;
        fr.region.fill = w[1] & 0xFFFFFFu; /* as the rasterizer stores an XRGB8888 pixel */
    }
    err = rast_kick(&fr.dev);
    if (err < 0) {
        fr.failed = 1;
    }
    return err;
}

/* Whether b differs from a in any field: memcmp's answer, inline (once a triangle). */
_Static_assert(sizeof(struct msg_material) == 12, "material_changed compares every field");
static inline int
material_changed(const struct msg_material *a, const struct msg_material *b)
{
    return ((a->index ^ b->index) | (a->rgb[0] ^ b->rgb[0]) | (a->rgb[1] ^ b->rgb[1]) |
            (a->rgb[2] ^ b->rgb[2]) | (a->ka ^ b->ka) | (a->kd ^ b->kd) | (a->ks ^ b->ks) |
            (a->shininess ^ b->shininess)) != 0;
}

/* The prepared material for index i, or NULL if the shading kernels refuse its parameters. */
static const struct shade_material *
material(const struct scene *s, unsigned i)
{
    const struct msg_material *m = &s->material[i];

    if (fr.mat_ok[i] == 0 || material_changed(&fr.mat_src[i], m)) {
        /* UQ1.15 -> Q16.16 (x 2), integer shininess -> Q16.16 */
        struct shade_material_params p = {{m->rgb[0], m->rgb[1], m->rgb[2]},
                                          (q16_16_t)m->ka * 2, (q16_16_t)m->kd * 2,
                                          (q16_16_t)m->ks * 2, (q16_16_t)m->shininess << 16};

        fr.mat_src[i] = *m;
        fr.mat_ok[i] = shade_material_prepare(&fr.mat[i], &p) == 0 ? 1 : 2;
    }
    return fr.mat_ok[i] == 1 ? &fr.mat[i] : NULL;
}

/* Adds the pixels triangle v can write to the frame's region: every pixel whose centre
 * (i + 0.5) lies in the vertices' bounding box, clipped to the framebuffer. Over-covering is
 * harmless (the readback sends a few pixels more); missing one would lose it, which the
 * readback tests (tests/tristream/readback.sh) see as a framebuffer CRC mismatch. */
static void
grow_region(const struct shade_vertex v[3])
{
    int32_t lo_x = v[0].x, hi_x = v[0].x, lo_y = v[0].y, hi_y = v[0].y;
    struct frame_region *r = &fr.region;

    for (int k = 1; k < 3; k++) {
        lo_x = v[k].x < lo_x ? v[k].x : lo_x;
        hi_x = v[k].x > hi_x ? v[k].x : hi_x;
        lo_y = v[k].y < lo_y ? v[k].y : lo_y;
        hi_y = v[k].y > hi_y ? v[k].y : hi_y;
    }
    /* Q12.4 -> the first and one past the last pixel index (arithmetic shift: floor) */
    lo_x = lo_x >> 4;
    lo_y = lo_y >> 4;
    hi_x = (hi_x >> 4) + 1;
    hi_y = (hi_y >> 4) + 1;
    lo_x = lo_x < 0 ? 0 : lo_x;
    lo_y = lo_y < 0 ? 0 : lo_y;
    hi_x = hi_x > fr.w ? fr.w : hi_x;
    hi_y = hi_y > fr.h ? fr.h : hi_y;
    if (lo_x >= hi_x || lo_y >= hi_y) {
        return;
    }
    r->x0 = lo_x < r->x0 ? (uint16_t)lo_x : r->x0;
    r->y0 = lo_y < r->y0 ? (uint16_t)lo_y : r->y0;
    r->x1 = hi_x > r->x1 ? (uint16_t)hi_x : r->x1;
    r->y1 = hi_y > r->y1 ? (uint16_t)hi_y : r->y1;
}

static int
draw(const struct scene *s, const struct msg_tri *t)
{
    struct shade_vertex v[3];
    const struct shade_material *mat;
    enum shade_method method = fr.ctx.method;
    unsigned mi = t->format == MSG_TRI_FMT_LIT ? t->material : 0;
    int err;

    if (!fr.ready || fr.failed) {
        return LINK_E_BUSY;
    }
    if (mi >= MSG_MAX_MATERIALS) {
        return LINK_E_BAD_MATERIAL;
    }
    mat = material(s, mi);
    if (mat == NULL) {
        return LINK_E_BAD_STATE;
    }
    for (int k = 0; k < 3; k++) {
        v[k].x = t->v[k].x;
        v[k].y = t->v[k].y;
        v[k].z = t->v[k].z;
        for (int c = 0; c < 3; c++) {
            v[k].n[c] = t->v[k].n[c];
            v[k].rgb[c] = t->format == MSG_TRI_FMT_RGB ? t->v[k].rgb[c] : mat->p.rgb[c];
        }
    }
    grow_region(v);
    /* RGB records are the .tri format's `tri` lines: always raw vertex colours. */
    if (t->format == MSG_TRI_FMT_RGB) {
        fr.ctx.method = SHADE_VERTEX;
    }
    err = shade_triangle(&fr.ctx, mat, v, &fr.dev, &fr.cfg);
    fr.ctx.method = method;
    if (err == -ERANGE) {
        return LINK_E_BAD_COORD;
    }
    if (err == -EINVAL) {
        return LINK_E_BAD_STATE;
    }
    if (err < 0) {
        fr.failed = 1;
        return LINK_E_BUSY;
    }
    if (!fr.ctx.last.culled) {
        fr.drawn++;
    }
    return 0;
}

/*
 * The frame's CPU cost is what its rendering retires: begin, every triangle's setup and
 * shading, and the end's fence and wait. Link work and the main loop's idle polling between
 * messages happen outside these calls, so they are not counted (counting wall-clock
 * instructions from BEGIN_FRAME would measure how fast the host sends).
 */
int
frame_begin(const struct scene *s, uint8_t flags)
{
    uint64_t t0 = timer_instret64();
    int err;

    fr.render_instr = 0;
    fr.link_instr = 0;
    fr.want_crc = (flags & MSG_BEGIN_NO_FB_CRC) == 0;
    err = begin(s, flags);
    fr.render_instr += timer_instret64() - t0;
    return err;
}

/* One 32-bit counter read each side (timer_instret32): a draw retires far fewer than 2^32
 * instructions (at most FRAME_MAX_W x FRAME_MAX_H pixels shaded, and a wait for the ring that
 * fails the frame after RAST_DEFAULT_TIMEOUT), so the difference is exact. */
int
frame_draw(const struct scene *s, const struct msg_tri *t)
{
    uint32_t t0 = timer_instret32();
    int err = draw(s, t);

    fr.render_instr += timer_instret32() - t0;
    return err;
}

int
frame_end(struct msg_frame_result *res)
{
    uint64_t t0 = timer_instret64();
    struct rast_perf p;
    struct rast_error e;
    uint32_t seq;
    size_t len;
    const uint8_t *fb;
    int err = fr.ready ? 0 : -ENODEV;

    if (err == 0) {
        err = rast_fence(&fr.dev, &seq);
    }
    if (err == 0) {
        err = rast_wait_fence(&fr.dev, seq);
    }
    if (fr.ready) {
        res->rast_status = (uint16_t)rast_error_get(&fr.dev, &e);
        rast_perf_read(&fr.dev, &p);
        res->rast_cycles = p.busy_cycles - fr.perf0.busy_cycles;
        res->rast_pixels = p.pixels - fr.perf0.pixels;
    }
    if (err == 0 && fr.failed) {
        err = -EIO;
    }
    /* The CRC is the frame's work when the host asked for it: counted in cpu_instr. */
    fb = frame_fb(&len);
    res->fb_crc = fr.want_crc ? crc32c(fb, len) : 0u;
    fr.render_instr += timer_instret64() - t0;
    res->fb_w = fr.w;
    res->fb_h = fr.h;
    res->tris_drawn = fr.drawn;
    res->link_instr = fr.link_instr;
    res->cpu_instr = fr.render_instr;
    return err;
}

void
frame_link_enter(void)
{
    fr.link_at = timer_instret64();
}

void
frame_link_exit(void)
{
    fr.link_instr += timer_instret64() - fr.link_at;
}

#ifdef HAL_MMIO_MODEL
int
frame_sync(void)
{
    return fr.ready ? rast_finish(&fr.dev) : -ENODEV;
}

const uint32_t *
frame_zb(void)
{
    return fr.zb;
}
#endif

const struct frame_region *
frame_region(void)
{
    return &fr.region;
}

const uint8_t *
frame_fb(size_t *len)
{
    *len = fr.fb != NULL ? (size_t)fr.w * fr.h * FRAME_BPP : 0;
    return (const uint8_t *)fr.fb;
}
