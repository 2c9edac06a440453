/*
 * hal/mmio.h: the one seam between code and device registers.
 *
 * Ordered accessors follow Linux's RISC-V readl/writel: a store is preceded by `fence w,o`, so
 * RAM writes (a command ring) are visible before the doorbell; a load is followed by `fence i,r`,
 * so later RAM reads do not pass it. The _relaxed forms have no fences: use them only for
 * back-to-back device accesses, with a comment saying why.
 *
 * With -DHAL_MMIO_MODEL (host builds) every access goes to hal_model_read32/hal_model_write32,
 * which the host program provides (the rasterizer model sits there); the driver source is the
 * same. 8- and 16-bit accesses are then read-modify-write of the containing word.
 */
#ifndef HAL_MMIO_H
#define HAL_MMIO_H

#include <stddef.h>
#include <stdint.h>

#ifdef HAL_MMIO_MODEL
uint32_t hal_model_read32(uintptr_t addr);
void hal_model_write32(uintptr_t addr, uint32_t val);

static inline uint32_t
mmio_read32_relaxed(uintptr_t addr)
{
    return hal_model_read32(addr);
}

static inline void
mmio_write32_relaxed(uintptr_t addr, uint32_t val)
{
    hal_model_write32(addr, val);
}

#define HAL_FENCE_W_O() ((void)0)
#define HAL_FENCE_I_R() ((void)0)
#else
static inline uint32_t
mmio_read32_relaxed(uintptr_t addr)
{
    return *(volatile uint32_t *)addr;
}

static inline void
mmio_write32_relaxed(uintptr_t addr, uint32_t val)
{
    *(volatile uint32_t *)addr = val;
}

#define HAL_FENCE_W_O() __asm__ volatile("fence w,o" ::: "memory")
#define HAL_FENCE_I_R() __asm__ volatile("fence i,r" ::: "memory")
#endif

static inline uint32_t
mmio_read32(uintptr_t addr)
{
    uint32_t val = mmio_read32_relaxed(addr);

    HAL_FENCE_I_R();
    return val;
}

static inline void
mmio_write32(uintptr_t addr, uint32_t val)
{
    HAL_FENCE_W_O();
    mmio_write32_relaxed(addr, val);
}

#ifdef HAL_MMIO_MODEL
static inline uint8_t
mmio_read8(uintptr_t addr)
{
    return (uint8_t)(hal_model_read32(addr & ~(uintptr_t)3) >> (8u * (addr & 3u)));
}

static inline void
mmio_write8(uintptr_t addr, uint8_t val)
{
    uintptr_t word = addr & ~(uintptr_t)3;
    unsigned shift = 8u * (unsigned)(addr & 3u);
    uint32_t old = hal_model_read32(word);

    hal_model_write32(word, (old & ~(0xffu << shift)) | ((uint32_t)val << shift));
}
#else
static inline uint8_t
mmio_read8(uintptr_t addr)
{
    uint8_t val = *(volatile uint8_t *)addr;

    HAL_FENCE_I_R();
    return val;
}

static inline void
mmio_write8(uintptr_t addr, uint8_t val)
{
    HAL_FENCE_W_O();
    *(volatile uint8_t *)addr = val;
}
#endif

/* FIFO push: writes src[0..n) to the same address, in order. Never memcpy to MMIO. */
void mmio_write32_rep(uintptr_t fifo, const uint32_t *src, size_t n);

/*
 * Bounded wait (Linux readl_poll_timeout): returns 0 once (read32(addr) & mask) == want, or
 * -ETIMEDOUT after timeout_instr retired instructions (timer_instret64). The register is read
 * once more after the deadline, so a late change is not reported as a timeout.
 */
int mmio_poll32(uintptr_t addr, uint32_t mask, uint32_t want, uint32_t timeout_instr);

#endif /* HAL_MMIO_H */
