/*
 * hal/uart_rates.c: the 16550 divisor and rate tables (see uart_rates.h).
 */
#include "hal/uart_rates.h"

uint32_t
uart_rate_divisor(uint32_t clk, uint32_t baud, int32_t *err_ppm)
{
    uint64_t div, made_x1e6;

    if (baud == 0) {
        return 0;
    }
    div = ((uint64_t)clk + 8u * (uint64_t)baud) / (16u * (uint64_t)baud);
    if (div == 0 || div > 0xffffu) {
        return 0;
    }
    /* made - baud, in ppm of baud: (clk / (16 div) - baud) * 10^6 / baud */
    made_x1e6 = (uint64_t)clk * 1000000u / (16u * div);
    *err_ppm = (int32_t)(((int64_t)made_x1e6 - (int64_t)baud * 1000000) / (int64_t)baud);
    return (uint32_t)div;
}

unsigned
uart_rates(uint32_t clk, uint32_t max_baud, uint32_t *out, unsigned cap)
{
    static const uint32_t std[UART_STD_RATES_N] = UART_STD_RATES;
    unsigned n = 0;

    for (unsigned i = 0; i < UART_STD_RATES_N && n < cap; i++) {
        int32_t err = 0;

        if (max_baud != 0 && std[i] > max_baud) {
            break;
        }
        if (uart_rate_divisor(clk, std[i], &err) != 0 && err <= UART_RATE_MAX_ERR_PPM &&
            err >= -UART_RATE_MAX_ERR_PPM) {
            out[n++] = std[i];
        }
    }
    return n;
}
