/*
 * tests/raster/rtest.c: helpers shared by the rasterizer tests (see rtest.h). Integer only, so
 * the same file runs on qemu-virt.
 */
#include "tests/raster/rtest.h"

#include <errno.h>
#include <stdint.h>

#include "firmware/link/crc32c.h"
#include "hal/dma.h"
#include "hal/gen/rast_regs.h"
#include "model/rast_model.h"

uintptr_t
rtest_base(void)
{
#ifdef HAL_MMIO_MODEL
    return RAST_MODEL_HOST_BASE;
#else
    return BOARD_RAST_BASE;
#endif
}

int
rtest_open(struct rtest *r, int w, int h, uint32_t ring_words)
{
    struct rast_fb fb;
    int err;

    dma_reset();
    r->w = w;
    r->h = h;
    r->fb = dma_alloc((size_t)w * (size_t)h * 4u, 64);
    r->zb = dma_alloc((size_t)w * (size_t)h * 4u, 64);
    r->ring = dma_alloc(ring_words * 4u, 64);
    if (r->fb == NULL || r->zb == NULL || r->ring == NULL) {
        return -ENOMEM;
    }
    err = rast_probe(&r->dev, rtest_base());
    if (err < 0) {
        return err;
    }
    fb = (struct rast_fb){.base = dma_addr(r->fb), .stride = (uint32_t)w * 4u,
                          .format = RAST_FB_FORMAT_FMT_XRGB8888, .width = (uint32_t)w,
                          .height = (uint32_t)h, .zbase = dma_addr(r->zb)};
    err = rast_init(&r->dev, r->ring, ring_words, &fb);
    if (err < 0) {
        return err;
    }
    r->cfg = (struct setup_cfg){.scissor = {0, 0, (int16_t)w, (int16_t)h},
                                .cull = SETUP_CULL_NONE, .mode = RAST_MODE_SERIAL, .zflags = 0};
    return 0;
}

uint32_t
rtest_rand(uint32_t *s)
{
    uint32_t x = *s;

    x ^= x << 13;
    x ^= x >> 17;
    x ^= x << 5;
    *s = x;
    return x;
}

void
rtest_random_tri(uint32_t *s, struct setup_vertex v[3], int w, int h, int margin, int size)
{
    int32_t cx = (int32_t)(rtest_rand(s) % (uint32_t)((w + 2 * margin) * 16)) - margin * 16;
    int32_t cy = (int32_t)(rtest_rand(s) % (uint32_t)((h + 2 * margin) * 16)) - margin * 16;

    for (int k = 0; k < 3; k++) {
        v[k].x = cx + (int32_t)(rtest_rand(s) % (uint32_t)(size * 16 + 1)) - size * 8;
        v[k].y = cy + (int32_t)(rtest_rand(s) % (uint32_t)(size * 16 + 1)) - size * 8;
        v[k].z = rtest_rand(s) & 0xffffffu;
        v[k].r = (uint8_t)rtest_rand(s);
        v[k].g = (uint8_t)rtest_rand(s);
        v[k].b = (uint8_t)rtest_rand(s);
    }
}

static int64_t
cross(int64_t ax, int64_t ay, int64_t bx, int64_t by)
{
    return ax * by - ay * bx;
}

int
rtest_ref_covered(const struct setup_vertex v[3], int i, int j)
{
    int64_t px = 16 * (int64_t)i + 8, py = 16 * (int64_t)j + 8;
    int64_t area = cross(v[1].x - v[0].x, v[1].y - v[0].y, v[2].x - v[0].x, v[2].y - v[0].y);
    int order[3] = {0, 1, 2};

    if (area == 0) {
        return 0;
    }
    if (area < 0) {
        order[1] = 2;
        order[2] = 1;
    }
    for (int k = 0; k < 3; k++) {
        const struct setup_vertex *a = &v[order[k]], *b = &v[order[(k + 1) % 3]];
        const struct setup_vertex *c = &v[order[(k + 2) % 3]];
        int64_t w = cross(b->x - a->x, b->y - a->y, px - a->x, py - a->y);

        if (w < 0) {
            return 0;
        }
        if (w == 0) {
            int top_or_left;

            if (a->y == b->y) {
                top_or_left = c->y > a->y; /* horizontal: top iff the triangle is below */
            } else {
                /* where the edge's line passes at c's height, is c to the right? */
                int64_t lhs = (int64_t)(c->x - a->x) * (b->y - a->y);
                int64_t rhs = (int64_t)(b->x - a->x) * (c->y - a->y);

                top_or_left = (b->y > a->y) ? lhs > rhs : lhs < rhs;
            }
            if (!top_or_left) {
                return 0;
            }
        }
    }
    return 1;
}

uint32_t
rtest_crc(const void *p, size_t n)
{
    return crc32c_update(CRC32C_INIT, p, n) ^ CRC32C_XOROUT;
}

int
rtest_clear(struct rtest *r, uint32_t rgb)
{
    uint32_t cmd[RAST_CLEAR_WORDS] = {RAST_CMD_HDR(RAST_OP_CLEAR, RAST_CLEAR_WORDS), rgb,
                                      RAST_Z_MAX, RAST_CLEAR_COLOR_BIT | RAST_CLEAR_DEPTH_BIT};
    int err = rast_submit(&r->dev, cmd, RAST_CLEAR_WORDS);

    return err < 0 ? err : rast_finish(&r->dev);
}

int
rtest_scene(struct rtest *r, uint32_t mode, int ntris)
{
    uint32_t seed = 0x5eed1234u;
    struct setup_cfg cfg = r->cfg;
    int err = rtest_clear(r, 0x203040);

    if (err < 0) {
        return err;
    }
    cfg.mode = mode;
    cfg.zflags = RAST_DRAW_ZTEST | RAST_DRAW_ZWRITE;
    for (int n = 0; n < ntris; n++) {
        struct setup_vertex v[3];

        rtest_random_tri(&seed, v, r->w, r->h, 8, 6 + (int)(rtest_rand(&seed) % 60u));
        err = setup_draw(&r->dev, v, &cfg);
        if (err < 0) {
            return err;
        }
    }
    return rast_finish(&r->dev);
}
