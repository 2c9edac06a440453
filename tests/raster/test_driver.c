/*
 * tests/raster/test_driver.c (host): every error path of hal/rast.c and of the device, timing
 * of fences and BUSY against a test-controlled clock, ring wrap and back-pressure, and a
 * hostile-command run that must never hang nor write outside the framebuffer.
 *
 * This test provides its own MMIO seam (instead of model/rast_host.c) so that it can fake
 * a missing device or another VERSION.
 */
#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "hal/bits.h"
#include "hal/dma.h"
#include "hal/gen/rast_regs.h"
#include "hal/mmio.h"
#include "model/rast_model.h"
#include "tests/raster/rtest.h"
#include "tests/target/check.h"

struct rast_model rast_host_model;
static int model_ready;
static uint32_t version_override;
static uint64_t now;          /* the model's clock in the timing tests */
static int clock_manual;

static uint64_t
test_clock(void *ctx)
{
    (void)ctx;
    return clock_manual ? now : ++now; /* free-running: one cycle per register access */
}

uint32_t
hal_model_read32(uintptr_t addr)
{
    if (!model_ready) {
        rast_model_init(&rast_host_model);
        rast_model_set_clock(&rast_host_model, test_clock, NULL);
        model_ready = 1;
    }
    if (addr - RAST_MODEL_HOST_BASE >= RAST_MODEL_SIZE) {
        return 0;
    }
    if (addr == RAST_MODEL_HOST_BASE + RAST_VERSION && version_override) {
        return version_override;
    }
    return rast_model_read(&rast_host_model, (uint32_t)(addr - RAST_MODEL_HOST_BASE));
}

void
hal_model_write32(uintptr_t addr, uint32_t val)
{
    if (addr - RAST_MODEL_HOST_BASE < RAST_MODEL_SIZE) {
        (void)hal_model_read32(RAST_MODEL_HOST_BASE); /* make sure the model exists */
        rast_model_write(&rast_host_model, (uint32_t)(addr - RAST_MODEL_HOST_BASE), val);
    }
}

static struct rtest r;

static void
recover(void)
{
    if (rast_recover(&r.dev) != 0) {
        CHECK(0, "rast_recover failed");
    }
}

static uint32_t
fence_reg(void)
{
    return mmio_read32(RAST_MODEL_HOST_BASE + RAST_FENCE);
}

/* Submits words as one command (header length taken from words[0]) and kicks. */
static int
raw(const uint32_t *words, uint32_t n)
{
    uint32_t *w;
    int err = rast_reserve(&r.dev, n, &w);

    if (err < 0) {
        return err;
    }
    memcpy(w, words, n * 4u);
    rast_commit(&r.dev, n);
    return rast_kick(&r.dev);
}

/*
 * Runs cmd after two good commands and checks: kick reports -EIO, STATUS/ERR_INDEX/ERR_OFFSET
 * say code at index 2, IRQ ERROR is set, the ring stopped (a later FENCE does not complete),
 * and rast_recover brings the device back.
 */
static void
expect_error(const char *what, const uint32_t *cmd, uint32_t n, uint32_t code)
{
    uint32_t nop[1] = {RAST_CMD_HDR(RAST_OP_NOP, 1)};
    uint32_t fence[2] = {RAST_CMD_HDR(RAST_OP_FENCE, 2), 0x1234};
    struct rast_error e;
    uint32_t seq, off;
    int err;

    recover();
    (void)raw(nop, 1);
    (void)raw(nop, 1);
    off = r.dev.tail;
    err = raw(cmd, n);
    (void)rast_error_get(&r.dev, &e);
    CHECK(err == -EIO && e.code == code && e.index == 2 && e.offset == off,
          "%s: -EIO, error %u (want %u) at command %u offset %u", what, e.code, code, e.index,
          e.offset);
    CHECK(mmio_read32(RAST_MODEL_HOST_BASE + RAST_IRQ_STATUS) & RAST_IRQ_STATUS_ERROR,
          "%s: IRQ ERROR raised", what);
    CHECK(raw(fence, 2) == -EIO && fence_reg() != 0x1234, "%s: the ring stopped", what);
    CHECK(rast_fence(&r.dev, &seq) == -EIO && rast_wait_fence(&r.dev, seq) == -EIO &&
          rast_finish(&r.dev) == -EIO, "%s: fence, wait and finish report -EIO", what);
    CHECK(rast_recover(&r.dev) == 0 && rast_error_get(&r.dev, &e) == 0 &&
          rast_fence(&r.dev, &seq) == 0 && rast_wait_fence(&r.dev, seq) == 0,
          "%s: rast_recover clears it", what);
}

