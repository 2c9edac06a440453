/*
 * firmware/main.c - the firmware: UART bytes -> the command handler (firmware/app/app.c,
 * which owns the link, the scene and the frames) -> UART bytes, forever.
 *
 * The UART RX interrupt fills hal/uart's ring; this loop drains it, lets the handler run and
 * writes whatever frames it produces. At boot the rasterizer's ID/VERSION are checked
 * (frame_init); a missing or incompatible rasterizer does not stop the link: HELLO_ACK reports
 * what was found and every frame then answers FRAME_RESULT(RAST_ERROR). Nothing here blocks
 * without a bound (uart_write waits a bounded time per byte; the handler's waits are bounded).
 *
 * With nothing received, nothing to send and no timer due, the loop sleeps in wfi (hal/idle.h)
 * until the UART's RX interrupt or the link's next timer (at most 1 s): an idle firmware no
 * longer spins. The cycle counter stops while the core sleeps, so the link's clock is the cycle
 * counter plus the time slept (and so is the rasterizer model's on qemu-virt: it works on
 * while the core sleeps). FRAME_RESULT's counts are instructions retired, which a sleep does
 * not touch.
 */
#include <errno.h>
#include <stdint.h>

#include "firmware/app/app.h"
#include "firmware/app/frame.h"
#include "hal/idle.h"
#include "hal/irq.h"
#include "hal/rtc.h"
#include "hal/timer.h"
#include "hal/uart.h"
#include "hal/uart_rates.h"

#ifndef FW_BAUD
#define FW_BAUD 115200u
#endif

/* The link's time base in cycles per microsecond. Under QEMU with -icount shift=0 one
 * instruction is one nanosecond of virtual time, so qemu-virt passes 1000 (firmware/app/app.mk);
 * on a board it is the CPU clock. */
#ifndef FW_CYCLES_PER_US
#define FW_CYCLES_PER_US (BOARD_CLOCK_HZ / 1000000u)
#endif

#ifndef FW_ID
#define FW_ID "trilink-fw"
#endif

static struct app app;

/* The cycle counter stops while the core sleeps: the time slept is added. */
static uint32_t
now_us(void)
{
    return (uint32_t)((timer_cycles64() + idle_slept_cycles()) / FW_CYCLES_PER_US);
}

/* Sleep until a byte arrives or the link's next timer, unless there is work now. Interrupts
 * are off across the check and the wfi, so a byte that lands in between still wakes it. */
static void
idle(void)
{
    uint32_t now = now_us();
    uint32_t wait = app_next_timeout(&app, now);
    uint32_t fallback = baud_dev_wait_us(&app.baud, &app.link, now);
    uint32_t irq;

    if (fallback < wait) {
        wait = fallback;
    }
    if (wait == 0) {
        return;
    }
    irq = irq_disable();
    if (!uart_rx_ready()) {
        (void)idle_wait_us(wait);
    }
    irq_restore(irq);
}

/* Differs on every boot: the RTC where the board has one (under QEMU's -icount the cycle
 * counter here is the same on every run), else 0 and the link picks one at the first HELLO. */
static uint32_t
boot_id(void)
{
    uint64_t ns;

    return rtc_read_ns(&ns) == 0 ? link_boot_id(ns ^ timer_cycles64()) : 0u;
}

int
main(void)
{
    static uint8_t rx[256], tx[LINK_MAX_WIRE + 4];
    static uint32_t rates[MSG_RATES_MAX];
    struct app_config cfg = {0};
    uint32_t id, version, line_bad = 0;
    int n;

    if (uart_init(FW_BAUD) < 0) {
        return 1; /* only a bad FW_BAUD: nothing to talk over */
    }
    (void)frame_init(&id, &version); /* failures are reported through HELLO_ACK and results */
    cfg.boot_id = boot_id();
    cfg.byte_time_ns = 10000000000u / FW_BAUD;
    cfg.rx_slots = 16;
    cfg.board = 1;
    cfg.fw_id = FW_ID;
    cfg.rast_id = id;
    cfg.rast_version = version;
    cfg.uart_overflows = uart_rx_overflows;
    cfg.baud = FW_BAUD;
    cfg.rates = rates;
    cfg.n_rates = (uint8_t)uart_rates(BOARD_UART_CLK, BOARD_UART_MAX_BAUD, rates, MSG_RATES_MAX);
    app_init(&app, &cfg, now_us());
    line_bad = uart_rx_errors() + uart_rx_overflows();
    for (;;) {
        uint32_t bad = uart_rx_errors() + uart_rx_overflows();
        size_t got = uart_read(rx, sizeof(rx));

        /* A line error or a ring overflow since the last read: the frame being received is
         * damaged, drop it at its delimiter (the CRC would catch it too; this is faster and
         * counts it). The UART keeps no per-byte flags, so the mark is per read. */
        if (bad != line_bad) {
            line_bad = bad;
            link_rx_mark_bad(&app.link);
        }
        if (got > 0) {
            app_rx(&app, rx, got, now_us());
        }
        while ((n = app_tx(&app, now_us(), tx, sizeof(tx))) > 0) {
            (void)uart_write(tx, (size_t)n);
        }
        /* CONFIG: once its CONFIG_ACK is written, drain and switch (firmware/link/baud.h) */
        uint32_t rate = baud_dev_due(&app.baud, &app.link, now_us());

        if (rate != 0) {
            rate = uart_set_baud(rate) == -EINVAL ? app.baud.cur : rate;
            baud_dev_switched(&app.baud, &app.link, rate, now_us());
        }
        if (got == 0) {
            idle();
        }
    }
    return 0;
}
