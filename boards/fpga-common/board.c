/*
 * boards/fpga-common/board.c: what the FPGA boards (arty-a7, ulx3s) add to the HAL: board_init()
 * and _exit().
 *
 * board_init has nothing to bring up: the rasterizer, UART and PLIC are the SoC's own, at the
 * addresses in board.mk. _exit is here because their oslib, picolibc's dummyhost, has none
 * (qemu-virt gets one from semihosting). A board has nowhere to return to: the hart parks with
 * interrupts off, the exit code in a0, so a debugger attached later (`halt; reg a0`) can read why
 * the firmware stopped.
 */
#include <stdint.h>

#include "hal/board.h"

void _exit(int code) __attribute__((noreturn));

int
board_init(void)
{
    return 0;
}

void
_exit(int code)
{
    register int32_t a0 __asm__("a0") = code;

    __asm__ volatile("csrci mstatus, 8" ::: "memory"); /* MIE off: nothing wakes the hart */
    for (;;) {
        __asm__ volatile("wfi" : : "r"(a0) : "memory");
    }
}
