/*
 * hal/irq.c: the PLIC and the external-interrupt handler table (see hal/irq.h).
 */
#include "hal/irq.h"

#include <stddef.h>

#include "hal/bits.h"
#include "hal/mmio.h"

#define MSTATUS_MIE BIT(3)
#define MIE_MEIE    BIT(11)

/* PLIC layout (RISC-V PLIC spec; context 0 = hart 0 M-mode). */
#define PLIC_PRIORITY(src) (BOARD_PLIC_BASE + 4u * (src))
#define PLIC_ENABLE0       (BOARD_PLIC_BASE + 0x2000u)
#define PLIC_THRESHOLD0    (BOARD_PLIC_BASE + 0x200000u)
#define PLIC_CLAIM0        (BOARD_PLIC_BASE + 0x200004u)

static irq_handler handlers[IRQ_SOURCES];

void
irq_set_handler(uint32_t source, irq_handler handler)
{
    if (source == 0 || source >= IRQ_SOURCES) {
        return;
    }
    handlers[source] = handler;
    if (BOARD_PLIC_BASE != 0) {
        mmio_write32(PLIC_PRIORITY(source), handler ? 1u : 0u);
        uint32_t en = mmio_read32(PLIC_ENABLE0);
        en = handler ? (en | BIT(source)) : (en & ~BIT(source));
        mmio_write32(PLIC_ENABLE0, en);
        mmio_write32(PLIC_THRESHOLD0, 0);
        __asm__ volatile("csrs mie, %0" ::"r"(MIE_MEIE));
    }
}

void
irq_dispatch(void)
{
    if (BOARD_PLIC_BASE == 0) {
        return;
    }
    /* Claim until the PLIC has nothing pending, so no edge is lost between sources. */
    for (unsigned guard = 0; guard < IRQ_SOURCES; guard++) {
        uint32_t src = mmio_read32(PLIC_CLAIM0);

        if (src == 0) {
            break;
        }
        if (src < IRQ_SOURCES && handlers[src]) {
            handlers[src]();
        }
        mmio_write32(PLIC_CLAIM0, src);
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