static void
test_probe(void)
{
    struct rast_dev dev;
    struct rast_fb fb = r.dev.fb;
    uint32_t ring_small[8];

    CHECK(rast_probe(&dev, RAST_MODEL_HOST_BASE + 0x1000) == -ENODEV, "probe: no device -> -ENODEV");
    version_override = 0x00020000;
    CHECK(rast_probe(&dev, RAST_MODEL_HOST_BASE) == -EPROTO, "probe: VERSION.MAJOR 2 -> -EPROTO");
    version_override = 0x00010000;
    CHECK(rast_probe(&dev, RAST_MODEL_HOST_BASE) == -EPROTO,
          "probe: VERSION 1.0 (no z-tested PIXELS) -> -EPROTO");
    version_override = 0x00010007;
    CHECK(rast_probe(&dev, RAST_MODEL_HOST_BASE) == 0, "probe: a newer MINOR is accepted");
    version_override = 0;
    CHECK(rast_init(&dev, ring_small, 8, &fb) == -EINVAL, "init: ring below 64 words -> -EINVAL");
    fb.format = 7;
    CHECK(rast_init(&dev, r.ring, 256, &fb) == -EINVAL, "init: unknown format -> -EINVAL");
    fb = r.dev.fb;
    fb.stride = fb.width * 4 - 4;
    CHECK(rast_init(&dev, r.ring, 256, &fb) == -EINVAL, "init: stride too small -> -EINVAL");
    fb = r.dev.fb;
    fb.width = 0;
    CHECK(rast_init(&dev, r.ring, 256, &fb) == -EINVAL, "init: zero width -> -EINVAL");
}

