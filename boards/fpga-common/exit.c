/*
 * boards/fpga-common/exit.c: _exit() for the FPGA boards (arty-a7, ulx3s). Their oslib,
 * picolibc's dummyhost, has no _exit; qemu-virt gets one from semihosting instead.
 *
 * A board has nowhere to return to: the hart parks with interrupts off, the exit code in a0,
 * so a debugger attached later (`halt; reg a0`) can read why the firmware stopped.
 */
#include <stdint.h>

void _exit(int code) __attribute__((noreturn));

void
_exit(int code)
{
    register int32_t a0 __asm__("a0") = code;

    __asm__ volatile("csrci mstatus, 8" ::: "memory"); /* MIE off: nothing wakes the hart */
    for (;;) {
        __asm__ volatile("wfi" : : "r"(a0) : "memory");
    }
}
