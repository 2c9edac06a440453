/*
 * tests/raster/test_regs.c (host): register-map conformance of the model against the one
 * description (hal/rast_regs.def, read here through the X-macros) and of the generated header
 * against it: reset values, read-only bits, read/write bits, write-1-to-clear bits, write-only
 * bits reading 0, reserved bits, soft reset.
 */
#include <stdio.h>

#include "hal/bits.h"
#include "hal/gen/rast_regs.h"
#include "hal/mmio.h"
#include "hal/rast_cmd.h"
#include "model/rast_model.h"
#include "tests/target/check.h"

enum { RO, RW, W1C, WO };

struct reg {
    const char *name;
    uint32_t off, reset, hdr_reset, ro, rw, w1c, wo;
};

static struct reg regs[64];
static int nregs;

static void
build(void)
{
    struct reg *cur = NULL;

#define RAST_REG(n, o, d)                                                                        \
    cur = &regs[nregs++];                                                                        \
    *cur = (struct reg){#n, o, 0, RAST_##n##_RESET, 0, 0, 0, 0};
#define RAST_FIELD(r, n, msb, lsb, a, rs, d)                                                     \
    cur->reset |= ((uint32_t)(rs) << (lsb)) & GENMASK(msb, lsb);                                 \
    *(a == RO ? &cur->ro : a == RW ? &cur->rw : a == W1C ? &cur->w1c : &cur->wo) |= GENMASK(msb, lsb); \
    CHECK(RAST_##r##_##n == GENMASK(msb, lsb) && RAST_##r##_##n##_SHIFT == (lsb),                \
          "header: mask of " #r "." #n " matches the .def");
#define RAST_VALUE(r, f, n, v, d)                                                                \
    CHECK(RAST_##r##_##f##_##n == (v) && FIELD_MAX(RAST_##r##_##f) >= (v),                      \
          "header: value " #r "." #f "." #n " matches the .def and fits");
#include "hal/rast_regs.def"
#undef RAST_REG
#undef RAST_FIELD
#undef RAST_VALUE
}

static uint32_t
rd(uint32_t off)
{
    return mmio_read32(RAST_MODEL_HOST_BASE + off);
}

static void
wr(uint32_t off, uint32_t v)
{
    mmio_write32(RAST_MODEL_HOST_BASE + off, v);
}

static int
all_at_reset(void)
{
    int bad = 0;

    for (int i = 0; i < nregs; i++) {
        if (rd(regs[i].off) != regs[i].reset) {
            printf("# %s = %08x, reset %08x\n", regs[i].name, rd(regs[i].off), regs[i].reset);
            bad++;
        }
    }
    return bad;
}

int
main(void)
{
    int bad = 0, hdr_bad = 0;

    build();
    rast_model_init(&rast_host_model);
    for (int i = 0; i < nregs; i++) {
        hdr_bad += regs[i].hdr_reset != regs[i].reset;
        CHECK((regs[i].ro & regs[i].rw) == 0 && (regs[i].rw & regs[i].w1c) == 0 &&
              (regs[i].ro & regs[i].w1c) == 0 && (regs[i].wo & (regs[i].ro | regs[i].rw)) == 0,
              "%s: fields do not overlap", regs[i].name);
        for (int j = 0; j < i; j++) {
            bad += regs[j].off == regs[i].off;
        }
    }
    CHECK(bad == 0 && hdr_bad == 0, "%d registers, distinct offsets, header reset values match",
          nregs);
    CHECK(all_at_reset() == 0, "every register reads its reset value after power-on");
    CHECK(rd(RAST_ID) == 0x52415354u && FIELD_GET(RAST_VERSION_MAJOR, rd(RAST_VERSION)) == 1,
          "ID is 'RAST', VERSION.MAJOR is 1");

    /* All ones, then all zeros, to every register (not SOFT_RESET, not ENABLE: tested below). */
    for (int pass = 0; pass < 2; pass++) {
        bad = 0;
        for (int i = 0; i < nregs; i++) {
            uint32_t pat = pass == 0 ? ~(regs[i].wo | (regs[i].off == RAST_CTRL ? RAST_CTRL_ENABLE : 0)) : 0;
            uint32_t before = rd(regs[i].off), want;

            wr(regs[i].off, pat);
            want = (before & (regs[i].ro | regs[i].w1c) & ~(pat & regs[i].w1c)) | (pat & regs[i].rw);
            if (rd(regs[i].off) != want) {
                printf("# %s: wrote %08x, read %08x, want %08x\n", regs[i].name, pat,
                       rd(regs[i].off), want);
                bad++;
            }
        }
        CHECK(bad == 0, "writing %s: RO bits keep their value, RW bits take it, reserved read 0",
              pass == 0 ? "all ones" : "all zeros");
    }
    wr(RAST_CTRL, RAST_CTRL_SOFT_RESET);
    CHECK(all_at_reset() == 0, "SOFT_RESET restores every reset value");
    CHECK((rd(RAST_CTRL) & RAST_CTRL_SOFT_RESET) == 0, "CTRL.SOFT_RESET (wo) reads 0");
    wr(RAST_CTRL, RAST_CTRL_ENABLE);
    CHECK(rd(RAST_CTRL) == RAST_CTRL_ENABLE, "CTRL.ENABLE is read/write");

    /* W1C: raise ERROR (TAIL beyond the ring) and FENCE/IDLE (a fence in the host arena). */
    wr(RAST_RING_SIZE, 64);
    wr(RAST_RING_TAIL, 100 & 63); /* ring base 0 is not DMA memory: DMA error, IRQ ERROR */
    CHECK(FIELD_GET(RAST_STATUS_ERROR, rd(RAST_STATUS)) == RAST_STATUS_ERROR_DMA &&
          (rd(RAST_IRQ_STATUS) & RAST_IRQ_STATUS_ERROR), "an error sets STATUS.ERROR and IRQ ERROR");
    rast_host_model.regs[RAST_IRQ_STATUS / 4] |= RAST_IRQ_STATUS_FENCE | RAST_IRQ_STATUS_IDLE;
    wr(RAST_IRQ_STATUS, 0);
    CHECK(rd(RAST_IRQ_STATUS) == (RAST_IRQ_STATUS_ERROR | RAST_IRQ_STATUS_FENCE | RAST_IRQ_STATUS_IDLE),
          "writing 0 to IRQ_STATUS clears nothing");
    wr(RAST_IRQ_STATUS, RAST_IRQ_STATUS_FENCE);
    CHECK(rd(RAST_IRQ_STATUS) == (RAST_IRQ_STATUS_ERROR | RAST_IRQ_STATUS_IDLE),
          "writing 1 clears exactly that bit");
    wr(RAST_IRQ_STATUS, ~0u);
    CHECK(rd(RAST_IRQ_STATUS) == 0, "writing all ones clears all");
    CHECK(rd(RAST_STATUS) & RAST_STATUS_HALTED, "the error state stays until SOFT_RESET");
    CHECK(rd(RAST_ID + 1) == 0 && rd(0xfc) == 0, "unaligned and unmapped offsets read 0");
    wr(RAST_CTRL, RAST_CTRL_SOFT_RESET);
    CHECK(all_at_reset() == 0, "SOFT_RESET clears the error");
    return check_done();
}