static void
test_device_errors(void)
{
    uint32_t tri[RAST_TRI_WORDS];
    uint32_t *w;
    struct setup_tri t;
    struct setup_vertex v[3] = {{16, 16, 0, 1, 2, 3}, {400, 40, 0, 1, 2, 3}, {50, 300, 0, 1, 2, 3}};

    {
        uint32_t c[1] = {RAST_CMD_HDR(0x77, 1)};

        expect_error("unknown opcode", c, 1, RAST_STATUS_ERROR_BAD_OPCODE);
        c[0] = RAST_CMD_HDR(RAST_OP_NOP, 1) | 0x100;
        expect_error("reserved header bits", c, 1, RAST_STATUS_ERROR_BAD_OPCODE);
    }
    {
        uint32_t c[3] = {RAST_CMD_HDR(RAST_OP_FENCE, 3), 1, 2};

        expect_error("FENCE of 3 words", c, 3, RAST_STATUS_ERROR_BAD_LENGTH);
    }
    /* A real TRI, then damaged copies of it. */
    CHECK(setup_triangle(&t, v, &r.cfg) == 0, "setup of the template TRI");
    recover();
    CHECK(setup_emit_tri(&r.dev, &t) == 0, "template TRI emitted");
    w = &r.dev.ring[(r.dev.tail + r.dev.ring_words - RAST_TRI_WORDS) % r.dev.ring_words];
    memcpy(tri, w, sizeof(tri));
    {
        uint32_t c[RAST_TRI_WORDS + 1];

        memcpy(c, tri, sizeof(tri));
        c[RAST_TRI_WORDS] = 0;
        c[0] = RAST_CMD_HDR(RAST_OP_TRI, RAST_TRI_WORDS + 1);
        expect_error("TRI of 32 words", c, RAST_TRI_WORDS + 1, RAST_STATUS_ERROR_BAD_LENGTH);
        memcpy(c, tri, sizeof(tri));
        c[RAST_TRI_BBOX_X] = RAST_PACK16(-3000, 10);
        expect_error("TRI bbox beyond the guard band", c, RAST_TRI_WORDS, RAST_STATUS_ERROR_GUARD_BAND);
        memcpy(c, tri, sizeof(tri));
        c[RAST_TRI_EDGE + 1] = 1u << 22;
        expect_error("TRI edge slope beyond the guard band", c, RAST_TRI_WORDS,
                     RAST_STATUS_ERROR_GUARD_BAND);
        memcpy(c, tri, sizeof(tri));
        c[RAST_TRI_EDGE + 3] = 0x00000100u; /* C = 2^40 + ... */
        expect_error("TRI edge constant beyond the guard band", c, RAST_TRI_WORDS,
                     RAST_STATUS_ERROR_GUARD_BAND);
        memcpy(c, tri, sizeof(tri));
        c[RAST_TRI_FLAGS] |= 3;
        expect_error("TRI mode 3", c, RAST_TRI_WORDS, RAST_STATUS_ERROR_BAD_CONFIG);
        memcpy(c, tri, sizeof(tri));
        c[RAST_TRI_FLAGS] = (c[RAST_TRI_FLAGS] & ~3u) | RAST_MODE_SIERP;
        c[RAST_TRI_EDGE] += 16; /* edges no longer sum to a constant */
        expect_error("Sierpinski TRI with inconsistent edges", c, RAST_TRI_WORDS,
                     RAST_STATUS_ERROR_BAD_CONFIG);
    }
    {
        uint32_t span[RAST_SPAN_WORDS] = {RAST_CMD_HDR(RAST_OP_SPAN, RAST_SPAN_WORDS),
                                          RAST_PACK16(r.w - 2, 5), 5, 255u << 16, 0, 0, 0, 0, 0, 0, 0};
        uint32_t px[RAST_PIXELS_HDR_WORDS + 2] = {RAST_CMD_HDR(RAST_OP_PIXELS, 5),
                                                  RAST_PACK16(0, r.h), 2, 0xffffff, 0xffffff};
        uint32_t *row = &r.fb[5 * r.w];

        row[r.w - 2] = row[r.w - 1] = 0x42;
        expect_error("SPAN leaving the framebuffer", span, RAST_SPAN_WORDS,
                     RAST_STATUS_ERROR_SPAN_OUTSIDE);
        CHECK(row[r.w - 2] == 0x42 && row[r.w - 1] == 0x42 && row[r.w] != 0xff0000,
              "SPAN leaving the framebuffer: nothing of it written");
        expect_error("PIXELS below the framebuffer", px, 5, RAST_STATUS_ERROR_SPAN_OUTSIDE);
        px[0] = RAST_CMD_HDR(RAST_OP_PIXELS, 5);
        px[RAST_PIXELS_XY] = RAST_PACK16(0, 0);
        px[RAST_PIXELS_COUNT] = 3;
        expect_error("PIXELS count != length", px, 5, RAST_STATUS_ERROR_BAD_LENGTH);
        px[RAST_PIXELS_COUNT] = 0;
        px[0] = RAST_CMD_HDR(RAST_OP_PIXELS, 3);
        recover();
        CHECK(raw(px, 3) == 0 && rast_finish(&r.dev) == 0, "PIXELS of 0 px is fine");
    }
    {
        uint32_t clr[RAST_CLEAR_WORDS] = {RAST_CMD_HDR(RAST_OP_CLEAR, RAST_CLEAR_WORDS), 0, 0, 4};

        expect_error("CLEAR with unknown bits", clr, RAST_CLEAR_WORDS, RAST_STATUS_ERROR_BAD_CONFIG);
    }
    /* Header errors that the driver would never produce: written into the ring by hand. */
    {
        struct rast_error e;
        uint32_t *p;

        recover();
        CHECK(rast_reserve(&r.dev, 1, &p) == 0, "reserve 1 word");
        *p = RAST_CMD_HDR(RAST_OP_NOP, 0);
        rast_commit(&r.dev, 1);
        CHECK(rast_kick(&r.dev) == -EIO && rast_error_get(&r.dev, &e) == RAST_STATUS_ERROR_BAD_LENGTH,
              "length 0 -> BAD_LENGTH");
        recover();
        CHECK(rast_reserve(&r.dev, 1, &p) == 0, "reserve 1 word");
        *p = RAST_CMD_HDR(RAST_OP_NOP, r.dev.ring_words + 1); /* runs past the end of the ring */
        rast_commit(&r.dev, 1);
        CHECK(rast_kick(&r.dev) == -EIO && rast_error_get(&r.dev, &e) == RAST_STATUS_ERROR_PAST_RING,
              "length past the ring -> PAST_RING");
        recover();
        CHECK(rast_reserve(&r.dev, 1, &p) == 0, "reserve 1 word");
        *p = RAST_CMD_HDR(RAST_OP_NOP, 5); /* only 1 word rung in */
        rast_commit(&r.dev, 1);
        CHECK(rast_kick(&r.dev) == -EIO && rast_error_get(&r.dev, &e) == RAST_STATUS_ERROR_BAD_LENGTH,
              "command longer than the words rung in -> BAD_LENGTH");
        recover();
        mmio_write32(RAST_MODEL_HOST_BASE + RAST_RING_TAIL, r.dev.ring_words + 3);
        CHECK(rast_error_get(&r.dev, &e) == RAST_STATUS_ERROR_TAIL_RANGE, "TAIL >= SIZE -> TAIL_RANGE");
        recover();
        /* Overflow: with the clock stopped a command stays in flight, then TAIL laps it. */
        clock_manual = 1;
        CHECK(rast_reserve(&r.dev, 1, &p) == 0, "reserve 1 word");
        *p = RAST_CMD_HDR(RAST_OP_NOP, 1);
        rast_commit(&r.dev, 1);
        CHECK(rast_kick(&r.dev) == 0, "one NOP in flight");
        for (uint32_t i = 1; i < r.dev.ring_words; i++) {
            r.dev.ring[i] = RAST_CMD_HDR(RAST_OP_NOP, 1);
        }
        mmio_write32(RAST_MODEL_HOST_BASE + RAST_RING_TAIL, 0); /* a full lap: overwrites it */
        CHECK(rast_error_get(&r.dev, &e) == RAST_STATUS_ERROR_RING_OVERFLOW,
              "TAIL over unconsumed commands -> RING_OVERFLOW (%u)", e.code);
        clock_manual = 0;
        recover();
    }
    /* DMA: a framebuffer outside DMA memory. */
    {
        struct rast_fb fb = r.dev.fb;
        struct rast_error e;

        fb.base = 0x1000;
        CHECK(rast_init(&r.dev, r.ring, r.dev.ring_words, &fb) == 0, "init with a non-DMA framebuffer");
        CHECK(setup_draw(&r.dev, v, &r.cfg) == 0 && rast_finish(&r.dev) == -EIO &&
              rast_error_get(&r.dev, &e) == RAST_STATUS_ERROR_DMA, "drawing into it -> DMA");
        fb = r.dev.fb;
        fb.base = dma_addr(r.fb);
        CHECK(rast_init(&r.dev, r.ring, r.dev.ring_words, &fb) == 0 && rast_recover(&r.dev) == 0,
              "back to the real framebuffer");
    }
}

