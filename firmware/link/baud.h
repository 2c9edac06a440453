/*
 * firmware/link/baud.h - the baud-rate switch of TRILINK v1.1 (FEATURES bit MSG_FEAT_BAUD,
 * firmware/link/PROTOCOL.md section 8 "Baud switch"): both ends, sans-IO, over the endpoint of
 * link.h. It owns the CONFIG / CONFIG_ACK payloads, the device's decision and its fallback
 * timer, and the host's sequence (propose, switch, HELLO at the new rate, fall back). It sets
 * no UART itself: each side's driver is told which rate to program and when (the firmware's
 * main loop and hal/uart.c, tristream's port.c, the channel simulator tests/link/sim.c).
 *
 * The sequence, both ends starting at the board's boot rate (the start rate):
 *   1. HELLO / HELLO_ACK at the start rate; HELLO_ACK lists the device's rates (TLV 11).
 *   2. host: CONFIG(rate), a reliable message; device: CONFIG_ACK(rate, status 0), then, once
 *      that frame has left its UART (TX FIFO drained, a bounded wait), it programs the rate.
 *   3. host: on CONFIG_ACK (or BAUD_CONFIG_WAIT_US without one: the device may have switched)
 *      it drains its output, programs the rate and shakes hands again (a new session).
 *   4. no HELLO_ACK at the new rate within BAUD_TRY_US: the host returns to the start rate and
 *      shakes hands there (the outcome is BAUD_FELL_BACK, and it does not try again).
 * The device returns to its start rate (and drops the session) when, at another rate, its
 * session ends (RESET, link lost) or BAUD_FALLBACK_US pass without a valid frame from the host;
 * a host at a switched rate therefore sends a PING after BAUD_KEEPALIVE_US without traffic.
 * So whatever is lost, both ends are back at the start rate at most BAUD_FALLBACK_US after the
 * device last heard the host (tests/link/sim.c, the baud cells).
 */
#ifndef FIRMWARE_LINK_BAUD_H
#define FIRMWARE_LINK_BAUD_H

#include <stdint.h>

#include "firmware/link/link.h"

#define BAUD_FALLBACK_US  2000000u /* device: back to the start rate without a valid frame */
#define BAUD_TRY_US       1000000u /* host: HELLO at the new rate this long (5 attempts)    */
#define BAUD_CONFIG_WAIT_US 1000000u /* host: CONFIG_ACK expected within this (ARQ inside) */
#define BAUD_KEEPALIVE_US  500000u /* host: PING at a switched rate after this much quiet  */
_Static_assert(BAUD_TRY_US < BAUD_FALLBACK_US, "the host gives up before the device does");
_Static_assert(4u * BAUD_KEEPALIVE_US <= BAUD_FALLBACK_US, "keepalives keep the device there");

/* 8N1: ten bit times a byte, in ns (link_config.byte_time_ns). */
static inline uint32_t
baud_byte_ns(uint32_t baud)
{
    return (uint32_t)(10000000000ull / baud);
}

/* ---- payloads (layouts CONFIG and CONFIG_ACK, firmware/link/msg_layout.def) ---- */
struct baud_config_ack {
    uint32_t baud;
    uint16_t status;      /* 0: switching; else LINK_E_BAD_RATE, LINK_E_RATE_BUSY, ... */
    uint16_t fallback_ms;
};

int baud_config_put(uint8_t *p, size_t cap, uint32_t baud);
int baud_config_get(const uint8_t *p, size_t len, uint32_t *baud);
int baud_config_ack_put(uint8_t *p, size_t cap, const struct baud_config_ack *a);
int baud_config_ack_get(const uint8_t *p, size_t len, struct baud_config_ack *a);

/* 1 when rate is one of the n rates. */
int baud_listed(const uint32_t *rates, unsigned n, uint32_t rate);

/* ---- device ---- */
struct baud_dev {
    uint32_t start, cur;  /* the boot rate, the rate the UART runs at */
    uint32_t due;         /* rate to program once CONFIG_ACK ack_seq has left (0: none) */
    uint16_t ack_seq;
    uint8_t session;      /* the session that CONFIG came in */
    uint32_t since;       /* when cur was programmed */
    uint32_t switches, fallbacks;
};

