/*
 * hal/mmio.c: the out-of-line MMIO helpers (repeated FIFO writes, bounded polls). Shared by the
 * target and by host builds with -DHAL_MMIO_MODEL.
 */
#include "hal/mmio.h"

#include <errno.h>

#include "hal/timer.h"

void
mmio_write32_rep(uintptr_t fifo, const uint32_t *src, size_t n)
{
    HAL_FENCE_W_O();
    for (size_t i = 0; i < n; i++) {
        mmio_write32_relaxed(fifo, src[i]); /* same register, in order: no fence between */
    }
}

int
mmio_poll32(uintptr_t addr, uint32_t mask, uint32_t want, uint32_t timeout_instr)
{
    uint64_t deadline = timer_instret64() + timeout_instr;

    while (timer_instret64() < deadline) {
        if ((mmio_read32(addr) & mask) == want) {
            return 0;
        }
    }
    return ((mmio_read32(addr) & mask) == want) ? 0 : -ETIMEDOUT;
}
