/*
 * tests/raster/test_setup_unit.c (host): the rasterizer's setup unit (TRI_V, interface 1.2)
 * against the software setup it replaces.
 *
 * Proves: (1) for 20000 random triangles (1-60 px, up to 3000 px, vertices at the H3 range
 * limits, slivers; every mode and z flag combination; clipped by a random scissor) the TRI the
 * model's setup unit derives from setup_draw()'s TRI_V equals, word for word, the TRI that
 * setup_draw() writes without a setup unit; (2) scenes of overlapping triangles drawn through
 * TRI_V and through TRI, in every mode, give the same framebuffer, z buffer, PERF_PIXELS and
 * PERF_ZREJECT; (3) the fallback: without CAPS.SETUP setup_draw() writes TRI; (4) bad TRI_V
 * commands are errors (BAD_LENGTH, BAD_CONFIG, GUARD_BAND), D == 0 draws nothing; (5) the cycle
 * cost is the TRI's traversal + the 13-word fetch + RAST_CYC_SETUP.
 */
#include <stdio.h>
#include <string.h>

#include "hal/gen/rast_regs.h"
#include "hal/mmio.h"
#include "model/rast_model.h"
#include "tests/raster/rtest.h"
#include "tests/target/check.h"

#define W 96
#define H 72
#define WORD_TRIS 20000

/* The command setup_draw() writes for v with or without the setup unit, at ring[0] (this part
 * never rings the doorbell: the driver's ring pointers are reset for each command). */
static int
command_of(struct rtest *r, const struct setup_vertex v[3], uint32_t caps, uint32_t *out,
           uint32_t *len)
{
    int err;

    r->dev.caps = caps;
    r->dev.tail = 0;
    r->dev.head = 0;
    err = setup_draw(&r->dev, v, &r->cfg);
    *len = r->dev.tail;
    memcpy(out, r->ring, *len * 4u);
    return err;
}

static void
random_case(uint32_t *s, struct rtest *r, struct setup_vertex v[3])
{
    uint32_t kind = rtest_rand(s) % 8u;
    int x0 = (int)(rtest_rand(s) % W), y0 = (int)(rtest_rand(s) % H);

    r->cfg.mode = rtest_rand(s) % 3u;
    r->cfg.zflags = (rtest_rand(s) % 4u) << 4; /* none, ZTEST, ZWRITE, both */
    r->cfg.scissor = (struct setup_rect){(int16_t)(x0 / 2), (int16_t)(y0 / 2),
                                         (int16_t)(x0 / 2 + 1 + (int)(rtest_rand(s) % W)),
                                         (int16_t)(y0 / 2 + 1 + (int)(rtest_rand(s) % H))};
    if (r->cfg.scissor.x1 > W) {
        r->cfg.scissor.x1 = W;
    }
    if (r->cfg.scissor.y1 > H) {
        r->cfg.scissor.y1 = H;
    }
    if (kind < 4) {
        rtest_random_tri(s, v, W, H, 8, 1 + (int)(rtest_rand(s) % 60u));
    } else if (kind < 6) {
        rtest_random_tri(s, v, W, H, 400, 100 + (int)(rtest_rand(s) % 2900u));
    } else if (kind == 6) {
        /* H3: every coordinate at a range limit or in between */
        rtest_random_tri(s, v, W, H, 0, 1);
        for (int k = 0; k < 3; k++) {
            uint32_t c = rtest_rand(s);

            int32_t mid_x = (int32_t)(c >> 16) - 32768, mid_y = (int32_t)(c >> 16) % 2000;

            v[k].x = (c & 1) ? RAST_VERTEX_MAX : (c & 2) ? RAST_VERTEX_MIN : mid_x;
            v[k].y = (c & 4) ? RAST_VERTEX_MAX : (c & 8) ? RAST_VERTEX_MIN : mid_y;
        }
    } else {
        /* a sliver: the third vertex next to the line of the first two */
        rtest_random_tri(s, v, W, H, 8, 200);
        v[2].x = (v[0].x + v[1].x) / 2 + (int32_t)(rtest_rand(s) % 3u) - 1;
        v[2].y = (v[0].y + v[1].y) / 2 + (int32_t)(rtest_rand(s) % 3u) - 1;
    }
    r->cfg.cull = rtest_rand(s) % 2u ? SETUP_CULL_BACK : SETUP_CULL_NONE;
}