static void
test_timing(void)
{
    uint32_t seq, st;
    uint64_t done;
    uint32_t nop[1] = {RAST_CMD_HDR(RAST_OP_NOP, 1)};

    recover();
    clock_manual = 1;
    now = 1000;
    r.dev.timeout_instr = 2000; /* the host clock advances 1 per access: keep timeouts short */
    CHECK(rast_fence(&r.dev, &seq) == 0, "fence queued at t=1000");
    /* A FENCE costs RAST_CYC_CMD_BASE + 1 fetch cycle: complete at 1003. */
    done = 1000 + RAST_CYC_CMD_BASE + 1;
    st = mmio_read32(RAST_MODEL_HOST_BASE + RAST_STATUS);
    CHECK((st & RAST_STATUS_BUSY) && fence_reg() != seq, "BUSY, fence not reached at t=1000");
    now = done - 1;
    CHECK(fence_reg() != seq && rast_wait_fence(&r.dev, seq) == -ETIMEDOUT,
          "not reached at t=%u: bounded wait times out", (unsigned)now);
    now = done;
    CHECK(fence_reg() == seq && !(mmio_read32(RAST_MODEL_HOST_BASE + RAST_STATUS) & RAST_STATUS_BUSY) &&
          (mmio_read32(RAST_MODEL_HOST_BASE + RAST_IRQ_STATUS) & RAST_IRQ_STATUS_FENCE),
          "reached at t=%u, idle, IRQ FENCE", (unsigned)now);
    /* Back-pressure: with time stopped, a small ring fills up and reserve gives -EAGAIN. */
    {
        int err = 0, n = 0;

        r.dev.timeout_instr = 2000;
        while (n < 1000 && (err = raw(nop, 1)) == 0) {
            n++;
        }
        CHECK(err == -EAGAIN && n == (int)r.dev.ring_words - 1,
              "a full ring with the device stalled: -EAGAIN after %d commands", n);
        CHECK(rast_finish(&r.dev) == -ETIMEDOUT, "finish with the device stalled: -ETIMEDOUT");
        clock_manual = 0; /* time runs again */
        CHECK(raw(nop, 1) == 0 && rast_finish(&r.dev) == 0, "time passes: the ring drains");
        r.dev.timeout_instr = RAST_DEFAULT_TIMEOUT;
    }
    clock_manual = 0;
}

