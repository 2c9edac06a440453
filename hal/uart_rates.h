/*
 * hal/uart_rates.h: which line rates a 16550 at a given UART clock can run, and how far off:
 * the divisor is round(clk / (16 baud)) and the rate it makes clk / (16 div). A rate is offered
 * (TLV 11 of HELLO_ACK, firmware/link/baud.h) when that is within UART_RATE_MAX_ERR_PPM of it
 * and it is at most the board's bridge limit (BOARD_UART_MAX_BAUD). Pure integer arithmetic, no
 * registers: the same code makes the per-board tables of boards/<board>/README.md
 * (tests/link/test_baud.c checks them) and programs hal/uart.c.
 */
#ifndef HAL_UART_RATES_H
#define HAL_UART_RATES_H

#include <stdint.h>

/* 8N1 with 16x sampling tolerates about 4.5 % between the two ends together; each end gets
 * 2 % (the FTDI bridges' own rates are within 0.2 % of these). */
#define UART_RATE_MAX_ERR_PPM 20000

/* The standard rates considered, slowest first (the FT231X and FT2232H rates up to 12 Mbaud). */
#define UART_STD_RATES                                                                     \
    {115200u, 230400u, 460800u, 921600u, 1000000u, 1500000u, 2000000u, 3000000u, 4000000u, \
     6000000u, 12000000u}
#define UART_STD_RATES_N 11u

/* The divisor for baud at clk (0 when out of the 16-bit latch's range) and the error of the
 * rate it makes, in parts per million (positive: faster). */
uint32_t uart_rate_divisor(uint32_t clk, uint32_t baud, int32_t *err_ppm);

/* The standard rates within UART_RATE_MAX_ERR_PPM at clk and <= max_baud (0: no limit),
 * slowest first, at most cap of them into out; returns how many. */
unsigned uart_rates(uint32_t clk, uint32_t max_baud, uint32_t *out, unsigned cap);

#endif /* HAL_UART_RATES_H */
