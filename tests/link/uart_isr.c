/*
 * tests/link/uart_isr.c - the cost of the UART receive interrupt (hal/uart.c's ISR with the trap
 * entry, the PLIC claim and the dispatch around it), measured in retired instructions under QEMU,
 * for the line-rate budget of boards/arty-a7/README.md "UART".
 *
 * Method: the 16550 in loopback (MCR bit 4: QEMU moves each THR byte straight into the RX FIFO),
 * interrupts off; k bytes are written, the receive interrupt is left time to assert (the FIFO's
 * character timeout), then minstret is read around "interrupts on, off": the difference, less
 * the same with nothing pending (k = 0), is one interrupt that takes k bytes. From k = 1 and
 * k = 16: the per-interrupt and the per-byte cost. The bytes must all arrive in order. Also
 * uart_set_baud's 2 % rule at this board's clock.
 */
#include <errno.h>
#include <stdint.h>

#include "hal/irq.h"
#include "hal/mmio.h"
#include "hal/timer.h"
#include "hal/uart.h"
#include "tests/target/check.h"

#define UART_MCR      4u
#define UART_LSR      5u
#define MCR_LOOP      0x10u
#define MCR_NORMAL    0x0Bu /* DTR, RTS, OUT2: as uart_init leaves it */
#define SETTLE_INSTR  2000000u /* >> 4 character times at QEMU's rate: the timeout interrupt */

/* Instructions retired by "interrupts on, off" with k loopback bytes pending; -1 when the bytes
 * did not all arrive, in order. */
static int64_t
one_interrupt(unsigned k, uint8_t first)
{
    uint8_t got[16];
    uint32_t s = irq_disable();
    uint64_t t0, t1, until;
    size_t n;

    mmio_write8(BOARD_UART_BASE + UART_MCR, MCR_LOOP | MCR_NORMAL);
    for (unsigned i = 0; i < k; i++) {
        mmio_write8(BOARD_UART_BASE, (uint8_t)(first + i));
    }
    until = timer_instret64() + SETTLE_INSTR;
    while (timer_instret64() < until) {
    }
    t0 = timer_instret64();
    irq_restore(s);
    (void)irq_disable();
    t1 = timer_instret64();
    mmio_write8(BOARD_UART_BASE + UART_MCR, MCR_NORMAL);
    irq_restore(s);
    n = uart_read(got, sizeof(got));
    if (n != k) {
        return -1;
    }
    for (unsigned i = 0; i < k; i++) {
        if (got[i] != (uint8_t)(first + i)) {
            return -1;
        }
    }
    return (int64_t)(t1 - t0);
}

int
main(void)
{
    int64_t base, c1, c8, c16, fixed, per_byte;

    base = one_interrupt(0, 0);
    c1 = one_interrupt(1, 0x10);
    c8 = one_interrupt(8, 0x20);
    c16 = one_interrupt(16, 0x40);
    if (!CHECK(base >= 0 && c1 > base && c8 > c1 && c16 > c8,
               "loopback bytes arrive through the ISR, in order (1, 8, 16 bytes: %lld, %lld, "
               "%lld instructions, %lld with none pending)",
               (long long)c1, (long long)c8, (long long)c16, (long long)base)) {
        return check_done();
    }
    per_byte = (c16 - c1) / 15;
    fixed = c1 - base - per_byte;
    /* Bounds: what boards/arty-a7/README.md's budget assumes (an interrupt per 8 bytes at
     * 12 Mbaud leaves 667 cycles of a 100 MHz core; the ISR must be well inside). */
    CHECK(per_byte > 0 && per_byte <= 40,
          "ISR: %lld instructions per byte (<= 40): the loop over LSR, RBR and the ring",
          (long long)per_byte);
    CHECK(fixed > 0 && fixed <= 400,
          "ISR: %lld instructions per interrupt besides (<= 400): trap entry and exit, PLIC "
          "claim and complete, dispatch; an interrupt of 8 bytes costs %lld",
          (long long)fixed, (long long)(c8 - base));
    /* The divisor rule on this board (3.6864 MHz, boards/qemu-virt/README.md's table):
     * 230400 is exact, 460800 would be 50 % slow and is refused, nothing changing. */
    CHECK(uart_set_baud(460800) == -EINVAL && uart_set_baud(230400) == 0 &&
              uart_set_baud(115200) == 0,
          "uart_set_baud: 460800 refused (> 2 %% off at this clock), 230400 and back accepted");
    return check_done();
}