static void
test_words(struct rtest *r)
{
    static uint32_t sw[64], hw[64], derived[RAST_TRI_WORDS];
    uint32_t seed = 0x5e7u, caps = r->dev.caps;
    int compared = 0, bad = 0, fallback_bad = 0, first = -1;

    for (int i = 0; i < WORD_TRIS; i++) {
        struct setup_vertex v[3];
        uint32_t nsw, nhw;
        int esw, ehw;

        random_case(&seed, r, v);
        esw = command_of(r, v, caps & ~RAST_CAPS_SETUP, sw, &nsw);
        ehw = command_of(r, v, caps, hw, &nhw);
        if (esw != ehw || (esw == 0) != (nsw > 0) || (ehw == 0) != (nhw > 0)) {
            bad++;
            first = first < 0 ? i : first;
            continue;
        }
        if (esw != 0) {
            continue; /* culled, clipped away or out of range: nothing written either way */
        }
        fallback_bad += nsw != RAST_TRI_WORDS || sw[0] != RAST_CMD_HDR(RAST_OP_TRI, RAST_TRI_WORDS);
        if (nhw != RAST_TRI_V_WORDS || hw[0] != RAST_CMD_HDR(RAST_OP_TRI_V, RAST_TRI_V_WORDS) ||
            rast_setup_derive(hw, derived) != 0 || memcmp(derived, sw, sizeof(derived)) != 0) {
            bad++;
            first = first < 0 ? i : first;
        }
        compared++;
    }
    r->dev.caps = caps;
    r->dev.tail = r->dev.head = 0;
    /* half are back faces under SETUP_CULL_BACK, the random scissor clips many away */
    CHECK(compared > WORD_TRIS / 5, "%d of %d random triangles drawn and compared", compared,
          WORD_TRIS);
    CHECK(bad == 0, "the setup unit's TRI = the software setup's TRI, word for word (%d differ, "
          "first: triangle %d)", bad, first);
    CHECK(fallback_bad == 0, "without CAPS.SETUP setup_draw() writes TRI (%d not)", fallback_bad);
}

struct frame {
    uint32_t fb, zb;
    struct rast_perf perf;
};

static int
scene(struct rtest *r, uint32_t caps, uint32_t mode, uint32_t seed, struct frame *f)
{
    struct rast_perf p0;

    if (rtest_open(r, W, H, 4096) != 0 || rtest_clear(r, 0x203040u) != 0) {
        return -1;
    }
    r->dev.caps = caps;
    r->cfg.mode = mode;
    r->cfg.zflags = RAST_DRAW_ZTEST | RAST_DRAW_ZWRITE;
    rast_perf_read(&r->dev, &p0);
    for (int i = 0; i < 300; i++) {
        struct setup_vertex v[3];

        rtest_random_tri(&seed, v, W, H, 8, 4 + (int)(rtest_rand(&seed) % 50u));
        if (setup_draw(&r->dev, v, &r->cfg) < 0) {
            return -1;
        }
    }
    if (rast_finish(&r->dev) != 0) {
        return -1;
    }
    rast_perf_read(&r->dev, &f->perf);
    f->perf.pixels -= p0.pixels;
    f->perf.zrejected -= p0.zrejected;
    f->fb = rtest_crc(r->fb, W * H * 4);
    f->zb = rtest_crc(r->zb, W * H * 4);
    return 0;
}

static void
test_frames(struct rtest *r)
{
    for (uint32_t mode = 0; mode < 3; mode++) {
        for (uint32_t seed = 1; seed <= 3; seed++) {
            struct frame a, b;
            uint32_t caps = r->dev.caps;

            if (!CHECK(scene(r, caps & ~RAST_CAPS_SETUP, mode, seed * 77u, &a) == 0 &&
                       scene(r, caps, mode, seed * 77u, &b) == 0,
                       "mode %u scene %u drawn both ways", (unsigned)mode, (unsigned)seed)) {
                return;
            }
            CHECK(a.fb == b.fb && a.zb == b.zb && a.perf.pixels == b.perf.pixels &&
                      a.perf.zrejected == b.perf.zrejected && a.perf.pixels > 1000,
                  "mode %u scene %u: TRI_V = TRI (fb %08x/%08x, z %08x/%08x, %u/%u px, %u/%u "
                  "z-rejected)", (unsigned)mode, (unsigned)seed, (unsigned)a.fb, (unsigned)b.fb,
                  (unsigned)a.zb, (unsigned)b.zb, (unsigned)a.perf.pixels,
                  (unsigned)b.perf.pixels, (unsigned)a.perf.zrejected,
                  (unsigned)b.perf.zrejected);
        }
    }
}

