/*
 * tests/raster/test_zpixels.c (host): z-tested PIXELS (setup_emit_pixels_tri) against TRI.
 *
 * Proves: (1) for thousands of random triangles (random 24-bit depths, clipped ones included,
 * in every z flag combination) the z buffer written by PIXELS runs over the triangle's own
 * coverage equals the one its TRI writes, word for word; (2) random scenes in which each
 * triangle is drawn at random by TRI or by PIXELS (the adaptive plan mixes methods per triangle)
 * give the same framebuffer, z buffer and PERF_PIXELS/PERF_ZREJECT as all-TRI, so hidden
 * surfaces stay hidden pixel for pixel and the paths never z-fight; (3) a far PIXELS triangle
 * behind a near TRI is fully hidden (and the reverse); (4) bad PIXELS commands (unknown flags,
 * a z header with a missing word) are errors; (5) the cycle model charges the z words.
 * Colours are flat per triangle (equal vertex colours), so TRI and PIXELS colours are exact.
 */
#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "hal/gen/rast_regs.h"
#include "tests/raster/rtest.h"
#include "tests/target/check.h"

#define W 96
#define H 72

/* The triangle v (flat colour of v[0]) by its coverage and PIXELS commands. */
static int
draw_pixels(struct rtest *r, struct setup_vertex v[3])
{
    static uint8_t rgb[3 * W];
    struct setup_tri t;
    struct setup_span_iter it;
    struct setup_span s;
    int err = setup_triangle(&t, v, &r->cfg);

    if (err != 0) {
        return err == SETUP_CULLED ? 0 : err;
    }
    if (t.bx0 >= t.bx1 || t.by0 >= t.by1) {
        return 0;
    }
    for (int i = 0; i < W; i++) {
        rgb[3 * i] = v[0].r;
        rgb[3 * i + 1] = v[0].g;
        rgb[3 * i + 2] = v[0].b;
    }
    setup_span_begin(&it, &t);
    while (setup_span_next(&it, &s)) {
        err = setup_emit_pixels_tri(&r->dev, &t, s.y, s.x0, s.x1 - s.x0, rgb);
        if (err != 0) {
            return err;
        }
    }
    return 0;
}

static int
draw_tri(struct rtest *r, struct setup_vertex v[3])
{
    int err = setup_draw(&r->dev, v, &r->cfg);

    return err == SETUP_CULLED ? 0 : err;
}

static void
flat(struct setup_vertex v[3])
{
    for (int k = 1; k < 3; k++) {
        v[k].r = v[0].r;
        v[k].g = v[0].g;
        v[k].b = v[0].b;
    }
}

/* Fills the z buffer with a random pattern (so ZTEST both passes and fails) or far. */
static void
fill_z(struct rtest *r, uint32_t seed)
{
    for (int i = 0; i < W * H; i++) {
        r->zb[i] = seed ? rtest_rand(&seed) & RAST_Z_MAX : RAST_Z_MAX;
    }
}

/* (1) Per triangle: PIXELS z buffer == TRI z buffer, for every flag combination. */
static void
same_depth_per_triangle(struct rtest *r)
{
    static const uint32_t zf[3] = {RAST_DRAW_ZTEST | RAST_DRAW_ZWRITE, RAST_DRAW_ZWRITE,
                                   RAST_DRAW_ZTEST};
    static uint32_t zt[W * H], ft[W * H];
    uint32_t seed = 12345;
    int n = 0, bad = 0, errs = 0, with_px = 0;
    long rejected = 0;

    for (int i = 0; i < 3000; i++) {
        struct setup_vertex v[3];
        uint32_t zseed = rtest_rand(&seed) | 1u, rej_t, px_t;
        struct rast_perf p0, p1, p2;

        rtest_random_tri(&seed, v, W, H, i % 3 == 0 ? 20 : 0, 4 + i % 60);
        flat(v);
        r->cfg.zflags = zf[i % 3];
        r->cfg.mode = (uint32_t)i % 3;
        if ((i & 3) == 1) {
            /* range-limit depths: near 0 and near 2^24 (clamping at both ends) */
            for (int k = 0; k < 3; k++) {
                v[k].z = (i & 8) ? RAST_Z_MAX - (v[k].z & 0xff) : v[k].z & 0xff;
            }
        }
        errs += rtest_clear(r, 0) != 0;
        fill_z(r, (i & 4) ? zseed : 0);
        rast_perf_read(&r->dev, &p0);
        errs += draw_tri(r, v) != 0 || rast_finish(&r->dev) != 0;
        rast_perf_read(&r->dev, &p1);
        memcpy(zt, r->zb, sizeof zt);
        memcpy(ft, r->fb, sizeof ft);
        rej_t = p1.zrejected - p0.zrejected;
        px_t = p1.pixels - p0.pixels;
        errs += rtest_clear(r, 0) != 0;
        fill_z(r, (i & 4) ? zseed : 0);
        rast_perf_read(&r->dev, &p1);
        errs += draw_pixels(r, v) != 0 || rast_finish(&r->dev) != 0;
        rast_perf_read(&r->dev, &p2);
        bad += memcmp(zt, r->zb, sizeof zt) != 0 || memcmp(ft, r->fb, sizeof ft) != 0 ||
               p2.zrejected - p1.zrejected != rej_t ||
               p2.pixels - p1.pixels != px_t;
        with_px += p2.pixels != p1.pixels;
        rejected += rej_t;
        n++;
    }
    r->cfg.mode = RAST_MODE_SERIAL;
    CHECK(errs == 0 && bad == 0 && with_px > 1500 && rejected > 10000,
          "%d random triangles (all z flag combinations, modes, clipped, range-limit depths): "
          "PIXELS z buffer, frame, PERF_PIXELS and PERF_ZREJECT = TRI's (%d differ, %d errors; "
          "%d drew pixels, %ld z-rejected)", n, bad, errs, with_px, rejected);
}

