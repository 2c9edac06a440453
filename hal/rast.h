/*
 * hal/rast.h: driver for the memory-mapped rasterizer (registers: hal/rast_regs.def, generated
 * header hal/gen/rast_regs.h; command layout: hal/rast_cmd.h).
 *
 * Owns the command ring (free space, wrap by NOP padding, doorbell after a fence), fences,
 * bounded waits and error reporting. Knows nothing about shading: firmware/setup fills the
 * commands. The same source runs on a board, on qemu-virt (trap-and-emulate: the board's init,
 * boards/qemu-virt/board.c, attaches the model of model/ before main) and on the host
 * (-DHAL_MMIO_MODEL, the model behind hal_model_read32/write32). It never calls the model.
 *
 * Every wait is bounded by dev->timeout_instr retired instructions (timer_instret64).
 * Errors are negative errno values:
 *   -ENODEV   ID register is not RAST_ID_RESET (no device)
 *   -EPROTO   VERSION.MAJOR differs from the one this driver was built for
 *   -EINVAL   bad argument (ring too small or misaligned, bad format, command too long)
 *   -EAGAIN   the ring did not drain within the timeout
 *   -ETIMEDOUT a fence or idle wait did not complete within the timeout
 *   -EIO      the device stopped on a bad command: see rast_error_get()
 */
#ifndef HAL_RAST_H
#define HAL_RAST_H

#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>

#include "hal/bits.h"
#include "hal/rast_cmd.h"

#define RAST_DRIVER_VERSION_MAJOR 1u
/* the least MINOR the driver needs: 1.1's z-tested PIXELS command (firmware/setup emits it) */
#define RAST_DRIVER_VERSION_MINOR 1u
#define RAST_RING_MIN_WORDS       64u
#define RAST_DEFAULT_TIMEOUT      50000000u /* instructions; a full 640x480 frame is far less */

struct rast_fb {
    uint32_t base;     /* bus address (dma_addr()) of the colour buffer */
    uint32_t stride;   /* bytes per row */
    uint32_t format;   /* RAST_FB_FORMAT_FMT_XRGB8888 or _RGB565 */
    uint32_t width, height;
    uint32_t zbase;    /* bus address of the z buffer (width * 4 bytes per row), 0 if none */
};

struct rast_dev {
    uintptr_t base;           /* MMIO base */
    uint32_t *ring;           /* CPU view of the ring */
    uint32_t ring_bus;        /* its bus address */
    uint32_t ring_words;
    uint32_t tail;            /* next word the driver writes (not yet visible before a kick) */
    uint32_t head;            /* last RING_HEAD read */
    uint32_t fence_seq;       /* last fence value queued */
    uint32_t timeout_instr;   /* bound for every wait */
    uint32_t caps;            /* CAPS register, read at probe */
    struct rast_fb fb;
};

struct rast_error {
    uint32_t code;    /* RAST_STATUS_ERROR_* value (0: none) */
    uint32_t index;   /* ERR_INDEX: number of the failing command since reset (0-based) */
    uint32_t offset;  /* ERR_OFFSET: its ring word offset */
};

/* Checks ID and VERSION at base and soft-resets the device. 0, -ENODEV or -EPROTO. */
int rast_probe(struct rast_dev *dev, uintptr_t base) HAL_MUST_CHECK;

/*
 * Programs the ring (ring[ring_words], DMA memory: see hal/dma.h; ring_words >= 64) and the
 * framebuffer, sets the scissor to the whole framebuffer and enables the device.
 * 0 or -EINVAL.
 */
int rast_init(struct rast_dev *dev, uint32_t *ring, uint32_t ring_words,
              const struct rast_fb *fb) HAL_MUST_CHECK;

/* Sets the scissor to [x0, x1) x [y0, y1) (clamped by the device to the framebuffer). */
void rast_set_scissor(struct rast_dev *dev, int x0, int y0, int x1, int y1);

/*
 * Reserves n contiguous words in the ring and returns them in *out; the caller writes one whole
 * command there and calls rast_commit(dev, n). Pads with a NOP when the end of the ring is near,
 * kicks and waits (bounded) when the ring is full. 0, -EINVAL (n == 0 or n too large for the
 * ring), -EAGAIN, -EIO. rast_reserve() inlines the common case (space before the end, free by
 * the last RING_HEAD read); rast_reserve_slow() is the complete path.
 */
int rast_reserve_slow(struct rast_dev *dev, uint32_t n, uint32_t **out) HAL_MUST_CHECK;

/* rast_reserve()'s fast path alone: the n words at dev->ring[dev->tail] fit before the end and
 * are free by the last RING_HEAD read (callers that keep the slow path out of line use it). */
static inline bool
rast_reserve_fits(const struct rast_dev *dev, uint32_t n)
{
    return n != 0 && n < dev->ring_words / 2 && dev->tail + n <= dev->ring_words &&
           (dev->head + dev->ring_words - dev->tail - 1) % dev->ring_words >= n;
}

static inline HAL_MUST_CHECK int
rast_reserve(struct rast_dev *dev, uint32_t n, uint32_t **out)
{
    if (rast_reserve_fits(dev, n)) {
        *out = &dev->ring[dev->tail];
        return 0;
    }
    return rast_reserve_slow(dev, n, out);
}

static inline void
rast_commit(struct rast_dev *dev, uint32_t n)
{
    dev->tail += n;
    if (dev->tail >= dev->ring_words) {
        dev->tail -= dev->ring_words;
    }
}

/* Copies one complete command (words[0] is its header) into the ring. */
int rast_submit(struct rast_dev *dev, const uint32_t *words, uint32_t n) HAL_MUST_CHECK;

/* Doorbell: makes every committed command visible (fence w,o, then RING_TAIL). 0 or -EIO. */
int rast_kick(struct rast_dev *dev) HAL_MUST_CHECK;

/* Queues a FENCE with the next sequence value (returned in *seq) and kicks. */
int rast_fence(struct rast_dev *dev, uint32_t *seq) HAL_MUST_CHECK;

/* Waits until the FENCE register reaches seq (wrap-safe). 0, -ETIMEDOUT or -EIO. */
int rast_wait_fence(struct rast_dev *dev, uint32_t seq) HAL_MUST_CHECK;

/* Kicks, then waits until the device is idle (STATUS.BUSY clear). 0, -ETIMEDOUT or -EIO. */
int rast_finish(struct rast_dev *dev) HAL_MUST_CHECK;

/* Reads the error state; returns e->code (0 when the device runs normally). */
uint32_t rast_error_get(struct rast_dev *dev, struct rast_error *e);

/* Clears an error: soft reset, then reprograms ring and framebuffer. Queued work is lost. */
int rast_recover(struct rast_dev *dev) HAL_MUST_CHECK;

/* Performance counters (PERF_*): modelled busy cycles, pixels written, z-rejected, commands. */
struct rast_perf {
    uint32_t busy_cycles, pixels, zrejected, commands;
};
void rast_perf_read(struct rast_dev *dev, struct rast_perf *p);

#endif /* HAL_RAST_H */