/* start: the rate the UART was set up with. The rates offered are the link's caps.rates. */
void baud_dev_init(struct baud_dev *d, uint32_t start, uint32_t now_us);

/* A delivered CONFIG (needs one free send slot for CONFIG_ACK: the caller checks). */
void baud_dev_on_config(struct baud_dev *d, struct link *l, const struct link_msg *m);

/* The rate the UART must be set to now, or 0: the accepted rate once its CONFIG_ACK has been
 * handed out by link_tx, or the start rate when the fallback rule fires (the session is then
 * dropped). The caller drains the UART's TX, programs the rate, then baud_dev_switched(). */
uint32_t baud_dev_due(struct baud_dev *d, struct link *l, uint32_t now_us);
void baud_dev_switched(struct baud_dev *d, struct link *l, uint32_t rate, uint32_t now_us);
/* Microseconds until baud_dev_due() can next return a rate by the clock (the fallback rule),
 * UINT32_MAX when no deadline is pending: a caller that sleeps (firmware/main.c) wakes by then. */
uint32_t baud_dev_wait_us(const struct baud_dev *d, const struct link *l, uint32_t now_us);

/* ---- host ---- */
enum baud_outcome {
    BAUD_PENDING = 0,  /* not decided yet                                            */
    BAUD_OK,           /* at the asked rate (also when it was the start rate)         */
    BAUD_NO_FEATURE,   /* a v1.0 device (no FEATURES bit): stays at the start rate   */
    BAUD_NOT_LISTED,   /* the device does not offer the rate: an error for the user  */
    BAUD_REFUSED,      /* CONFIG_ACK with a non-zero status (refused_code)          */
    BAUD_FELL_BACK     /* no session at the new rate: back at the start rate        */
};

enum baud_host_state {
    BH_IDLE,    /* at cur, nothing in progress                                  */
    BH_CONFIG,  /* CONFIG sent, waiting for CONFIG_ACK                           */
    BH_TRY,     /* switched: HELLO at the new rate until the deadline            */
    BH_REJOIN,  /* a re-handshake at a switched rate (the device may have reset) */
    BH_START    /* HELLO at the start rate after a failed TRY or REJOIN          */
};

struct baud_host {
    uint32_t start, target, cur;
    enum baud_host_state st;
    enum baud_outcome outcome;
    uint16_t refused_code;
    uint8_t failed;     /* a switch to target failed once: do not try again */
    uint32_t deadline;
};

void baud_host_init(struct baud_host *b, uint32_t start, uint32_t target);

/* Call with every link_events() result (ev) of the host endpoint, and with every delivered
 * CONFIG_ACK (m, else NULL). Returns 0, or the rate the port must be set to now: the driver
 * drains what it has written, programs the rate and calls baud_host_switched(). */
uint32_t baud_host_step(struct baud_host *b, struct link *l, uint32_t ev,
                        const struct link_msg *m, uint32_t now_us);
void baud_host_switched(struct baud_host *b, struct link *l, uint32_t rate, uint32_t now_us);

/* At a switched rate, a PING when nothing was sent for BAUD_KEEPALIVE_US (baud_host_step does
 * it too; a driver that waits elsewhere calls this before link_tx). */
void baud_host_keepalive(struct baud_host *b, struct link *l, uint32_t now_us);

/* The driver is about to shake hands again (link lost, device reset) at cur: at a switched rate
 * it is tried for BAUD_TRY_US, then the start rate (and the switch again from there). A switch
 * in progress (TRY, START) goes on. */
void baud_host_rejoin(struct baud_host *b, uint32_t now_us);

/* 1 while a switch is in progress (the driver should not start new work). */
static inline int
baud_host_busy(const struct baud_host *b)
{
    return b->st != BH_IDLE;
}

#endif /* FIRMWARE_LINK_BAUD_H */
