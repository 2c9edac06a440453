/*
 * hal/irq.h: the interrupt controller (the board's PLIC, context 0 = hart 0 M-mode), the table of
 * external-interrupt handlers, one per source, and the global interrupt enable. Drivers register
 * their handler here (hal/uart.c); hal/trap.c calls irq_dispatch() on a machine external
 * interrupt. On a board without a PLIC (BOARD_PLIC_BASE 0) handlers are recorded but never run.
 */
#ifndef HAL_IRQ_H
#define HAL_IRQ_H

#include <stdint.h>

/* Sources 1 .. IRQ_SOURCES - 1 have a slot (source 0 is the PLIC's "none"). */
#define IRQ_SOURCES 32u

typedef void (*irq_handler)(void);

/* Sets (or, with NULL, clears) the handler of one source and enables (disables) it at the PLIC. */
void irq_set_handler(uint32_t source, irq_handler handler);

/* Claims and runs every pending source, bounded by IRQ_SOURCES claims. Called by hal/trap.c. */
void irq_dispatch(void);

/* Global interrupt enable (mstatus.MIE); returns the previous state for irq_restore. */
uint32_t irq_disable(void);
void irq_restore(uint32_t state);

#endif /* HAL_IRQ_H */
