/*
 * tests/raster/test_modes.c (host): the three traversal modes give the same framebuffer and z
 * buffer bit for bit (docs/METHODS.md H22), the Sierpinski units partition the pixels (H5 even
 * and H6 odd edge vectors, H21 tiny triangles), short spans (H7); and the cycle model's cycles
 * per pixel per mode, printed and checked against the stated bounds.
 */
#include <stdio.h>
#include <string.h>

#include "hal/gen/rast_regs.h"
#include "model/rast_model.h"
#include "tests/raster/rtest.h"
#include "tests/target/check.h"

static const char *const mode_name[] = {"serial", "even/odd", "sierpinski"};

static uint32_t
frame_crc(const struct rtest *r)
{
    return rtest_crc(r->fb, (size_t)r->w * (size_t)r->h * 4u) ^
           rtest_crc(r->zb, (size_t)r->w * (size_t)r->h * 4u) * 3u;
}

/* Draws v alone on a cleared frame in mode; returns the frame CRC, the pixel count in *px. */
static uint32_t
draw_alone(struct rtest *r, const struct setup_vertex v[3], uint32_t mode, uint32_t *px)
{
    struct setup_cfg cfg = r->cfg;
    uint32_t before;
    int err;

    cfg.mode = mode;
    cfg.zflags = RAST_DRAW_ZTEST | RAST_DRAW_ZWRITE;
    (void)rtest_clear(r, 0);
    before = rast_host_model.regs[RAST_PERF_PIXELS / 4];
    err = setup_draw(&r->dev, v, &cfg);
    if (err < 0 || rast_finish(&r->dev) < 0) {
        return 0xdeadu;
    }
    *px = rast_host_model.regs[RAST_PERF_PIXELS / 4] - before;
    return frame_crc(r);
}

/* Compares the modes on one triangle: same frame, same pixel count, units partition. */
static int
same_in_all_modes(struct rtest *r, const struct setup_vertex v[3])
{
    uint32_t px[3], crc[3];
    uint32_t units = 0;

    for (uint32_t m = 0; m < 3; m++) {
        crc[m] = draw_alone(r, v, m, &px[m]);
    }
    for (int u = 0; u < 4; u++) {
        units += rast_host_model.last_tri.unit_pixels[u];
    }
    return crc[0] == crc[1] && crc[0] == crc[2] && px[0] == px[1] && px[0] == px[2] &&
           (px[0] == 0 || units == px[0]);
}

static struct setup_vertex
vpx(int x, int y, int r, int g, int b, uint32_t z)
{
    return (struct setup_vertex){x * 16, y * 16, z, (uint8_t)r, (uint8_t)g, (uint8_t)b};
}

/* Cycles per pixel of mode over n triangles of about area px pixels. */
static double
cycles_per_px(struct rtest *r, uint32_t mode, int size, int n, uint32_t *seed)
{
    struct setup_cfg cfg = r->cfg;
    uint32_t b0, p0;

    cfg.mode = mode;
    (void)rtest_clear(r, 0);
    b0 = rast_host_model.regs[RAST_PERF_BUSY / 4];
    p0 = rast_host_model.regs[RAST_PERF_PIXELS / 4];
    for (int i = 0; i < n; i++) {
        struct setup_vertex v[3];
        int x = 4 + (int)(rtest_rand(seed) % (uint32_t)(r->w - size - 8));
        int y = 4 + (int)(rtest_rand(seed) % (uint32_t)(r->h - size - 8));

        /* a random triangle inside a size x size box (1/16 px vertices) */
        for (int k = 0; k < 3; k++) {
            v[k] = vpx(0, 0, 100, 100, 100, 0);
            v[k].x = x * 16 + (int32_t)(rtest_rand(seed) % (uint32_t)(size * 16));
            v[k].y = y * 16 + (int32_t)(rtest_rand(seed) % (uint32_t)(size * 16));
        }
        v[0].x = x * 16;               /* make it span the box */
        v[1].y = y * 16 + size * 16 - 1;
        v[2].x = x * 16 + size * 16 - 1;
        if (setup_draw(&r->dev, v, &cfg) < 0) {
            return -1;
        }
    }
    if (rast_finish(&r->dev) < 0) {
        return -1;
    }
    return (double)(rast_host_model.regs[RAST_PERF_BUSY / 4] - b0 - (RAST_CYC_CMD_BASE + 1)) /
           (double)(rast_host_model.regs[RAST_PERF_PIXELS / 4] - p0);
}

