/*
 * hal/uart.c: NS16550A driver: RX ring filled by the PLIC interrupt, bounded TX.
 */
#include "hal/uart.h"

#include <errno.h>

#include "hal/irq.h"
#include "hal/mmio.h"
#include "hal/timer.h"
#include "hal/uart_rates.h"

/* Register offsets (byte registers, stride 1) and bits, from the 16550 data sheet. */
#define UART_RBR  0u /* read: receive buffer     */
#define UART_THR  0u /* write: transmit holding  */
#define UART_DLL  0u /* with LCR.DLAB            */
#define UART_IER  1u
#define UART_DLM  1u
#define UART_FCR  2u
#define UART_LCR  3u
#define UART_MCR  4u
#define UART_LSR  5u

#define IER_RDA     BIT(0)
#define FCR_ENABLE  BIT(0)
#define FCR_CLR_RX  BIT(1)
#define FCR_CLR_TX  BIT(2)
#define FCR_TRIG_8  (2u << 6)
#define LCR_8N1     3u
#define LCR_DLAB    BIT(7)
#define MCR_DTR_RTS 3u
#define MCR_OUT2    BIT(3) /* gates the interrupt line on real 16550s */
#define LSR_DR      BIT(0)
#define LSR_ERRORS  (BIT(1) | BIT(2) | BIT(3) | BIT(4))
#define LSR_THRE    BIT(5)
#define LSR_TEMT    BIT(6) /* FIFO and shift register empty: the last stop bit is out */
#define UART_TX_FIFO 16u /* bytes the 16550's transmit FIFO holds */

/* At 115200 baud a byte takes ~87 us; this bound is far above any legal THRE wait. */
#define UART_TX_TIMEOUT_INSTR 2000000u

static uint8_t rx_ring[UART_RX_RING];
static volatile uint32_t rx_head; /* written by the ISR only   */
static volatile uint32_t rx_tail; /* written by uart_read only */
static volatile uint32_t rx_overflows, rx_errors;
static uint32_t tx_drops;

static inline uint8_t
reg_read(unsigned r)
{
    return mmio_read8(BOARD_UART_BASE + r);
}

static inline void
reg_write(unsigned r, uint8_t v)
{
    mmio_write8(BOARD_UART_BASE + r, v);
}

static void
uart_isr(void)
{
    /* Bounded by the FIFO depth with margin: a stuck DR bit cannot hang the ISR. */
    for (unsigned n = 0; n < 64; n++) {
        uint8_t lsr = reg_read(UART_LSR);

        if (!(lsr & LSR_DR)) {
            break;
        }
        if (lsr & LSR_ERRORS) {
            rx_errors++;
        }
        uint8_t byte = reg_read(UART_RBR);
        uint32_t head = rx_head;

        if (head - rx_tail >= UART_RX_RING) {
            rx_overflows++;
            continue;
        }
        rx_ring[head % UART_RX_RING] = byte;
        rx_head = head + 1;
    }
}

/* The divisor for baud at BOARD_UART_CLK, or 0 when the rate it makes is more than
 * UART_RATE_MAX_ERR_PPM (2 %) off or out of the latch's range. */
static uint32_t
divisor(uint32_t baud)
{
    int32_t err = 0;
    uint32_t div = uart_rate_divisor(BOARD_UART_CLK, baud, &err);

    return (err > UART_RATE_MAX_ERR_PPM || err < -UART_RATE_MAX_ERR_PPM) ? 0 : div;
}

/* Divisor latch write; the FIFOs are reset (bytes half-received at the old rate are noise). */
static void
program(uint32_t div)
{
    reg_write(UART_LCR, LCR_DLAB);
    reg_write(UART_DLL, (uint8_t)div);
    reg_write(UART_DLM, (uint8_t)(div >> 8));
    reg_write(UART_LCR, LCR_8N1);
    reg_write(UART_FCR, FCR_ENABLE | FCR_CLR_RX | FCR_CLR_TX | FCR_TRIG_8);
}

int
uart_init(uint32_t baud)
{
    uint32_t div = divisor(baud);

    if (div == 0) {
        return -EINVAL;
    }
    reg_write(UART_IER, 0);
    program(div);
    reg_write(UART_MCR, MCR_DTR_RTS | MCR_OUT2);
    rx_head = rx_tail = 0;
    rx_overflows = rx_errors = 0;
    tx_drops = 0;
    irq_set_handler(BOARD_UART_IRQ, uart_isr);
    reg_write(UART_IER, IER_RDA);
    return 0;
}

/* Bounded wait for room in the TX FIFO; polled, so it also works inside the trap handler. */
static int
tx_ready(void)
{
    uint64_t deadline = timer_instret64() + UART_TX_TIMEOUT_INSTR;

    do {
        if (reg_read(UART_LSR) & LSR_THRE) {
            return 1;
        }
    } while (timer_instret64() < deadline);
    return (reg_read(UART_LSR) & LSR_THRE) != 0;
}

int
uart_tx_drain(void)
{
    uint64_t deadline = timer_instret64() + UART_TX_TIMEOUT_INSTR;

    while (!(reg_read(UART_LSR) & LSR_TEMT)) {
        if (timer_instret64() >= deadline) {
            return -ETIMEDOUT;
        }
    }
    return 0;
}

int
uart_set_baud(uint32_t baud)
{
    uint32_t div = divisor(baud);
    int rc;

    if (div == 0) {
        return -EINVAL;
    }
    rc = uart_tx_drain();
    program(div); /* IER and the ring stay as they are */
    return rc;
}

void
uart_putc(char c)
{
    if (tx_ready()) {
        reg_write(UART_THR, (uint8_t)c);
    } else {
        tx_drops++;
    }
}

size_t
uart_write(const void *buf, size_t n)
{
    const uint8_t *p = buf;
    size_t done = 0;

    /* THRE means the whole TX FIFO is empty, so one status read admits a burst of
     * UART_TX_FIFO bytes: a sixteenth of the register reads of a byte-by-byte loop. */
    while (done < n) {
        size_t burst = n - done < UART_TX_FIFO ? n - done : UART_TX_FIFO;

        if (!tx_ready()) {
            tx_drops += (uint32_t)(n - done);
            break;
        }
        for (size_t i = 0; i < burst; i++) {
            reg_write(UART_THR, p[done + i]);
        }
        done += burst;
    }
    return done;
}

void
uart_write_polled(const void *buf, size_t n)
{
    uart_write(buf, n); /* TX never takes interrupts or locks, so this is already trap-safe */
}

size_t
uart_read(void *buf, size_t max)
{
    uint8_t *out = buf;
    uint32_t tail = rx_tail;
    uint32_t avail = rx_head - tail;
    size_t n = avail < max ? avail : max;

    for (size_t i = 0; i < n; i++) {
        out[i] = rx_ring[(tail + i) % UART_RX_RING];
    }
    rx_tail = tail + (uint32_t)n;
    return n;
}

int
uart_rx_ready(void)
{
    return rx_head != rx_tail;
}

uint32_t
uart_rx_overflows(void)
{
    return rx_overflows;
}

uint32_t
uart_rx_errors(void)
{
    return rx_errors;
}

uint32_t
uart_tx_drops(void)
{
    return tx_drops;
}
