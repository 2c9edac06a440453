/*
 * tests/fuzz/fz_model_ring.c - harness "model_ring": the rasterizer's command stream is
 * untrusted too. A ring of arbitrary 32-bit words (and arbitrary register writes and
 * doorbells) runs on the C model of the rasterizer (model/), whose ring, framebuffer and
 * z buffer are three separate heap blocks at fake bus addresses, each between poisoned canary
 * guards. The model reaches memory only through its map callback, which grants a block only
 * when the whole range lies inside it.
 *
 * Input: a configuration (fb width 1..64, height 1..48, format, stride padding, scissor, ring
 * size 0..271 words, which bases are valid), then the ring words, then operations (op & 3):
 *   0 doorbell: RING_TAIL = u16 % (size + 2)      1 time step u16 cycles
 *   2 register write: offset (u8 % 32) * 4, value u32   3 ring word[u16 % size] = u32
 * (after a write to RING_SIZE the ring invariants below are not checked, after a write to the
 * framebuffer geometry or CTRL (soft reset) the padding is not; canaries and ASan always are).
 * Oracles, besides ASan/UBSan: canaries intact (in the plain replay build too); the stride
 * padding of every framebuffer row never written; a halted model reports an error code, the
 * failing command's offset inside the ring; RING_HEAD stays inside the ring; a run that did
 * not halt consumed exactly up to RING_TAIL; bounded work (libFuzzer's -timeout and the cap of
 * 64 operations of at most 271 words over a 64x48 framebuffer).
 */
#include <stdlib.h>
#include <string.h>

#include "hal/gen/rast_regs.h"
#include "hal/rast_cmd.h"
#include "tests/fuzz/fuzz.h"
#include "model/rast_model.h"

#if defined(__SANITIZE_ADDRESS__)
#define FZ_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define FZ_ASAN 1
#endif
#endif
#ifdef FZ_ASAN
#include <sanitizer/asan_interface.h>
#else
#define ASAN_POISON_MEMORY_REGION(a, n) ((void)(a), (void)(n))
#define ASAN_UNPOISON_MEMORY_REGION(a, n) ((void)(a), (void)(n))
#endif

#define GUARD 64u
#define CANARY 0xA5u

struct region {
    uint32_t bus;
    uint32_t len;
    uint8_t *mem; /* GUARD + len + GUARD bytes */
};

enum { R_RING, R_FB, R_ZB, R_N };
static struct region reg[R_N];
static uint64_t now;

static uint8_t *
region_alloc(struct region *r, uint32_t bus, uint32_t len)
{
    r->bus = bus;
    r->len = len;
    r->mem = malloc(GUARD + len + GUARD);
    FZ_CHECK(r->mem != NULL, "out of memory");
    memset(r->mem, CANARY, GUARD + len + GUARD);
    ASAN_POISON_MEMORY_REGION(r->mem, GUARD);
    ASAN_POISON_MEMORY_REGION(r->mem + GUARD + len, GUARD);
    return r->mem + GUARD;
}

static void
region_free(struct region *r, const char *name)
{
    ASAN_UNPOISON_MEMORY_REGION(r->mem, GUARD);
    ASAN_UNPOISON_MEMORY_REGION(r->mem + GUARD + r->len, GUARD);
    for (uint32_t i = 0; i < GUARD; i++) {
        FZ_CHECK(r->mem[i] == CANARY && r->mem[GUARD + r->len + i] == CANARY,
                 "%s canary %u overwritten", name, i);
    }
    free(r->mem);
    r->mem = NULL;
}

/* The device's IOMMU: the whole of [bus, bus + len) inside one block, or nothing. */
static void *
map(uint32_t bus, uint32_t len)
{
    for (int i = 0; i < R_N; i++) {
        if ((uint64_t)bus >= reg[i].bus && (uint64_t)bus + len <= (uint64_t)reg[i].bus + reg[i].len) {
            return reg[i].mem + GUARD + (bus - reg[i].bus);
        }
    }
    return NULL;
}

