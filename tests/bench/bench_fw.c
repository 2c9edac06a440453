/*
 * tests/bench/bench_fw.c - the bench's firmware image for qemu-virt
 * (build/qemu-virt/tests/bench_fw.elf). Integer only, like all firmware.
 *
 * Renders the scene blob that QEMU's loader put at BENCH_BLOB_ADDR (host-tools/bench/blob.h)
 * once per run (method, BRDF, n, traversal mode) with the real kernels (firmware/shade), setup
 * (firmware/setup), driver (hal/rast) and the rasterizer model (model/, reached by
 * trap-and-emulate), and writes the framebuffers and counters to the results file through
 * semihosting. Each run renders the frame twice, identically: the first pass measures the
 * frame with nothing else in it (cpu_instr, frame_cycles, PERF counters), the second measures
 * each shade_triangle call (tri_instr). Under -icount shift=0 every number is deterministic.
 *
 * Exit code (QEMU's, through semihosting): 0, or 1 when the blob is missing or bad, the
 * device cannot be set up, or the results cannot be written.
 */
#include <errno.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "firmware/setup/setup.h"
#include "firmware/shade/light_cache.h"
#include "firmware/shade/shade.h"
#include "hal/dma.h"
#include "hal/gen/rast_regs.h"
#include "hal/rast.h"
#include "hal/timer.h"
#include "host-tools/bench/blob.h"

#define RING_WORDS   (64u * 1024u)
#define WAIT_INSTR   400000000u /* bound of any wait: far above the largest bench frame */

struct bench {
    const struct bench_blob_hdr *hdr;
    const struct bench_blob_run *runs;
    const struct bench_blob_tri *tris;
    struct rast_dev dev;
    uint32_t *fb;
    uint32_t *tri_instr;
    uint8_t *rgb;
    uint32_t ovh;                   /* instructions of one timer_instret64() read */
    FILE *out;
};

/* ---- the blob ---- */

static int
blob_check(struct bench *b)
{
    const struct bench_blob_hdr *h = (const void *)(uintptr_t)BENCH_BLOB_ADDR;
    uint64_t end;

    if (h->magic != BENCH_BLOB_MAGIC || h->version != BENCH_BLOB_VERSION) {
        printf("bench_fw: no scene blob at 0x%08x (load one with -device loader)\n",
               (unsigned)BENCH_BLOB_ADDR);
        return -EINVAL;
    }
    end = (uint64_t)h->tris_off + (uint64_t)h->n_tris * sizeof(struct bench_blob_tri);
    if (h->total_bytes > BENCH_BLOB_MAX || end != h->total_bytes || h->n_runs > BENCH_MAX_RUNS ||
        h->runs_off != sizeof(*h) ||
        h->tris_off != sizeof(*h) + h->n_runs * sizeof(struct bench_blob_run) || h->width < 1 ||
        h->width > BENCH_MAX_DIM || h->height < 1 || h->height > BENCH_MAX_DIM ||
        memchr(h->out_path, 0, sizeof(h->out_path)) == NULL) {
        printf("bench_fw: malformed scene blob\n");
        return -EINVAL;
    }
    b->hdr = h;
    b->runs = (const void *)((const uint8_t *)h + h->runs_off);
    b->tris = (const void *)((const uint8_t *)h + h->tris_off);
    return 0;
}

static void
vertex_of(const struct bench_blob_vertex *bv, struct shade_vertex *v)
{
    int c;

    v->x = bv->x;
    v->y = bv->y;
    v->z = bv->z;
    for (c = 0; c < 3; c++) {
        v->n[c] = (q1_14_t)bv->n[c];
        v->rgb[c] = (uint8_t)(bv->rgb >> (16 - 8 * c));
    }
}

/* ---- the device ---- */

static int
device_init(struct bench *b)
{
    const struct bench_blob_hdr *h = b->hdr;
    uint32_t px = h->width * h->height;
    struct rast_fb fb;
    uint32_t *ring;
    int err;

    err = rast_probe(&b->dev, BOARD_RAST_BASE);
    if (err != 0) {
        printf("bench_fw: rast_probe: %d\n", err);
        return err;
    }
    ring = dma_alloc(RING_WORDS * 4, 64);
    b->fb = dma_alloc(px * 4, 64);
    fb.zbase = 0;
    {
        uint32_t *z = dma_alloc(px * 4, 64);

        fb.zbase = z != NULL ? dma_addr(z) : 0;
        if (z == NULL) {
            b->fb = NULL;
        }
    }
    if (ring == NULL || b->fb == NULL) {
        printf("bench_fw: DMA pool too small for %ux%u\n", (unsigned)h->width,
               (unsigned)h->height);
        return -ENOMEM;
    }
    fb.base = dma_addr(b->fb);
    fb.stride = h->width * 4;
    fb.format = RAST_FB_FORMAT_FMT_XRGB8888;
    fb.width = h->width;
    fb.height = h->height;
    err = rast_init(&b->dev, ring, RING_WORDS, &fb);
    if (err != 0) {
        printf("bench_fw: rast_init: %d\n", err);
        return err;
    }
    b->dev.timeout_instr = WAIT_INSTR;
    return 0;
}

