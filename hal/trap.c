/*
 * hal/trap.c: trap dispatch (interrupts through the PLIC, access faults to trap-and-emulate,
 * everything else to the fault report) and the board exit.
 */
#include "hal/trap.h"

#include <stddef.h>

#include "hal/bits.h"
#include "hal/mmio.h"

#define MCAUSE_IRQ       BIT(31)
#define IRQ_M_EXTERNAL   11u
#define MSTATUS_MIE      BIT(3)
#define MIE_MEIE         BIT(11)

/* PLIC layout (RISC-V PLIC spec; context 0 = hart 0 M-mode). */
#define PLIC_PRIORITY(src) (BOARD_PLIC_BASE + 4u * (src))
#define PLIC_ENABLE0       (BOARD_PLIC_BASE + 0x2000u)
#define PLIC_THRESHOLD0    (BOARD_PLIC_BASE + 0x200000u)
#define PLIC_CLAIM0        (BOARD_PLIC_BASE + 0x200004u)

/* SiFive test finisher (qemu-virt): 0x3333 | code << 16 exits QEMU with that code. */
#define FINISHER_FAIL    0x3333u

#define IRQ_SOURCES      32u

extern char __trap_stack_top[];
void trap_entry(void);

static trap_irq_handler irq_handlers[IRQ_SOURCES];

void
trap_init(void)
{
    __asm__ volatile("csrw mscratch, %0" ::"r"(__trap_stack_top));
    __asm__ volatile("csrw mtvec, %0" ::"r"((uintptr_t)trap_entry));
}

void
trap_set_irq_handler(uint32_t source, trap_irq_handler handler)
{
    if (source == 0 || source >= IRQ_SOURCES) {
        return;
    }
    irq_handlers[source] = handler;
    if (BOARD_PLIC_BASE != 0) {
        mmio_write32(PLIC_PRIORITY(source), handler ? 1u : 0u);
        uint32_t en = mmio_read32(PLIC_ENABLE0);
        en = handler ? (en | BIT(source)) : (en & ~BIT(source));
        mmio_write32(PLIC_ENABLE0, en);
        mmio_write32(PLIC_THRESHOLD0, 0);
        __asm__ volatile("csrs mie, %0" ::"r"(MIE_MEIE));
    }
}

uint32_t
irq_disable(void)
{
    uint32_t old;

    __asm__ volatile("csrrc %0, mstatus, %1" : "=r"(old) : "r"(MSTATUS_MIE) : "memory");
    return old & MSTATUS_MIE;
}

void
irq_restore(uint32_t state)
{
    if (state & MSTATUS_MIE) {
        __asm__ volatile("csrs mstatus, %0" ::"r"(MSTATUS_MIE) : "memory");
    }
}

static void
external_irq(void)
{
    /* Claim until the PLIC has nothing pending, so no edge is lost between sources. */
    for (unsigned guard = 0; guard < IRQ_SOURCES; guard++) {
        uint32_t src = mmio_read32(PLIC_CLAIM0);

        if (src == 0) {
            break;
        }
        if (src < IRQ_SOURCES && irq_handlers[src]) {
            irq_handlers[src]();
        }
        mmio_write32(PLIC_CLAIM0, src);
    }
}

int
trap_handle(struct trap_frame *frame)
{
    uint32_t mcause;

    __asm__ volatile("csrr %0, mcause" : "=r"(mcause));
    if (mcause & MCAUSE_IRQ) {
        if ((mcause & ~MCAUSE_IRQ) == IRQ_M_EXTERNAL && BOARD_PLIC_BASE != 0) {
            external_irq();
        }
        return 0;
    }
    if (emu_handle(frame, mcause)) {
        return 1;
    }
    emu_report_fault(frame, mcause);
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