static uint64_t
clock_fn(void *ctx)
{
    (void)ctx;
    return now;
}

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static struct rast_model m;
    struct fz_in in = {data, size};
    uint32_t w = fz_u8(&in) % 64u + 1u, h = fz_u8(&in) % 48u + 1u, fmt = fz_u8(&in) % 3u;
    /* FB_STRIDE holds a multiple of 4 (bits 17:2). */
    uint32_t bpp = fmt == 1 ? 2u : 4u, stride = (w * bpp + 3u) / 4u * 4u + (fz_u8(&in) % 4u) * 4u;
    uint32_t sx = fz_u32(&in), sy = fz_u32(&in), words = fz_u16(&in) % 272u;
    uint8_t valid = fz_u8(&in);
    uint32_t *ring;
    uint8_t *fb;
    int resized = 0; /* RING_SIZE rewritten while running: the ring invariants do not apply */
    int refb = 0;    /* framebuffer geometry rewritten: the padding check does not apply */

    ring = (uint32_t *)region_alloc(&reg[R_RING], 0x10000000u, words * 4u);
    fb = region_alloc(&reg[R_FB], 0x20000000u, stride * h);
    region_alloc(&reg[R_ZB], 0x30000000u, w * h * 4u);
    for (uint32_t i = 0; i < words; i++) {
        ring[i] = fz_u32(&in);
    }
    rast_model_init(&m);
    m.map = map;
    rast_model_set_clock(&m, clock_fn, NULL);
    now = 0;
    rast_model_write(&m, RAST_FB_WIDTH, w);
    rast_model_write(&m, RAST_FB_HEIGHT, h);
    rast_model_write(&m, RAST_FB_FORMAT, fmt);
    rast_model_write(&m, RAST_FB_STRIDE, stride);
    rast_model_write(&m, RAST_SCISSOR_X, sx);
    rast_model_write(&m, RAST_SCISSOR_Y, sy);
    /* Mostly valid bases; sometimes off by a word (a block boundary) or arbitrary. */
    rast_model_write(&m, RAST_RING_BASE, (valid & 1u) ? 0x10000000u + 4u * (valid >> 6) : fz_u32(&in));
    rast_model_write(&m, RAST_FB_BASE, (valid & 2u) ? 0x20000000u : fz_u32(&in));
    rast_model_write(&m, RAST_ZB_BASE, (valid & 4u) ? 0x30000000u : fz_u32(&in));
    rast_model_write(&m, RAST_RING_SIZE, (valid & 8u) ? words : fz_u32(&in));
    rast_model_write(&m, RAST_CTRL, RAST_CTRL_ENABLE);
    for (int ops = 0; ops < 64 && in.n > 0; ops++) {
        uint8_t op = fz_u8(&in);

        switch (op & 3u) {
        case 0:
            rast_model_write(&m, RAST_RING_TAIL, fz_u16(&in) % (words + 2u));
            break;
        case 1:
            now += fz_u16(&in);
            break;
        case 2: {
            uint32_t off = (fz_u8(&in) % RAST_MODEL_REGS) * 4u;

            resized |= off == RAST_RING_SIZE;
            refb |= off == RAST_FB_BASE || off == RAST_FB_STRIDE || off == RAST_FB_FORMAT ||
                    off == RAST_FB_WIDTH || off == RAST_FB_HEIGHT || off == RAST_CTRL;
            rast_model_write(&m, off, fz_u32(&in));
            break;
        }
        default:
            if (words > 0) {
                uint32_t i = fz_u16(&in) % words;

                ring[i] = fz_u32(&in);
            }
            break;
        }
        {
            uint32_t st = rast_model_read(&m, RAST_STATUS);
            uint32_t rs = m.regs[RAST_RING_SIZE / 4u];

            if (st & RAST_STATUS_HALTED) {
                FZ_CHECK((st & RAST_STATUS_ERROR) != 0, "halted without an error code");
            } else if (rs >= 16u && !resized && m.regs[RAST_RING_TAIL / 4u] < rs &&
                       (m.regs[RAST_CTRL / 4u] & RAST_CTRL_ENABLE)) {
                FZ_CHECK(m.consumed == m.regs[RAST_RING_TAIL / 4u],
                         "running, consumed %u but tail %u", m.consumed,
                         m.regs[RAST_RING_TAIL / 4u]);
            }
            if (rs >= 16u && !resized) {
                FZ_CHECK(m.regs[RAST_RING_HEAD / 4u] < rs && m.consumed < rs,
                         "head %u consumed %u outside a ring of %u", m.regs[RAST_RING_HEAD / 4u],
                         m.consumed, rs);
            }
            if ((st & RAST_STATUS_HALTED) && rs >= 16u && !resized) {
                FZ_CHECK(m.regs[RAST_ERR_OFFSET / 4u] < rs, "error offset %u, ring %u",
                         m.regs[RAST_ERR_OFFSET / 4u], rs);
            }
        }
    }
    now += 1u << 30;
    (void)rast_model_read(&m, RAST_RING_HEAD);
    for (uint32_t y = 0; y < h && !refb; y++) {
        for (uint32_t b = w * bpp; b < stride; b++) {
            FZ_CHECK(fb[y * stride + b] == CANARY, "stride padding of row %u written", y);
        }
    }
    region_free(&reg[R_RING], "ring");
    region_free(&reg[R_FB], "framebuffer");
    region_free(&reg[R_ZB], "z buffer");
    return 0;
}