static void
test_wrap(void)
{
    struct rtest big;
    uint32_t crc_small, crc_big;

    /* The same scene through a 64-word ring (NOP padding on every lap) and a large one. */
    CHECK(rtest_open(&r, 64, 48, 64) == 0, "64-word ring");
    CHECK(rtest_scene(&r, RAST_MODE_SERIAL, 200) == 0, "scene through the 64-word ring");
    crc_small = rtest_crc(r.fb, 64 * 48 * 4);
    CHECK(rtest_open(&big, 64, 48, 65536) == 0, "64 Ki-word ring");
    CHECK(rtest_scene(&big, RAST_MODE_SERIAL, 200) == 0, "scene through the big ring");
    crc_big = rtest_crc(big.fb, 64 * 48 * 4);
    CHECK(crc_small == crc_big, "same frame (%08x %08x)", crc_small, crc_big);
}

/* Random words as commands: the device stops or runs, never hangs, never writes outside. */
static void
test_hostile(void)
{
    uint32_t seed = 4242, *guard_lo, *guard_hi;
    int errors = 0, guard_bad = 0;
    const int w = 40, h = 30;

    dma_reset();
    guard_lo = dma_alloc(4096, 64);
    r.fb = dma_alloc((size_t)w * h * 4, 4);
    r.zb = dma_alloc((size_t)w * h * 4, 4);
    guard_hi = dma_alloc(4096, 64);
    r.ring = dma_alloc(4096 * 4, 64);
    for (int i = 0; i < 1024; i++) {
        guard_lo[i] = guard_hi[i] = 0xa5a5a5a5u;
    }
    {
        struct rast_fb fb = {dma_addr(r.fb), (uint32_t)w * 4, RAST_FB_FORMAT_FMT_XRGB8888,
                             (uint32_t)w, (uint32_t)h, dma_addr(r.zb)};

        CHECK(rast_probe(&r.dev, RAST_MODEL_HOST_BASE) == 0 &&
              rast_init(&r.dev, r.ring, 4096, &fb) == 0, "hostile: bring-up with guard zones");
    }
    for (int i = 0; i < 3000; i++) {
        uint32_t c[64];
        uint32_t op = rtest_rand(&seed) % 7, len;

        len = op == RAST_OP_TRI ? RAST_TRI_WORDS : op == RAST_OP_SPAN ? RAST_SPAN_WORDS
            : op == RAST_OP_CLEAR ? RAST_CLEAR_WORDS : 1 + rtest_rand(&seed) % 40;
        for (uint32_t k = 1; k < len; k++) {
            uint32_t x = rtest_rand(&seed);

            c[k] = (rtest_rand(&seed) & 1) ? x : (x & 0x003f003fu); /* often small values */
        }
        if (op == RAST_OP_PIXELS && (rtest_rand(&seed) & 1)) {
            c[RAST_PIXELS_COUNT] = len - RAST_PIXELS_HDR_WORDS;
        }
        if (op == RAST_OP_TRI) {
            c[RAST_TRI_FLAGS] &= RAST_DRAW_MODE_MASK | RAST_DRAW_TL_MASK | RAST_DRAW_ZTEST;
        }
        c[0] = RAST_CMD_HDR(op, len);
        if (raw(c, len) == -EIO) {
            errors++;
            recover();
        }
    }
    CHECK(rast_finish(&r.dev) == 0 || rast_recover(&r.dev) == 0, "hostile: device still answers");
    for (int i = 0; i < 1024; i++) {
        guard_bad += guard_lo[i] != 0xa5a5a5a5u || guard_hi[i] != 0xa5a5a5a5u;
    }
    CHECK(guard_bad == 0, "hostile: 3000 random commands (%d errors), no write outside the buffers",
          errors);
    CHECK(errors > 100 && errors < 3000, "hostile: the mix had both errors and good commands");
}

