/*
 * hal/timer.c: rv32 counter reads (hi/lo/hi) net of the trap-and-emulate overhead.
 */
#include "hal/timer.h"

#include "hal/trap_emu.h"

#define READ_CSR64(lo, hi, out)                                                                   \
    do {                                                                                          \
        uint32_t h1_, l_, h2_;                                                                    \
        do {                                                                                      \
            __asm__ volatile("csrr %0, " #hi : "=r"(h1_));                                        \
            __asm__ volatile("csrr %0, " #lo : "=r"(l_));                                         \
            __asm__ volatile("csrr %0, " #hi : "=r"(h2_));                                        \
        } while (h1_ != h2_);                                                                     \
        (out) = ((uint64_t)h2_ << 32) | l_;                                                       \
    } while (0)

uint64_t
timer_instret64(void)
{
    uint64_t v;

    READ_CSR64(minstret, minstreth, v);
    return v - emu_overhead_instret();
}

uint32_t
timer_instret32(void)
{
    uint32_t v;

    __asm__ volatile("csrr %0, minstret" : "=r"(v));
    return v - (uint32_t)emu_overhead_instret(); /* mod 2^32: the low half of the difference */
}

uint64_t
timer_cycles64(void)
{
    uint64_t v;

    READ_CSR64(mcycle, mcycleh, v);
    return v - emu_overhead_instret();
}