static int
clear(struct bench *b)
{
    uint32_t cmd[RAST_CLEAR_WORDS];
    int err;

    cmd[0] = RAST_CMD_HDR(RAST_OP_CLEAR, RAST_CLEAR_WORDS);
    cmd[1] = b->hdr->clear_rgb;
    cmd[2] = RAST_Z_MAX;
    cmd[3] = RAST_CLEAR_COLOR_BIT | RAST_CLEAR_DEPTH_BIT;
    err = rast_submit(&b->dev, cmd, RAST_CLEAR_WORDS);
    if (err == 0) {
        err = rast_finish(&b->dev);
    }
    return err;
}

/* ---- one run ---- */

struct frame {
    struct shade_ctx ctx;
    struct shade_material mat;
    struct setup_cfg cfg;
};

static int
frame_setup(struct bench *b, const struct bench_blob_run *run, struct frame *fr)
{
    const struct bench_blob_hdr *h = b->hdr;
    struct shade_material_params p;
    int err, c;

    shade_ctx_init(&fr->ctx);
    fr->ctx.method = (enum shade_method)run->method;
    fr->ctx.brdf = (enum shade_brdf)run->brdf;
    err = shade_light_set(&fr->ctx.light, h->light);
    if (err != 0) {
        return err;
    }
    for (c = 0; c < 3; c++) {
        p.rgb[c] = (uint8_t)(h->rgb >> (16 - 8 * c));
    }
    p.ka = h->ka_q16;
    p.kd = h->kd_q16;
    p.ks = h->ks_q16;
    p.n = run->n_q16;
    err = shade_material_prepare(&fr->mat, &p);
    if (err != 0) {
        return err;
    }
    fr->cfg.scissor.x0 = 0;
    fr->cfg.scissor.y0 = 0;
    fr->cfg.scissor.x1 = (int16_t)h->width;
    fr->cfg.scissor.y1 = (int16_t)h->height;
    fr->cfg.cull = (h->flags & BENCH_RUN_CULL_BACK) ? SETUP_CULL_BACK : SETUP_CULL_NONE;
    fr->cfg.mode = run->mode;
    fr->cfg.zflags = RAST_DRAW_ZTEST | RAST_DRAW_ZWRITE;
    return 0;
}

/* Renders every triangle; with probes, tri_instr[t] receives each call's instructions. */
static int
frame_draw(struct bench *b, struct frame *fr, int probes, uint32_t *culled)
{
    uint32_t t;

    *culled = 0;
    light_cache_clear(); /* both passes light the frame's vertices from cold */
    for (t = 0; t < b->hdr->n_tris; t++) {
        struct shade_vertex v[3];
        uint64_t t0 = 0;
        int k, err;

        for (k = 0; k < 3; k++) {
            vertex_of(&b->tris[t].v[k], &v[k]);
        }
        if (probes) {
            t0 = timer_instret64();
        }
        err = shade_triangle(&fr->ctx, &fr->mat, v, &b->dev, &fr->cfg);
        if (probes) {
            b->tri_instr[t] = (uint32_t)(timer_instret64() - t0 - b->ovh);
        }
        if (err != 0) {
            return err;
        }
        *culled += fr->ctx.last.culled;
    }
    return 0;
}

