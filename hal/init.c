/*
 * hal/init.c: what every image needs before main(): the trap vector, the board's own devices
 * (hal/board.h), the console UART and interrupts. Runs as a constructor from picolibc's crt0, so
 * tests and the firmware share it.
 */
#include "hal/board.h"
#include "hal/irq.h"
#include "hal/trap.h"
#include "hal/uart.h"

#define CONSOLE_BAUD 115200u

void hal_init(void) __attribute__((constructor));

void
hal_init(void)
{
    trap_init();
    if (board_init() != 0) {
        board_exit(0x7d); /* the board's devices could not be brought up */
    }
    if (uart_init(CONSOLE_BAUD) != 0) {
        board_exit(0x7e); /* the board's UART clock cannot make the console baud */
    }
    irq_restore(1u << 3); /* mstatus.MIE on: the UART RX interrupt runs from here on */
}