/* Argument errors of the driver and of setup, and PIXELS runs split over a small ring. */
static void
test_arguments(void)
{
    uint32_t *w, cmd[2] = {RAST_CMD_HDR(RAST_OP_FENCE, 3), 0};
    struct setup_tri t;
    struct setup_cfg cfg = r.cfg;
    struct setup_vertex v[3] = {{0, 0, 0, 1, 1, 1}, {40000, 0, 0, 1, 1, 1}, {0, 160, 0, 1, 1, 1}};
    static uint8_t rgb[3 * 64];
    int ok = 1;

    recover();
    CHECK(rast_reserve(&r.dev, 0, &w) == -EINVAL, "reserve 0 words -> -EINVAL");
    CHECK(rast_reserve(&r.dev, r.dev.ring_words / 2, &w) == -EINVAL,
          "reserve half the ring -> -EINVAL");
    CHECK(rast_submit(&r.dev, cmd, 2) == -EINVAL, "submit with a header length != n -> -EINVAL");
    CHECK(setup_triangle(&t, v, &cfg) == -ERANGE, "setup: vertex beyond Q12.4 -> -ERANGE");
    v[1].x = 160;
    cfg.mode = 3;
    CHECK(setup_triangle(&t, v, &cfg) == -EINVAL, "setup: unknown mode -> -EINVAL");
    cfg.mode = 0;
    cfg.cull = SETUP_CULL_BACK;
    CHECK(setup_triangle(&t, v, &cfg) == SETUP_CULLED, "setup: back face culled when asked");
    cfg.cull = SETUP_CULL_NONE;
    CHECK(setup_emit_pixels(&r.dev, 0, r.w - 2, 3, rgb) == -EINVAL &&
          setup_emit_pixels(&r.dev, r.h, 0, 1, rgb) == -EINVAL &&
          setup_emit_pixels(&r.dev, 0, 0, -1, rgb) == -EINVAL,
          "PIXELS writer: runs outside the framebuffer -> -EINVAL");
    /* A 64-px run through a 64-word ring: split into PIXELS commands of at most 28 px. */
    CHECK(rtest_open(&r, 64, 48, 64) == 0, "64-word ring");
    for (int i = 0; i < 64; i++) {
        rgb[3 * i] = (uint8_t)i, rgb[3 * i + 1] = (uint8_t)(2 * i), rgb[3 * i + 2] = (uint8_t)(3 * i + 1);
    }
    CHECK(setup_emit_pixels(&r.dev, 7, 0, 64, rgb) == 0 && rast_finish(&r.dev) == 0,
          "a 64-px PIXELS run through a 64-word ring");
    for (int i = 0; i < 64; i++) {
        ok &= r.fb[7 * 64 + i] == ((uint32_t)i << 16 | (uint32_t)(2 * i) << 8 | (uint32_t)(3 * i + 1));
    }
    CHECK(ok && r.fb[6 * 64 + 5] == 0 && r.fb[8 * 64 + 5] == 0, "the run is written exactly");
    CHECK(rtest_open(&r, 64, 48, 256) == 0, "back to the 256-word ring");
}

/* RGB565: the same triangles as in XRGB8888, each pixel the truncated 5/6/5 of the other. */
static void
test_rgb565(void)
{
    static uint32_t ref[64 * 48];
    uint16_t *fb16;
    struct rast_fb fb;
    int bad = 0, drawn = 0;

    CHECK(rtest_scene(&r, RAST_MODE_EVENODD, 60) == 0, "XRGB8888 scene");
    memcpy(ref, r.fb, sizeof(ref));
    fb16 = dma_alloc(64 * 48 * 2, 64);
    fb = r.dev.fb;
    fb.base = dma_addr(fb16);
    fb.stride = 64 * 2;
    fb.format = RAST_FB_FORMAT_FMT_RGB565;
    CHECK(fb16 != NULL && rast_init(&r.dev, r.ring, r.dev.ring_words, &fb) == 0, "RGB565 framebuffer");
    CHECK(rtest_scene(&r, RAST_MODE_EVENODD, 60) == 0, "RGB565 scene");
    for (int i = 0; i < 64 * 48; i++) {
        uint32_t c = ref[i];
        uint16_t want = (uint16_t)(((c >> 19) & 0x1f) << 11 | ((c >> 10) & 0x3f) << 5 | ((c >> 3) & 0x1f));

        bad += fb16[i] != want;
        drawn += fb16[i] != fb16[0];
    }
    CHECK(bad == 0 && drawn > 100, "RGB565 frame = truncated XRGB8888 frame (%d differ)", bad);
    CHECK(rtest_open(&r, 64, 48, 256) == 0, "back to XRGB8888");
}

int
main(void)
{
    CHECK(rtest_open(&r, 64, 48, 256) == 0, "bring-up 64x48, 256-word ring");
    test_probe();
    test_arguments();
    test_rgb565();
    test_device_errors();
    test_timing();
    test_wrap();
    test_hostile();
    return check_done();
}
