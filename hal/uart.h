/*
 * hal/uart.h: the NS16550A UART (console and link transport).
 *
 * RX is interrupt driven into a ring of UART_RX_RING bytes: the ISR never blocks; bytes that
 * find the ring full are dropped and counted, as are line errors (overrun, parity, framing,
 * break). TX writes to the FIFO, waiting a bounded time for THRE. picolibc's stdin, stdout and
 * stderr are this UART (hal/uart_stdio.c).
 */
#ifndef HAL_UART_H
#define HAL_UART_H

#include <stddef.h>
#include <stdint.h>

#include "hal/bits.h"

/* Holds the link's whole receive window (16 frames of at most 256 wire bytes) during a stall. */
#define UART_RX_RING 4096u

/* Programs 8N1 at baud from BOARD_UART_CLK, enables the RX interrupt. 0 or -EINVAL (a rate more
 * than 2 % off at this clock, hal/uart_rates.h). */
HAL_MUST_CHECK int uart_init(uint32_t baud);

/* Waits until the TX FIFO and shift register are empty, bounded by UART_TX_TIMEOUT_INSTR (2 x
 * 10^6 instructions: 2 ms at qemu-virt's 1 GHz, 20-40 ms on the FPGA boards; a full 16-byte FIFO
 * takes 1.4 ms at 115200, the slowest rate the link switches from). 0 or -ETIMEDOUT. */
int uart_tx_drain(void);

/* Switches to baud (hal/uart_rates.h: within 2 % at BOARD_UART_CLK, else -EINVAL and nothing
 * changes) after draining what is being sent; returns 0, or -ETIMEDOUT when the drain timed out
 * (the rate is switched anyway: the caller's peer is switching too). */
HAL_MUST_CHECK int uart_set_baud(uint32_t baud);

/* Writes one byte; drops it (and counts it) if THRE stays clear past the bounded wait. */
void uart_putc(char c);

/* Writes n bytes, a FIFO's worth per THRE; returns the number written (short on a TX timeout). */
size_t uart_write(const void *buf, size_t n);

/* The same without touching interrupts or the ring: safe from the trap handler. */
void uart_write_polled(const void *buf, size_t n);

/* Copies up to max received bytes out of the RX ring; never blocks. */
size_t uart_read(void *buf, size_t max);

/* Whether the RX ring holds a byte (for an idle check with interrupts disabled, hal/idle.h). */
int uart_rx_ready(void);

/* Counters since uart_init: bytes dropped on a full ring, line errors seen, TX bytes dropped. */
uint32_t uart_rx_overflows(void);
uint32_t uart_rx_errors(void);
uint32_t uart_tx_drops(void);

#endif /* HAL_UART_H */