/* Submits one command, kicks and returns the device's error code (recovering after one). */
static uint32_t
submit(struct rtest *r, const uint32_t *w, uint32_t n)
{
    struct rast_error e;
    uint32_t code;

    if (rast_submit(&r->dev, w, n) != 0) {
        return 0xffu;
    }
    (void)!rast_finish(&r->dev); /* an error shows in the code below */
    code = rast_error_get(&r->dev, &e);
    if (code != 0 && rast_recover(&r->dev) != 0) {
        return 0xfeu;
    }
    return code;
}

static void
test_errors_and_cost(struct rtest *r)
{
    uint32_t w[RAST_TRI_V_WORDS + 1] = {
        RAST_CMD_HDR(RAST_OP_TRI_V, RAST_TRI_V_WORDS), RAST_PACK16(0, W), RAST_PACK16(0, H),
        RAST_MODE_SERIAL, RAST_PACK16(16 * 10, 16 * 10), RAST_PACK16(16 * 60, 16 * 12),
        RAST_PACK16(16 * 20, 16 * 50), 100, 200, 300, 0xff0000u, 0x00ff00u, 0x0000ffu, 0};
    uint32_t tri[RAST_TRI_WORDS];
    struct rast_perf p0, p1;
    uint32_t cyc_v, cyc_tri;

    CHECK(rtest_open(r, W, H, 4096) == 0 && (r->dev.caps & RAST_CAPS_SETUP) != 0,
          "the model has CAPS.SETUP, VERSION 1.%u",
          (unsigned)(mmio_read32(rtest_base() + RAST_VERSION) & RAST_VERSION_MINOR));
    rast_perf_read(&r->dev, &p0);
    CHECK(submit(r, w, RAST_TRI_V_WORDS) == 0, "a TRI_V draws");
    rast_perf_read(&r->dev, &p1);
    cyc_v = rast_host_model.last_tri.cycles;
    CHECK(p1.pixels > p0.pixels, "it wrote %u pixels", (unsigned)(p1.pixels - p0.pixels));
    CHECK(rast_setup_derive(w, tri) == 0 && submit(r, tri, RAST_TRI_WORDS) == 0,
          "its derived TRI draws");
    cyc_tri = rast_host_model.last_tri.cycles;
    CHECK(cyc_v == cyc_tri - (RAST_CYC_CMD_BASE + 8u) + RAST_CYC_CMD_BASE + 4u + RAST_CYC_SETUP,
          "cycles: TRI_V %u = TRI %u - its 31-word fetch + the 13-word fetch + %u of setup",
          (unsigned)cyc_v, (unsigned)cyc_tri, (unsigned)RAST_CYC_SETUP);
    w[0] = RAST_CMD_HDR(RAST_OP_TRI_V, RAST_TRI_V_WORDS + 1);
    CHECK(submit(r, w, RAST_TRI_V_WORDS + 1) == RAST_STATUS_ERROR_BAD_LENGTH,
          "14 words: BAD_LENGTH");
    w[0] = RAST_CMD_HDR(RAST_OP_TRI_V, RAST_TRI_V_WORDS);
    w[RAST_TRI_V_FLAGS] = RAST_DRAW_TL(0);
    CHECK(submit(r, w, RAST_TRI_V_WORDS) == RAST_STATUS_ERROR_BAD_CONFIG, "a TL bit: BAD_CONFIG");
    w[RAST_TRI_V_FLAGS] = 3;
    CHECK(submit(r, w, RAST_TRI_V_WORDS) == RAST_STATUS_ERROR_BAD_CONFIG, "mode 3: BAD_CONFIG");
    w[RAST_TRI_V_FLAGS] = RAST_MODE_SIERP;
    w[RAST_TRI_V_BBOX_X] = RAST_PACK16(-RAST_GUARD_PX - 1, W);
    CHECK(submit(r, w, RAST_TRI_V_WORDS) == RAST_STATUS_ERROR_GUARD_BAND,
          "a bbox beyond the guard band: GUARD_BAND");
    w[RAST_TRI_V_BBOX_X] = RAST_PACK16(0, W);
    w[RAST_TRI_V_XY + 2] = RAST_PACK16(16 * 35, 16 * 11); /* on the line v0 v1: D == 0 */
    rast_perf_read(&r->dev, &p0);
    CHECK(submit(r, w, RAST_TRI_V_WORDS) == 0, "D == 0: no error");
    rast_perf_read(&r->dev, &p1);
    CHECK(p1.pixels == p0.pixels, "D == 0: nothing drawn");
}

int
main(void)
{
    struct rtest r;

    if (!CHECK(rtest_open(&r, W, H, 4096) == 0, "probe + init")) {
        return check_done();
    }
    test_words(&r);
    test_frames(&r);
    test_errors_and_cost(&r);
    return check_done();
}
