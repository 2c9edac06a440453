/*
 * host-tools/uartrates/uartrates.c - the line-rate table of a board, from hal/uart_rates.c (the
 * code the firmware runs): `uartrates CLK MAX` prints, as Markdown, every standard rate with the
 * 16550 divisor at UART clock CLK Hz, the rate that divisor makes, its error and whether the
 * firmware offers it (within 2 % and at most MAX, BOARD_UART_MAX_BAUD; 0: none). The tables in
 * boards/<board>/README.md are this output (tests/link/rates-check.sh; `make rates`).
 */
#include <stdio.h>
#include <stdlib.h>

#include "hal/uart_rates.h"

int
main(int argc, char **argv)
{
    static const uint32_t std[UART_STD_RATES_N] = UART_STD_RATES;
    uint32_t clk, max;

    if (argc != 3 || (clk = (uint32_t)strtoul(argv[1], NULL, 0)) == 0) {
        fprintf(stderr, "usage: uartrates CLK_HZ MAX_BAUD  (MAX_BAUD 0: no bridge limit)\n"
                        "prints the 16550 rate table of a board (boards/*/README.md)\n");
        return 2;
    }
    max = (uint32_t)strtoul(argv[2], NULL, 0);
    printf("| Rate | Divisor | Makes | Error | Offered |\n|---|---|---|---|---|\n");
    for (unsigned i = 0; i < UART_STD_RATES_N; i++) {
        int32_t err = 0;
        uint32_t div = uart_rate_divisor(clk, std[i], &err);
        int32_t a = err < 0 ? -err : err;
        const char *why = max != 0 && std[i] > max ? "no (> max)"
                          : div == 0               ? "no (clock too slow)"
                          : a > UART_RATE_MAX_ERR_PPM ? "no (> 2 %)"
                                                      : "yes";

        if (div == 0) {
            printf("| %lu | - | - | - | %s |\n", (unsigned long)std[i], why);
            continue;
        }
        printf("| %lu | %lu | %lu | %c%ld.%02ld %% | %s |\n", (unsigned long)std[i],
               (unsigned long)div, (unsigned long)(clk / (16u * div)), err < 0 ? '-' : '+',
               (long)(a / 10000), (long)(a % 10000 / 100), why);
    }
    return 0;
}
