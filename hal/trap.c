/*
 * hal/trap.c: trap dispatch (external interrupts to hal/irq.c, access faults to trap-and-emulate,
 * everything else to the fault report), the fault report itself, and the board exit.
 */
#include "hal/trap.h"

#include <stddef.h>
#include <stdio.h>

#include "hal/bits.h"
#include "hal/irq.h"
#include "hal/mmio.h"
#include "hal/trap_emu.h"
#include "hal/uart.h"

#define MCAUSE_IRQ       BIT(31)
#define IRQ_M_EXTERNAL   11u

/* SiFive test finisher (qemu-virt): 0x3333 | code << 16 exits QEMU with that code. */
#define FINISHER_FAIL    0x3333u

extern char __trap_stack_top[];
void trap_entry(void);

static trap_fault_hook fault_hook;

void
trap_init(void)
{
    __asm__ volatile("csrw mscratch, %0" ::"r"(__trap_stack_top));
    __asm__ volatile("csrw mtvec, %0" ::"r"((uintptr_t)trap_entry));
}

void
trap_set_fault_hook(trap_fault_hook hook)
{
    fault_hook = hook;
}

/* The hook may skip the faulting instruction; otherwise the fault is printed and ends the program. */
static void
report_fault(uint32_t mcause)
{
    struct trap_fault f;
    char line[96];
    int n;

    __asm__ volatile("csrr %0, mepc" : "=r"(f.mepc));
    __asm__ volatile("csrr %0, mtval" : "=r"(f.mtval));
    f.mcause = mcause;
    if (fault_hook && fault_hook(&f)) {
        uint32_t len = ((*(const volatile uint16_t *)f.mepc & 3u) == 3u) ? 4u : 2u;

        __asm__ volatile("csrw mepc, %0" ::"r"(f.mepc + len));
        return;
    }
    n = snprintf(line, sizeof(line), "\nFAULT mcause=%lu mepc=0x%08lx mtval=0x%08lx\n",
                 (unsigned long)f.mcause, (unsigned long)f.mepc, (unsigned long)f.mtval);
    uart_write_polled(line, (size_t)n);
    board_exit(0x7f);
}

int
trap_handle(struct trap_frame *frame)
{
    uint32_t mcause;

    __asm__ volatile("csrr %0, mcause" : "=r"(mcause));
    if (mcause & MCAUSE_IRQ) {
        if ((mcause & ~MCAUSE_IRQ) == IRQ_M_EXTERNAL) {
            irq_dispatch();
        }
        return 0;
    }
    if (emu_handle(frame, mcause)) {
        return 1;
    }
    report_fault(mcause);
    return 0;
}

void
board_exit(int code)
{
    if (BOARD_FINISHER_BASE != 0) {
        mmio_write32(BOARD_FINISHER_BASE, FINISHER_FAIL | ((uint32_t)code << 16));
    }
    for (;;) {
        __asm__ volatile("wfi");
    }
}
