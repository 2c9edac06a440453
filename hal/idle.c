/*
 * hal/idle.c: wfi until an interrupt or a machine-timer deadline (see hal/idle.h).
 */
#include "hal/idle.h"

#include "hal/bits.h"
#include "hal/mmio.h"

#define MIE_MTIE BIT(7)

/* CLINT (SiFive layout, hart 0): mtimecmp at +0x4000, mtime at +0xBFF8, 64 bits each. */
#define CLINT_MTIMECMP_LO (BOARD_CLINT_BASE + 0x4000u)
#define CLINT_MTIMECMP_HI (BOARD_CLINT_BASE + 0x4004u)
#define CLINT_MTIME_LO    (BOARD_CLINT_BASE + 0xBFF8u)
#define CLINT_MTIME_HI    (BOARD_CLINT_BASE + 0xBFFCu)

static uint64_t slept_cycles;

uint64_t
idle_slept_cycles(void)
{
    return slept_cycles;
}

#if BOARD_CLINT_BASE != 0
_Static_assert(BOARD_MTIME_HZ % 1000000u == 0, "mtime ticks a whole number per microsecond");
_Static_assert(BOARD_CLOCK_HZ % BOARD_MTIME_HZ == 0, "whole CPU cycles per mtime tick");
#define TICKS_PER_US (BOARD_MTIME_HZ / 1000000u)

static uint64_t
mtime(void)
{
    uint32_t hi, lo;

    do {
        hi = mmio_read32(CLINT_MTIME_HI);
        lo = mmio_read32(CLINT_MTIME_LO);
    } while (mmio_read32(CLINT_MTIME_HI) != hi);
    return ((uint64_t)hi << 32) | lo;
}

/* The RISC-V privileged spec's rv32 sequence: no transient compare value below both halves. */
static void
set_mtimecmp(uint64_t t)
{
    mmio_write32(CLINT_MTIMECMP_HI, 0xFFFFFFFFu);
    mmio_write32(CLINT_MTIMECMP_LO, (uint32_t)t);
    mmio_write32(CLINT_MTIMECMP_HI, (uint32_t)(t >> 32));
}

uint32_t
idle_wait_us(uint32_t us)
{
    uint64_t t0 = mtime(), slept;

    if (us > IDLE_MAX_US) {
        us = IDLE_MAX_US;
    }
    set_mtimecmp(t0 + (uint64_t)us * TICKS_PER_US);
    __asm__ volatile("csrs mie, %0" ::"r"(MIE_MTIE) : "memory");
    __asm__ volatile("wfi" ::: "memory");
    __asm__ volatile("csrc mie, %0" ::"r"(MIE_MTIE) : "memory");
    set_mtimecmp(UINT64_MAX); /* the timer stays quiet until the next wait */
    slept = mtime() - t0;
    slept_cycles += slept * (BOARD_CLOCK_HZ / BOARD_MTIME_HZ);
    slept /= TICKS_PER_US;
    return slept > IDLE_MAX_US ? IDLE_MAX_US : (uint32_t)slept;
}
#else
uint32_t
idle_wait_us(uint32_t us)
{
    (void)us;
    return 0; /* no machine timer to bound a sleep: the caller keeps polling */
}
#endif
