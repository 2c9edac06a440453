/*
 * tests/foundation/uart_echo.c: answers on the UART. Prints a banner, then answers every line
 * it receives (through the interrupt-driven RX ring) with "echo: <line>", and exits on "quit"
 * or after a bounded idle time. Used by `make demo` until the host tool exists, and by the
 * UART test in tests/foundation/test-scripts.sh.
 */
#include <stdio.h>
#include <string.h>

#include "hal/timer.h"
#include "hal/uart.h"

#define IDLE_LIMIT_INSTR 5000000000ull /* ~5 s of QEMU time without input ends the program */

int
main(void)
{
    char line[128];
    size_t len = 0;
    uint64_t last = timer_instret64();

    printf("rast-fw %s: UART up (RX by interrupt, ring of %u bytes)\n", BOARD_NAME,
           (unsigned)UART_RX_RING);
    while (timer_instret64() - last < IDLE_LIMIT_INSTR) {
        char c;

        if (uart_read(&c, 1) != 1) {
            continue;
        }
        last = timer_instret64();
        if (c == '\r' || c == '\n') {
            line[len] = '\0';
            if (len > 0) {
                printf("echo: %s\n", line);
            }
            if (strcmp(line, "quit") == 0) {
                break;
            }
            len = 0;
        } else if (len + 1 < sizeof(line)) {
            line[len++] = c;
        }
    }
    printf("rx overflows %lu, rx errors %lu\n", (unsigned long)uart_rx_overflows(),
           (unsigned long)uart_rx_errors());
    return 0;
}
