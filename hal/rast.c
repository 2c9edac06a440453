/*
 * hal/rast.c: driver for the memory-mapped rasterizer (see hal/rast.h).
 *
 * Owns the command ring: the driver writes at dev->tail, the device consumes up to RING_HEAD.
 * One word always stays free, so head == tail means empty. A command never straddles the end
 * of the ring: rast_reserve() pads with a NOP to the end first. The doorbell (RING_TAIL) is an
 * ordered store, so the `fence w,o` in mmio_write32 makes the command words visible first.
 */
#include "hal/rast.h"

#include <errno.h>
#include <stdint.h>

#include "hal/bits.h"
#include "hal/dma.h"
#include "hal/gen/rast_regs.h"
#include "hal/mmio.h"
#include "hal/timer.h"

static uint32_t
rd(const struct rast_dev *dev, uint32_t off)
{
    return mmio_read32(dev->base + off);
}

static void
wr(const struct rast_dev *dev, uint32_t off, uint32_t val)
{
    mmio_write32(dev->base + off, val);
}

static int
halted(const struct rast_dev *dev)
{
    return (rd(dev, RAST_STATUS) & RAST_STATUS_HALTED) != 0;
}

/* Words free for the driver, given the last RING_HEAD read. */
static uint32_t
ring_free(const struct rast_dev *dev)
{
    return (dev->head + dev->ring_words - dev->tail - 1) % dev->ring_words;
}

/* Kicks, then polls RING_HEAD until n words are free. 0, -EAGAIN or -EIO. */
static int
wait_space(struct rast_dev *dev, uint32_t n)
{
    uint64_t start = timer_instret64();
    int err = rast_kick(dev);

    if (err < 0) {
        return err;
    }
    for (;;) {
        dev->head = rd(dev, RAST_RING_HEAD);
        if (ring_free(dev) >= n) {
            return 0;
        }
        if (halted(dev)) {
            return -EIO;
        }
        if (timer_instret64() - start > dev->timeout_instr) {
            return -EAGAIN;
        }
    }
}

static void
program(struct rast_dev *dev)
{
    wr(dev, RAST_CTRL, 0);
    wr(dev, RAST_RING_BASE, dev->ring_bus);
    wr(dev, RAST_RING_SIZE, dev->ring_words);
    wr(dev, RAST_FB_BASE, dev->fb.base);
    wr(dev, RAST_FB_STRIDE, dev->fb.stride);
    wr(dev, RAST_FB_FORMAT, dev->fb.format);
    wr(dev, RAST_FB_WIDTH, dev->fb.width);
    wr(dev, RAST_FB_HEIGHT, dev->fb.height);
    wr(dev, RAST_ZB_BASE, dev->fb.zbase);
    rast_set_scissor(dev, 0, 0, (int)dev->fb.width, (int)dev->fb.height);
    dev->tail = rd(dev, RAST_RING_TAIL);
    dev->head = rd(dev, RAST_RING_HEAD);
    wr(dev, RAST_CTRL, RAST_CTRL_ENABLE);
}

int
rast_probe(struct rast_dev *dev, uintptr_t base)
{
    uint32_t ver;

    *dev = (struct rast_dev){.base = base, .timeout_instr = RAST_DEFAULT_TIMEOUT};
    if (rd(dev, RAST_ID) != RAST_ID_RESET) {
        return -ENODEV;
    }
    ver = rd(dev, RAST_VERSION);
    if (FIELD_GET(RAST_VERSION_MAJOR, ver) != RAST_DRIVER_VERSION_MAJOR ||
        FIELD_GET(RAST_VERSION_MINOR, ver) < RAST_DRIVER_VERSION_MINOR) {
        return -EPROTO;
    }
    dev->caps = rd(dev, RAST_CAPS);
    wr(dev, RAST_CTRL, RAST_CTRL_SOFT_RESET);
    return 0;
}

int
rast_init(struct rast_dev *dev, uint32_t *ring, uint32_t ring_words, const struct rast_fb *fb)
{
    uint32_t bpp = fb->format == RAST_FB_FORMAT_FMT_XRGB8888 ? 4u : 2u;

    if (ring == NULL || ring_words < RAST_RING_MIN_WORDS || ring_words > RAST_RING_SIZE_WORDS ||
        ((uintptr_t)ring & 3u) != 0 || fb->width == 0 || fb->width > 4096 || fb->height == 0 ||
        fb->height > 4096 || (fb->stride & 3u) != 0 || fb->stride < fb->width * bpp ||
        (fb->base & 3u) != 0 || (fb->zbase & 3u) != 0 ||
        !(dev->caps & FIELD_PREP(RAST_CAPS_FORMATS, 1u << fb->format))) {
        return -EINVAL;
    }
    dev->ring = ring;
    dev->ring_bus = dma_addr(ring);
    dev->ring_words = ring_words;
    dev->fb = *fb;
    dev->fence_seq = 0;
    program(dev);
    return 0;
}