int
main(void)
{
    struct rtest r;
    uint32_t seed = 777, px;
    int bad = 0, n = 0, replays = 0;
    uint32_t crc[3];

    CHECK(rtest_open(&r, 128, 112, 8192) == 0, "bring-up 128x112");

    /* H22 on whole scenes: overlapping Gouraud triangles with z, every mode. */
    for (uint32_t m = 0; m < 3; m++) {
        CHECK(rtest_scene(&r, m, 300) == 0, "scene drawn in %s mode", mode_name[m]);
        crc[m] = frame_crc(&r);
    }
    CHECK(crc[0] == crc[1] && crc[0] == crc[2], "H22: scene CRC equal in all modes (%08x %08x %08x)",
          crc[0], crc[1], crc[2]);

    /* Single triangles: random, tiny (H21), on the pixel lattice (even vectors: replay valid). */
    for (int i = 0; i < 1500; i++, n++) {
        struct setup_vertex v[3];
        static const int sizes[] = {1, 2, 5, 17, 50, 120};

        rtest_random_tri(&seed, v, r.w, r.h, 20, sizes[i % 6]);
        if (i % 3 == 0) {
            for (int k = 0; k < 3; k++) {
                v[k].x &= ~31; /* even pixel vectors */
                v[k].y &= ~31;
            }
        }
        bad += !same_in_all_modes(&r, v);
        replays += (int)rast_host_model.last_tri.replay;
    }
    CHECK(bad == 0, "H21/H22: %d triangles identical in all modes, units partition (%d not)", n, bad);
    CHECK(replays > 100, "the Sierpinski replay ran on %d of them (even vectors, unclipped)", replays);

    /* H5 (even edge vectors) and H6 (odd): 148 and 149 px, identical in all modes. */
    {
        struct setup_vertex h5[3] = {vpx(0, 0, 255, 0, 0, 0), vpx(16, 4, 0, 255, 0, 1000),
                                     vpx(6, 20, 0, 0, 255, 99999)};
        struct setup_vertex h6[3] = {vpx(0, 0, 255, 0, 0, 0), vpx(15, 3, 0, 255, 0, 1000),
                                     vpx(7, 21, 0, 0, 255, 99999)};

        for (int k = 0; k < 3; k++) {
            h5[k].x += 160, h5[k].y += 160, h6[k].x += 160, h6[k].y += 160; /* off the edge */
        }
        CHECK(same_in_all_modes(&r, h5) && rast_host_model.last_tri.replay,
              "H5: even vectors: the replay is used, identical in all modes");
        draw_alone(&r, h5, RAST_MODE_SERIAL, &px);
        CHECK(px == 148, "H5: 148 px (%u)", px);
        CHECK(same_in_all_modes(&r, h6) && !rast_host_model.last_tri.replay,
              "H6: odd vectors: the replay is refused, per-unit constants identical in all modes");
        draw_alone(&r, h6, RAST_MODE_SERIAL, &px);
        CHECK(px == 149, "H6: 149 px (%u)", px);
    }

    /* H7: SPAN commands of 0, 1, 2 and 3 pixels write exactly that many, with the DDA values. */
    {
        int ok = 1;

        (void)rtest_clear(&r, 0);
        for (int len = 0; len < 4; len++) {
            uint32_t cmd[RAST_SPAN_WORDS] = {RAST_CMD_HDR(RAST_OP_SPAN, RAST_SPAN_WORDS),
                                             RAST_PACK16(10, 20 + len), (uint32_t)len,
                                             10u << 16, 7u << 16, 0, 0, 0, 0, 0, 0};

            ok &= rast_submit(&r.dev, cmd, RAST_SPAN_WORDS) == 0;
        }
        ok &= rast_finish(&r.dev) == 0;
        for (int len = 0; len < 4; len++) {
            for (int x = 8; x < 16; x++) {
                uint32_t want = (x >= 10 && x < 10 + len) ? (uint32_t)(10 + 7 * (x - 10)) << 16 : 0;

                ok &= r.fb[(20 + len) * r.w + x] == want;
            }
        }
        CHECK(ok, "H7: spans of 0..3 px");
    }

    /* The cycle model: cycles per pixel (excluding the closing FENCE/NOP) per mode and size. */
    {
        static const int sizes[] = {8, 16, 32, 64};
        double cpp[3][4];

        for (int s = 0; s < 4; s++) {
            for (uint32_t m = 0; m < 3; m++) {
                uint32_t sd = 99 + (uint32_t)s;

                cpp[m][s] = cycles_per_px(&r, m, sizes[s], 40, &sd);
            }
            printf("# cycles/px, triangles in a %dx%d box (~%d px): serial %.3f even/odd %.3f "
                   "sierpinski %.3f\n", sizes[s], sizes[s], sizes[s] * sizes[s] / 2, cpp[0][s],
                   cpp[1][s], cpp[2][s]);
        }
        /* Stated bounds for triangles of >= 512 px (the 32 and 64 px boxes). */
        CHECK(cpp[0][3] > 1.0 && cpp[0][3] < 1.15, "serial ~1 cycle/px on large triangles (%.3f)",
              cpp[0][3]);
        CHECK(cpp[1][3] > 0.5 && cpp[1][3] < 0.62, "even/odd ~0.5 cycle/px (%.3f)", cpp[1][3]);
        CHECK(cpp[2][3] > 0.25 && cpp[2][3] < 0.34, "Sierpinski ~0.27-0.3 cycle/px (%.3f)",
              cpp[2][3]);
        CHECK(cpp[2][2] < cpp[1][2] && cpp[1][2] < cpp[0][2], "faster modes are faster (32 px box)");
    }
    return check_done();
}