static int
run_one(struct bench *b, const struct bench_blob_run *run, struct bench_res_run *rr)
{
    struct frame fr;
    struct rast_perf p0, p1;
    uint64_t c0, c1;
    uint32_t seq, culled;
    int err;

    memset(rr, 0, sizeof(*rr));
    rr->method = run->method;
    rr->brdf = run->brdf;
    rr->n_q16 = run->n_q16;
    rr->mode = run->mode;
    rr->instr_overhead = b->ovh;
    err = frame_setup(b, run, &fr);
    if (err == 0) {
        err = clear(b);
    }
    if (err != 0) {
        return err;
    }
    /* Pass 1: the frame alone. */
    rast_perf_read(&b->dev, &p0);
    c0 = timer_instret64();
    err = frame_draw(b, &fr, 0, &culled);
    if (err == 0) {
        err = rast_fence(&b->dev, &seq);
    }
    c1 = timer_instret64();
    if (err == 0) {
        err = rast_wait_fence(&b->dev, seq);
    }
    /* The model's clock is timer_instret64() (CPI = 1): the fence becomes visible once the CPU
     * has retired as many instructions as the modelled completion time, so this is the
     * overlap-aware frame length, to within one poll iteration. */
    rr->frame_cycles = timer_instret64() - c0 - b->ovh;
    rr->cpu_instr = c1 - c0 - b->ovh;
    rast_perf_read(&b->dev, &p1);
    rr->raster_cycles = p1.busy_cycles - p0.busy_cycles;
    rr->rast_pixels = p1.pixels - p0.pixels;
    rr->rast_cmds = p1.commands - p0.commands;
    rr->exact_evals = fr.ctx.total.exact_evals;
    rr->cpu_pixels = fr.ctx.total.cpu_pixels;
    rr->tris_culled = culled;
    {
        int m;

        for (m = 0; m < SHADE_METHOD_COUNT && m < 12; m++) {
            rr->by_method[m] = fr.ctx.total.by_method[m];
        }
    }
    if (err != 0) {
        return err;
    }
    /* Pass 2: the same frame again with a probe around every triangle. */
    err = frame_setup(b, run, &fr);
    if (err == 0) {
        err = clear(b);
    }
    if (err == 0) {
        err = frame_draw(b, &fr, 1, &culled);
    }
    if (err == 0) {
        err = rast_finish(&b->dev);
    }
    return err;
}

static int
write_run(struct bench *b, const struct bench_res_run *rr)
{
    uint32_t px = b->hdr->width * b->hdr->height, k;

    for (k = 0; k < px; k++) {
        uint32_t v = b->fb[k];

        b->rgb[3 * k + 0] = (uint8_t)(v >> 16);
        b->rgb[3 * k + 1] = (uint8_t)(v >> 8);
        b->rgb[3 * k + 2] = (uint8_t)v;
    }
    if (fwrite(rr, sizeof(*rr), 1, b->out) != 1 ||
        fwrite(b->tri_instr, 4, b->hdr->n_tris, b->out) != b->hdr->n_tris ||
        fwrite(b->rgb, 3, px, b->out) != px) {
        return -EIO;
    }
    return 0;
}

static struct bench bench;

int
main(void)
{
    struct bench *b = &bench;
    struct bench_res_hdr rh;
    uint32_t r;
    uint64_t t0;
    int err;

    if (blob_check(b) != 0 || device_init(b) != 0) {
        return 1;
    }
    b->tri_instr = dma_alloc(b->hdr->n_tris * 4 + 4, 4);
    b->rgb = dma_alloc(b->hdr->width * b->hdr->height * 3, 4);
    if (b->tri_instr == NULL || b->rgb == NULL) {
        printf("bench_fw: DMA pool too small for the results\n");
        return 1;
    }
    t0 = timer_instret64();
    b->ovh = (uint32_t)(timer_instret64() - t0);
    b->out = fopen(b->hdr->out_path, "wb");
    if (b->out == NULL) {
        printf("bench_fw: cannot create %s\n", b->hdr->out_path);
        return 1;
    }
    memset(&rh, 0, sizeof(rh));
    rh.magic = BENCH_RES_MAGIC;
    rh.version = BENCH_BLOB_VERSION;
    rh.n_runs = b->hdr->n_runs;
    rh.n_tris = b->hdr->n_tris;
    rh.width = b->hdr->width;
    rh.height = b->hdr->height;
    err = fwrite(&rh, sizeof(rh), 1, b->out) == 1 ? 0 : -EIO;
    for (r = 0; r < b->hdr->n_runs && err == 0; r++) {
        struct bench_res_run rr;
        int st = run_one(b, &b->runs[r], &rr);

        rr.status = st;
        if (st != 0) {
            /* Keep going: the row shows the failure; the device is reset for the next run. */
            printf("bench_fw: run %u (method %u) failed: %d\n", (unsigned)r,
                   (unsigned)b->runs[r].method, st);
            if (rast_recover(&b->dev) != 0) {
                err = -EIO;
            }
        }
        if (err == 0) {
            err = write_run(b, &rr);
        }
    }
    if (fclose(b->out) != 0 && err == 0) {
        err = -EIO;
    }
    if (err != 0) {
        printf("bench_fw: stopped: %d\n", err);
        return 1;
    }
    printf("bench_fw: %u runs of %u triangles written to %s\n", (unsigned)b->hdr->n_runs,
           (unsigned)b->hdr->n_tris, b->hdr->out_path);
    return 0;
}
