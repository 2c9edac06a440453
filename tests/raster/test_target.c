/*
 * tests/raster/test_target.c (qemu-virt): the driver against the model behind trap-and-emulate:
 * probe, the fixed scene in all three modes (same CRC; printed for crc-match.sh to compare with
 * the host), an error path and recovery, the overlap of CPU and modelled device time, and the
 * measurement of setup instructions per Gouraud triangle, software setup and setup unit
 * (timer_instret64 under -icount shift=0, the emulation excluded).
 */
#include <errno.h>
#include <stdio.h>

#include "hal/gen/rast_regs.h"
#include "hal/mmio.h"
#include "hal/timer.h"
#include "tests/raster/rtest.h"
#include "tests/target/check.h"

#define SETUP_TRIS 400

/*
 * Setup instructions per Gouraud triangle: setup_draw() (setup, four planes, the TRI written
 * into the ring) into a ring large enough not to wait. Two depth fields: random 24-bit depth
 * per vertex (the worst case: wide numerators) and a mesh-like smooth depth.
 */
static uint32_t
setup_cost(struct rtest *r, struct setup_vertex (*v)[3], int *drawn)
{
    uint64_t t0, t1, e0, e1;

    *drawn = 0;
    e0 = timer_instret64();
    e1 = timer_instret64();
    t0 = timer_instret64();
    for (int i = 0; i < SETUP_TRIS; i++) {
        *drawn += setup_draw(&r->dev, v[i], &r->cfg) == 0;
    }
    t1 = timer_instret64();
    CHECK(rast_finish(&r->dev) == 0, "setup: the measured triangles rendered");
    return (uint32_t)((t1 - t0 - (e1 - e0)) / SETUP_TRIS);
}

static void
measure_setup(struct rtest *r)
{
    static struct setup_vertex v[SETUP_TRIS][3];
    static struct setup_tri t;
    uint32_t seed = 99, worst, mesh;
    uint64_t a0;
    int drawn;

    uint32_t caps = r->dev.caps;

    CHECK(caps & RAST_CAPS_SETUP, "the model has a setup unit (CAPS.SETUP)");
    r->dev.caps = caps & ~RAST_CAPS_SETUP; /* the software setup first: what it costs */
    for (int i = 0; i < SETUP_TRIS; i++) {
        rtest_random_tri(&seed, v[i], r->w, r->h, 0, 8 + i % 40);
    }
    a0 = timer_instret64();
    for (int i = 0; i < SETUP_TRIS; i++) {
        (void)!setup_triangle(&t, v[i], &r->cfg);
    }
    printf("setup_triangle() alone: %u instructions per triangle\n",
           (unsigned)((timer_instret64() - a0) / SETUP_TRIS));
    r->cfg.zflags = RAST_DRAW_ZTEST | RAST_DRAW_ZWRITE;
    worst = setup_cost(r, v, &drawn);
    printf("setup_draw(), z buffer on, random 24-bit depth per vertex: %u instructions per "
           "triangle (%d of %d drawn)\n", (unsigned)worst, drawn, SETUP_TRIS);
    for (int i = 0; i < SETUP_TRIS; i++) {
        for (int k = 0; k < 3; k++) {
            v[i][k].z = 0x400000u + (uint32_t)v[i][k].x * 40u + (uint32_t)v[i][k].y * 25u;
        }
    }
    mesh = setup_cost(r, v, &drawn);
    printf("setup_draw(), z buffer on, smooth (mesh-like) depth: %u instructions per triangle\n",
           (unsigned)mesh);
    {
        /* Attribution: the same work split at the setup_tri (setup_triangle() now includes
         * the depth plane; setup_emit_tri() the colour planes and the TRI words). */
        static struct setup_tri ts[SETUP_TRIS];
        uint64_t b0, b1, b2;
        int ok = 0;

        b0 = timer_instret64();
        for (int i = 0; i < SETUP_TRIS; i++) {
            ok += setup_triangle(&ts[i], v[i], &r->cfg) == 0;
        }
        b1 = timer_instret64();
        for (int i = 0; i < SETUP_TRIS; i++) {
            if (ts[i].bx0 < ts[i].bx1 && ts[i].by0 < ts[i].by1) {
                ok += setup_emit_tri(&r->dev, &ts[i]) == 0;
            }
        }
        b2 = timer_instret64();
        printf("split, mesh-like depth, z on: setup_triangle() %u + setup_emit_tri() %u "
               "instructions per triangle (%d ok)\n", (unsigned)((b1 - b0) / SETUP_TRIS),
               (unsigned)((b2 - b1) / SETUP_TRIS), ok);
        CHECK(rast_finish(&r->dev) == 0, "split: rendered");
    }
    {
        /* The adaptive method's TRI piece: setup_triangle_tri() + setup_emit_tri_q6() (Q9.6
         * colours), mesh-like depth, z on: printed for the record (plan.c's pieces). */
        static struct setup_tri ts[SETUP_TRIS];
        static int16_t q6[SETUP_TRIS][3][3];
        uint64_t b0, b1, b2;
        int ok = 0;

        for (int i = 0; i < SETUP_TRIS; i++) {
            for (int k = 0; k < 3; k++) {
                for (int c = 0; c < 3; c++) {
                    q6[i][k][c] = (int16_t)(rtest_rand(&seed) & 0x3fffu);
                }
            }
        }
        b0 = timer_instret64();
        for (int i = 0; i < SETUP_TRIS; i++) {
            ok += setup_triangle_tri(&ts[i], v[i], &r->cfg) == 0;
        }
        b1 = timer_instret64();
        for (int i = 0; i < SETUP_TRIS; i++) {
            if (ts[i].bx0 < ts[i].bx1 && ts[i].by0 < ts[i].by1) {
                ok += setup_emit_tri_q6(&r->dev, &ts[i], (const int16_t(*)[3])q6[i]) == 0;
            }
        }
        b2 = timer_instret64();
        printf("Q9.6 piece, mesh-like depth, z on: setup_triangle_tri() %u + setup_emit_tri_q6() "
               "%u instructions per triangle (%d ok)\n", (unsigned)((b1 - b0) / SETUP_TRIS),
               (unsigned)((b2 - b1) / SETUP_TRIS), ok);
        CHECK(rast_finish(&r->dev) == 0, "Q9.6 pieces: rendered");
    }
    r->cfg.zflags = 0;
    printf("setup_draw(), no z buffer (colour planes only): %u instructions per triangle\n",
           (unsigned)setup_cost(r, v, &drawn));
    /* 716 / 740 before the 32-bit gradient paths (mulhsu), 670 / 695 with them */
    CHECK(drawn > SETUP_TRIS / 2 && mesh > 50 && mesh <= 700 && worst <= 730,
          "software setup: %u (mesh-like depth) / %u (random depth) instructions per Gouraud "
          "triangle (regression bounds 700 / 730)", (unsigned)mesh, (unsigned)worst);
    {
        /* The same triangles with the device's setup unit (TRI_V): the CPU checks, culls,
         * orients, clips the bbox and writes 13 words. */
        uint32_t unit;

        r->dev.caps = caps;
        r->cfg.zflags = RAST_DRAW_ZTEST | RAST_DRAW_ZWRITE;
        unit = setup_cost(r, v, &drawn);
        printf("setup_draw() with the setup unit (TRI_V), z buffer on: %u instructions per "
               "triangle\n", (unsigned)unit);
        CHECK(drawn > SETUP_TRIS / 2 && unit > 50 && unit <= 300,
              "setup with the setup unit: %u instructions per Gouraud triangle (issue 19's goal: "
              "300)", (unsigned)unit);
        r->cfg.zflags = 0;
    }
}