/* (2) Scenes with TRI and PIXELS mixed at random per triangle == all-TRI. */
static void
mixed_scenes(struct rtest *r)
{
    static uint32_t f_tri[W * H], z_tri[W * H];
    uint32_t seed = 777;
    int bad = 0, errs = 0;
    long rejected = 0;

    r->cfg.zflags = RAST_DRAW_ZTEST | RAST_DRAW_ZWRITE;
    for (int sc = 0; sc < 20; sc++) {
        static struct setup_vertex v[200][3];
        struct rast_perf p0, p1, p2;
        uint32_t pick = rtest_rand(&seed) | 1u, rej_t;

        for (int i = 0; i < 200; i++) {
            rtest_random_tri(&seed, v[i], W, H, 4, 8 + (i * 7) % 50);
            if (sc & 1) {
                /* mesh-like: a smooth depth field, triangles intersecting each other */
                for (int k = 0; k < 3; k++) {
                    v[i][k].z = 0x400000u + (uint32_t)(v[i][k].x * 97 + v[i][k].y * 61) +
                                (uint32_t)(i % 13) * 3000u;
                }
            }
            flat(v[i]);
        }
        errs += rtest_clear(r, 0) != 0;
        rast_perf_read(&r->dev, &p0);
        for (int i = 0; i < 200; i++) {
            errs += draw_tri(r, v[i]) != 0;
        }
        errs += rast_finish(&r->dev) != 0;
        rast_perf_read(&r->dev, &p1);
        rej_t = p1.zrejected - p0.zrejected;
        memcpy(f_tri, r->fb, sizeof f_tri);
        memcpy(z_tri, r->zb, sizeof z_tri);
        errs += rtest_clear(r, 0) != 0;
        rast_perf_read(&r->dev, &p1);
        for (int i = 0; i < 200; i++) {
            errs += ((rtest_rand(&pick) & 1) ? draw_pixels(r, v[i]) : draw_tri(r, v[i])) != 0;
        }
        errs += rast_finish(&r->dev) != 0;
        rast_perf_read(&r->dev, &p2);
        bad += memcmp(f_tri, r->fb, sizeof f_tri) != 0 || memcmp(z_tri, r->zb, sizeof z_tri) != 0 ||
               p2.zrejected - p1.zrejected != rej_t;
        rejected += p2.zrejected - p1.zrejected;
    }
    CHECK(errs == 0 && bad == 0 && rejected > 20000,
          "20 scenes of 200 overlapping triangles, TRI or PIXELS at random per triangle: "
          "frame, z buffer and PERF_ZREJECT = all-TRI (%d differ, %d errors, %ld z-rejected)",
          bad, errs, rejected);
}

