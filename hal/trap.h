/*
 * hal/trap.h: the M-mode trap entry and interrupt dispatch shared by every board.
 *
 * hal/trap_entry.S saves the interrupted registers on a dedicated trap stack (mscratch), so a trap
 * taken with a bogus sp is safe, and calls trap_handle(). Interrupts go to the handlers below;
 * load/store access faults go to trap-and-emulate (hal/trap_emu.c) on boards that enable it.
 */
#ifndef HAL_TRAP_H
#define HAL_TRAP_H

#include <stdint.h>

/* Saved registers: x[0] holds minstret at entry (x0 needs no saving), x[2] the interrupted sp. */
struct trap_frame {
    uint32_t x[32];
};

/* Installs the trap vector and the trap stack. Called once by hal_init() before main. */
void trap_init(void);

/* Returns nonzero when the trap was an emulated device access (its cost is then accounted). */
int trap_handle(struct trap_frame *frame);

/* The external-interrupt handler of one PLIC source (one slot per source up to 31). */
typedef void (*trap_irq_handler)(void);
void trap_set_irq_handler(uint32_t source, trap_irq_handler handler);

/* Global interrupt enable (mstatus.MIE); returns the previous state for irq_restore. */
uint32_t irq_disable(void);
void irq_restore(uint32_t state);

/* Ends the program: exit code through the QEMU test finisher where the board has one. */
void board_exit(int code) __attribute__((noreturn));

/* Implemented by hal/trap_emu.c (or its stub): 1 if the access was emulated, else 0. */
int emu_handle(struct trap_frame *frame, uint32_t mcause);
void emu_report_fault(const struct trap_frame *frame, uint32_t mcause);
void emu_account(uint32_t instret);

#endif /* HAL_TRAP_H */