void
rast_set_scissor(struct rast_dev *dev, int x0, int y0, int x1, int y1)
{
    wr(dev, RAST_SCISSOR_X, FIELD_PREP(RAST_SCISSOR_X_X0, x0) | FIELD_PREP(RAST_SCISSOR_X_X1, x1));
    wr(dev, RAST_SCISSOR_Y, FIELD_PREP(RAST_SCISSOR_Y_Y0, y0) | FIELD_PREP(RAST_SCISSOR_Y_Y1, y1));
}

int
rast_reserve_slow(struct rast_dev *dev, uint32_t n, uint32_t **out)
{
    uint32_t to_end;
    int err;

    /* A command of n words needs n + 1 free words (one stays empty); padding may add more. */
    if (n == 0 || n > RAST_CMD_MAX_WORDS || n >= dev->ring_words / 2) {
        return -EINVAL;
    }
    to_end = dev->ring_words - dev->tail;
    if (to_end < n) {
        if (ring_free(dev) < to_end) {
            err = wait_space(dev, to_end);
            if (err < 0) {
                return err;
            }
        }
        dev->ring[dev->tail] = RAST_CMD_HDR(RAST_OP_NOP, to_end);
        dev->tail = 0;
    }
    if (ring_free(dev) < n) {
        err = wait_space(dev, n);
        if (err < 0) {
            return err;
        }
    }
    *out = &dev->ring[dev->tail];
    return 0;
}

int
rast_submit(struct rast_dev *dev, const uint32_t *words, uint32_t n)
{
    uint32_t *dst;
    int err;

    if (n == 0 || RAST_CMD_LEN(words[0]) != n) {
        return -EINVAL;
    }
    err = rast_reserve(dev, n, &dst);
    if (err < 0) {
        return err;
    }
    for (uint32_t i = 0; i < n; i++) {
        dst[i] = words[i];
    }
    rast_commit(dev, n);
    return 0;
}

int
rast_kick(struct rast_dev *dev)
{
    wr(dev, RAST_RING_TAIL, dev->tail); /* ordered: fence w,o first */
    return halted(dev) ? -EIO : 0;
}

int
rast_fence(struct rast_dev *dev, uint32_t *seq)
{
    uint32_t *w;
    int err = rast_reserve(dev, RAST_FENCE_WORDS, &w);

    if (err < 0) {
        return err;
    }
    w[0] = RAST_CMD_HDR(RAST_OP_FENCE, RAST_FENCE_WORDS);
    w[1] = ++dev->fence_seq;
    rast_commit(dev, RAST_FENCE_WORDS);
    *seq = dev->fence_seq;
    return rast_kick(dev);
}

int
rast_wait_fence(struct rast_dev *dev, uint32_t seq)
{
    uint64_t start = timer_instret64();

    for (;;) {
        /* Wrap-safe: the fence has passed when FENCE - seq, as a signed difference, is >= 0. */
        if ((int32_t)(rd(dev, RAST_FENCE) - seq) >= 0) {
            return 0;
        }
        if (halted(dev)) {
            return -EIO;
        }
        if (timer_instret64() - start > dev->timeout_instr) {
            return -ETIMEDOUT;
        }
    }
}

int
rast_finish(struct rast_dev *dev)
{
    int err = rast_kick(dev);

    if (err < 0) {
        return err;
    }
    err = mmio_poll32(dev->base + RAST_STATUS, RAST_STATUS_BUSY, 0, dev->timeout_instr);
    if (halted(dev)) {
        return -EIO;
    }
    dev->head = rd(dev, RAST_RING_HEAD);
    return err;
}

uint32_t
rast_error_get(struct rast_dev *dev, struct rast_error *e)
{
    e->code = FIELD_GET(RAST_STATUS_ERROR, rd(dev, RAST_STATUS));
    e->index = rd(dev, RAST_ERR_INDEX);
    e->offset = rd(dev, RAST_ERR_OFFSET);
    return e->code;
}

int
rast_recover(struct rast_dev *dev)
{
    wr(dev, RAST_CTRL, RAST_CTRL_SOFT_RESET);
    if (halted(dev)) {
        return -EIO;
    }
    program(dev);
    return 0;
}

void
rast_perf_read(struct rast_dev *dev, struct rast_perf *p)
{
    p->busy_cycles = rd(dev, RAST_PERF_BUSY);
    p->pixels = rd(dev, RAST_PERF_PIXELS);
    p->zrejected = rd(dev, RAST_PERF_ZREJECT);
    p->commands = rd(dev, RAST_PERF_CMDS);
}
