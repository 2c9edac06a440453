/*
 * hal/idle.h: sleep with `wfi` until an interrupt or a deadline, so an idle firmware does not
 * spin (on qemu-virt an idle `make run` kept a host core busy).
 *
 * The wake-up deadline is the machine timer (the board's CLINT mtimecmp, BOARD_CLINT_BASE,
 * ticking at BOARD_MTIME_HZ); any enabled interrupt (the UART's RX through the PLIC) wakes it
 * sooner. A board without a CLINT (BOARD_CLINT_BASE 0) does not sleep: idle_wait_us returns 0 at
 * once and the caller polls as before. The cycle counters stop while the core sleeps, so
 * clocks built on them add idle_slept_cycles(). tests/foundation/idle-cpu.sh checks
 * that an idle firmware under QEMU leaves the host's CPU alone; the link tests check that the
 * timers still fire.
 */
#ifndef HAL_IDLE_H
#define HAL_IDLE_H

#include <stdint.h>

/* Sleeps until an interrupt is pending or `us` microseconds (at most IDLE_MAX_US) have passed,
 * and returns the microseconds slept by the machine timer. Call with interrupts disabled
 * (irq_disable) after checking there is no work: a pending interrupt still ends the wait (wfi
 * wakes on any interrupt enabled in mie, whatever mstatus.MIE), and its handler runs at
 * irq_restore, so none is missed between the check and the sleep. The timer interrupt itself is
 * never taken: MTIE is set only around the wfi. */
uint32_t idle_wait_us(uint32_t us);

/* CPU cycles (BOARD_CLOCK_HZ) slept in idle_wait_us since reset: what the cycle counters
 * missed. The link's clock (firmware/main.c) and the rasterizer model's (boards/qemu-virt:
 * the peripheral works on while the core sleeps) add it. */
uint64_t idle_slept_cycles(void);

/* Longest sleep: every wait bounded even if a caller passes more. */
#define IDLE_MAX_US 1000000u

#endif /* HAL_IDLE_H */