int
main(void)
{
    struct rtest r;
    uint32_t crc[3];
    struct rast_error e;

    CHECK(rtest_open(&r, RTEST_SCENE_W, RTEST_SCENE_H, 4096) == 0, "probe + init at 0x%08x",
          (unsigned)rtest_base());
    for (unsigned m = 0; m < 3; m++) {
        CHECK(rtest_open(&r, RTEST_SCENE_W, RTEST_SCENE_H, 4096) == 0 &&
              rtest_scene(&r, m, RTEST_SCENE_TRIS) == 0, "scene in mode %u", m);
        crc[m] = rtest_crc(r.fb, RTEST_SCENE_W * RTEST_SCENE_H * 4);
        printf("scene %u crc %08x\n", m, (unsigned)crc[m]);
    }
    CHECK(crc[0] == crc[1] && crc[0] == crc[2], "the three modes give the same frame");
    {
        struct rast_perf p;
        uint64_t t0 = timer_instret64();

        rast_perf_read(&r.dev, &p);
        printf("perf: busy %u cycles, %u px, %u z-rejected, %u commands (%u instr to read)\n",
               (unsigned)p.busy_cycles, (unsigned)p.pixels, (unsigned)p.zrejected,
               (unsigned)p.commands, (unsigned)(timer_instret64() - t0));
        CHECK(p.pixels > 1000 && p.commands > RTEST_SCENE_TRIS / 2, "perf counters count");
    }
    {
        uint32_t bad[1] = {RAST_CMD_HDR(0x7e, 1)};

        CHECK(rast_submit(&r.dev, bad, 1) == 0 && rast_kick(&r.dev) == -EIO &&
              rast_error_get(&r.dev, &e) == RAST_STATUS_ERROR_BAD_OPCODE,
              "a bad opcode stops the device (-EIO, code %u)", (unsigned)e.code);
        CHECK(rast_recover(&r.dev) == 0 && rast_error_get(&r.dev, &e) == 0, "recovered");
    }
    /* Overlap: the device is still busy right after a large CLEAR is rung in. */
    {
        uint32_t seq;

        CHECK(rtest_open(&r, RTEST_SCENE_W, RTEST_SCENE_H, 65536) == 0, "big ring");
        (void)rtest_clear(&r, 0);
        {
            uint32_t clr[RAST_CLEAR_WORDS] = {RAST_CMD_HDR(RAST_OP_CLEAR, RAST_CLEAR_WORDS), 1, 0, 1};

            CHECK(rast_submit(&r.dev, clr, RAST_CLEAR_WORDS) == 0 && rast_fence(&r.dev, &seq) == 0,
                  "clear + fence");
        }
        CHECK(mmio_read32(rtest_base() + RAST_STATUS) & RAST_STATUS_BUSY,
              "busy right after the doorbell (modelled time)");
        CHECK(rast_wait_fence(&r.dev, seq) == 0, "the fence completes");
        measure_setup(&r);
    }
    return check_done();
}