/* (3) A far PIXELS triangle behind a near TRI (and a far TRI behind a near PIXELS one). */
static void
hidden(struct rtest *r)
{
    struct setup_vertex nearv[3] = {{16 * 10, 16 * 10, 0x1000, 255, 0, 0},
                                    {16 * 80, 16 * 12, 0x1200, 255, 0, 0},
                                    {16 * 40, 16 * 60, 0x1100, 255, 0, 0}};
    struct setup_vertex farv[3] = {{16 * 5, 16 * 5, 0x800000, 0, 255, 0},
                                   {16 * 90, 16 * 8, 0x800000, 0, 255, 0},
                                   {16 * 45, 16 * 70, 0x900000, 0, 255, 0}};
    int leak = 0, near_px = 0, err;

    r->cfg.zflags = RAST_DRAW_ZTEST | RAST_DRAW_ZWRITE;
    for (int order = 0; order < 2; order++) {
        near_px = leak = 0;
        err = rtest_clear(r, 0);
        if (order == 0) {
            err |= draw_tri(r, nearv) | draw_pixels(r, farv);
        } else {
            err |= draw_pixels(r, nearv) | draw_tri(r, farv);
        }
        err |= rast_finish(&r->dev);
        for (int j = 0; j < H; j++) {
            for (int i = 0; i < W; i++) {
                int in_near = rtest_ref_covered(nearv, i, j);

                near_px += in_near;
                leak += in_near && r->fb[j * W + i] != 0xff0000u;
                leak += !in_near && rtest_ref_covered(farv, i, j) && r->fb[j * W + i] != 0x00ff00u;
            }
        }
        CHECK(err == 0 && leak == 0 && near_px > 1000,
              "%s: every pixel of the near triangle stays near, the far one fills the rest "
              "(%d wrong of %d near px)", order == 0 ? "far PIXELS after near TRI"
                                                    : "far TRI after near PIXELS", leak, near_px);
    }
}

/* Submits one raw command and returns the device error code (0: none). */
static uint32_t
raw_error(struct rtest *r, const uint32_t *w, uint32_t n)
{
    struct rast_error e = {0};

    if (rast_submit(&r->dev, w, n) != 0) {
        return 0xffffu;
    }
    (void)!rast_finish(&r->dev);
    if (rast_error_get(&r->dev, &e) != 0) {
        (void)!rast_recover(&r->dev); /* a soft reset: also zeroes the PERF counters */
    }
    return e.code;
}

/* (4) errors and (5) cycle cost */
static void
command_checks(struct rtest *r)
{
    uint32_t c[8] = {RAST_CMD_HDR(RAST_OP_PIXELS, 8), RAST_PACK16(2, 3),
                     3 | RAST_SPAN_FLAGS(RAST_DRAW_ZTEST), 100u << 7, 0, 1, 2, 3};
    struct rast_perf p0, p1;

    c[0] = RAST_CMD_HDR(RAST_OP_PIXELS, 6);
    CHECK(raw_error(r, c, 6) == RAST_STATUS_ERROR_BAD_LENGTH,
          "z-tested PIXELS without its 2 z words: BAD_LENGTH");
    c[2] = 3 | RAST_SPAN_FLAGS(1u << 7);
    CHECK(raw_error(r, c, 6) == RAST_STATUS_ERROR_BAD_CONFIG, "PIXELS with an unknown flag: BAD_CONFIG");
    c[0] = RAST_CMD_HDR(RAST_OP_PIXELS, 8);
    c[2] = 3 | RAST_SPAN_FLAGS(RAST_DRAW_ZTEST | RAST_DRAW_ZWRITE);
    c[4] = 50u << 7; /* depths 100, 150, 200 against a buffer of 150: one passes */
    (void)rtest_clear(r, 0);
    for (int i = 0; i < W * H; i++) {
        r->zb[i] = 150;
    }
    rast_perf_read(&r->dev, &p0);
    CHECK(raw_error(r, c, 8) == 0, "z-tested PIXELS runs");
    rast_perf_read(&r->dev, &p1);
    CHECK(p1.pixels - p0.pixels == 1 && p1.zrejected - p0.zrejected == 2 &&
          r->fb[3 * W + 2] == 1 && r->fb[3 * W + 3] == 0 && r->zb[3 * W + 2] == 100 &&
          r->zb[3 * W + 3] == 150,
          "LESS: depth 100 < 150 drawn and written, 150 and 200 rejected (%u px, %u rejected)",
          (unsigned)(p1.pixels - p0.pixels), (unsigned)(p1.zrejected - p0.zrejected));
    /* decode + ceil(8 / 4) fetch + 3 px: the z words cost only their fetch (cf. 3 + 3 + 3) */
    CHECK(p1.busy_cycles - p0.busy_cycles == 2 + 2 + 3,
          "cycles of an 8-word z-tested PIXELS of 3 px: %u (model: 2 + ceil(8/4) + n)",
          (unsigned)(p1.busy_cycles - p0.busy_cycles));
}

int
main(void)
{
    struct rtest r;

    CHECK(rtest_open(&r, W, H, 4096) == 0, "open %dx%d", W, H);
    same_depth_per_triangle(&r);
    mixed_scenes(&r);
    hidden(&r);
    command_checks(&r);
    return check_done();
}
