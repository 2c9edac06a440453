/*
 * hal/timer.h: the CPU's 64-bit counters, as the code being measured sees them.
 *
 * On rv32 the counters are read high/low/high until the two high halves agree. Under QEMU with
 * -icount shift=0, minstret and mcycle both count retired instructions exactly (and stop while
 * the core sleeps in wfi: hal/idle.h). The
 * instructions spent in trap-and-emulate (the device model on qemu-virt) are subtracted, so a
 * figure excludes the emulation (docs/DESIGN.md §5). Host builds use a deterministic counter:
 * it advances by one per call, which bounds polls without depending on wall-clock time.
 */
#ifndef HAL_TIMER_H
#define HAL_TIMER_H

#include <stdint.h>

/* Retired instructions since reset, excluding trap-and-emulate work. */
uint64_t timer_instret64(void);

/* The low 32 bits of timer_instret64(), from one counter read: the difference of two is exact
 * for a span of fewer than 2^32 instructions (firmware/app/frame.c: one triangle's draw). */
uint32_t timer_instret32(void);

/* Cycles since reset, excluding trap-and-emulate work (equal to instret under QEMU icount). */
uint64_t timer_cycles64(void);

#endif /* HAL_TIMER_H */
