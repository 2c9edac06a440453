/*
 * hal/trap.h: the M-mode trap entry and dispatch shared by every board, the fault report, and the
 * board exit.
 *
 * hal/trap_entry.S saves the interrupted registers on a dedicated trap stack (mscratch), so a trap
 * taken with a bogus sp is safe, and calls trap_handle(). External interrupts go to the handler
 * table (hal/irq.h); load/store access faults go to trap-and-emulate (hal/trap_emu.h) on boards
 * that enable it; whatever neither takes is a fault, reported here.
 */
#ifndef HAL_TRAP_H
#define HAL_TRAP_H

#include <stdint.h>

#include "hal/trap_frame.h"

/* Installs the trap vector and the trap stack. Called once by hal_init() before main. */
void trap_init(void);

/* Returns nonzero when the trap was an emulated device access (its cost is then accounted). */
int trap_handle(struct trap_frame *frame);

/* What the handler saw when nothing claimed an access (or the instruction was not a load/store). */
struct trap_fault {
    uint32_t mcause;
    uint32_t mepc;
    uint32_t mtval;
};

/*
 * Called on an unclaimed access or any other synchronous exception. Return nonzero to skip the
 * faulting instruction and resume (tests); by default the handler prints the fault on the UART
 * and ends the program with exit code 0x7f (qemu-virt) or halts (boards).
 */
typedef int (*trap_fault_hook)(const struct trap_fault *fault);
void trap_set_fault_hook(trap_fault_hook hook);

/* Ends the program: exit code through the QEMU test finisher where the board has one. */
void board_exit(int code) __attribute__((noreturn));

#endif /* HAL_TRAP_H */
