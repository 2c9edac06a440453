/*
 * tests/link/test_endpoint.c - unit scenarios of the TRILINK endpoint and the device's command
 * handler: the handshake, one test per row of the bad-input table (firmware/link/PROTOCOL.md
 * "Bad input": counter, reply and unchanged state), and the ARQ stories (lost data, lost ack,
 * double fault, duplicate, window full, zero window, sequence wrap, RTO backoff to link lost,
 * a stalled device (a spurious RTO flagged by LINK_F_DUP), a window lost whole (resent whole
 * after an ERR_HINT, the oldest alone when the peer is silent), device reboot), and ERR_HINT
 * in both halves of the 32-bit clock. A host endpoint and a device (firmware/app/app.c over tests/link/frame_sim.c)
 * exchange whole wire frames through a queue the tests can drop, duplicate or forge.
 */
#include <errno.h>
#include <stdio.h>
#include <string.h>

#include "firmware/app/app.h"
#include "firmware/link/cobs.h"
#include "firmware/link/crc32c.h"
#include "firmware/link/link.h"
#include "tests/target/check.h"

#define QN 64

struct wq {
    uint8_t b[QN][LINK_MAX_WIRE + 4];
    size_t n[QN];
    unsigned count;
};

static struct link host;
static struct app dev;
static struct wq to_dev, to_host;
static uint32_t now; /* us */

/* Decoded header of the i-th queued frame (skipping leading zeros). */
static int
peek(const struct wq *q, unsigned i, struct link_hdr *h, uint8_t *payload, size_t *plen)
{
    uint8_t f[LINK_MAX_FRAME];
    size_t k = 0;
    int m;

    while (k < q->n[i] && q->b[i][k] == 0) {
        k++;
    }
    m = cobs_decode(q->b[i] + k, q->n[i] - k - 1, f, sizeof(f));
    if (m < (int)LINK_OVERHEAD) {
        return -1;
    }
    wire_hdr_get(f, h);
    if (payload != NULL) {
        memcpy(payload, f + LINK_HDR_SIZE, h->len);
        *plen = h->len;
    }
    return 0;
}

static void
enqueue(struct wq *q, const uint8_t *w, int n)
{
    memcpy(q->b[q->count], w, (size_t)n);
    q->n[q->count++] = (size_t)n;
}

/* Queue what one side (the device, or the host) has to send. */
static void
collect_side(int device)
{
    struct wq *q = device ? &to_host : &to_dev;
    uint8_t w[LINK_MAX_WIRE + 4];
    int n;

    while (q->count < QN && (n = device ? app_tx(&dev, now, w, sizeof(w))
                                        : link_tx(&host, now, w, sizeof(w))) > 0) {
        enqueue(q, w, n);
    }
}

/* Queue what both sides have to send. */
static void
collect(void)
{
    collect_side(0);
    collect_side(1);
}

static void
deliver_all(void)
{
    for (unsigned i = 0; i < to_dev.count; i++) {
        app_rx(&dev, to_dev.b[i], to_dev.n[i], now);
    }
    for (unsigned i = 0; i < to_host.count; i++) {
        link_rx(&host, to_host.b[i], to_host.n[i], now);
    }
    to_dev.count = to_host.count = 0;
}

/* Host-side messages delivered so far, by type. */
static unsigned got_results, got_readback, got_status;
static struct msg_frame_result last_result;
static uint8_t readback[64];

static void
host_drain(void)
{
    struct link_msg m;

    while (link_recv(&host, &m) > 0) {
        if (m.type == LINK_T_FRAME_RESULT) {
            got_results++;
            msg_frame_result_get(m.payload, m.len, &last_result);
        } else if (m.type == LINK_T_READBACK_DATA) {
            struct msg_readback_data d;

            if (msg_readback_data_get(m.payload, m.len, &d) == 0 && d.offset + d.n <= 64) {
                memcpy(readback + d.offset, d.data, d.n);
                got_readback++;
            }
        } else if (m.type == LINK_T_STATUS) {
            got_status++;
        }
        link_recv_done(&host);
    }
}

/* Run the pair losslessly for ms milliseconds of simulated time (1 ms steps). */
static void
run_ms(unsigned ms)
{
    for (unsigned i = 0; i < ms; i++) {
        collect();
        deliver_all();
        host_drain();
        now += 1000;
    }
}

static void
boot(uint32_t boot_id)
{
    struct app_config ac;

    memset(&ac, 0, sizeof(ac));
    ac.boot_id = boot_id;
    ac.byte_time_ns = 10850; /* 921600 */
    ac.rx_slots = 8;
    app_init(&dev, &ac, now);
}

static void
pair_up(void)
{
    struct link_config hc;

    memset(&hc, 0, sizeof(hc));
    hc.role = LINK_ROLE_HOST;
    hc.rx_slots = 16;
    hc.byte_time_ns = 10850;
    hc.nonce_seed = 77;
    to_dev.count = to_host.count = 0;
    boot(0x1000);
    link_init(&host, &hc, now);
    link_connect(&host, now);
    run_ms(5);
}

/* Send one device-bound frame crafted by the test (valid CRC unless told). */
static void
inject(uint8_t type, uint8_t flags, uint8_t session, uint16_t seq, const void *p, size_t len)
{
    uint8_t w[LINK_MAX_WIRE + 4];
    struct link_hdr h = {LINK_MAGIC_VER, type, flags, session, seq, host.rx_ack, 16, 0, 0};
    int n = wire_frame_encode(w, sizeof(w), &h, p, len);

    app_rx(&dev, w, (size_t)n, now);
}

static uint32_t
dctr(enum link_ctr c)
{
    return dev.link.stats.c[c];
}

/* Collect the device's replies and report whether one of type t (and ERROR code) is there. */
static int
dev_replied(uint8_t t, uint16_t code, struct link_hdr *out)
{
    int found = 0;

    collect();
    for (unsigned i = 0; i < to_host.count; i++) {
        struct link_hdr h;
        uint8_t p[LINK_MAX_PAYLOAD];
        size_t len;

        if (peek(&to_host, i, &h, p, &len) == 0 && h.type == t) {
            if (t != LINK_T_ERROR || wire_get16(p) == code) {
                found = 1;
                if (out != NULL) {
                    *out = h;
                }
            }
        }
    }
    return found;
}

/* Frames of type t in q. */
static unsigned
count_type(const struct wq *q, uint8_t t)
{
    unsigned k = 0;

    for (unsigned i = 0; i < q->count; i++) {
        struct link_hdr h;

        k += peek(q, i, &h, NULL, NULL) == 0 && h.type == t;
    }
    return k;
}

/* Damage queued frame i on the line (one payload-area bit: the CRC must catch it). */
static void
damage(struct wq *q, unsigned i)
{
    q->b[i][q->n[i] / 2] ^= 0x10;
}

/* Frames an endpoint dropped as damaged on the line, whatever check caught them. */
static uint32_t
damaged(const struct link *l)
{
    return l->stats.c[LINK_C_CRC_ERR] + l->stats.c[LINK_C_COBS_ERR] +
           l->stats.c[LINK_C_LEN_ERR] + l->stats.c[LINK_C_RUNT];
}

/* Drop queued frame i. */
static void
drop(struct wq *q, unsigned i)
{
    memmove(&q->b[i], &q->b[i + 1], (size_t)(q->count - i - 1) * sizeof(q->b[0]));
    memmove(&q->n[i], &q->n[i + 1], (size_t)(q->count - i - 1) * sizeof(q->n[0]));
    q->count--;
}

static void
test_handshake(void)
{
    struct link_config hc;
    uint32_t ev, c0;
    unsigned hellos = 0;

    pair_up();
    ev = link_events(&host);
    CHECK(link_get_state(&host) == LINK_S_UP && link_get_state(&dev.link) == LINK_S_UP &&
              host.session == dev.link.session && host.session != 0 && (ev & LINK_EV_UP),
          "handshake: both UP with the same non-zero session %u", host.session);
    CHECK(link_peer_caps(&host)->boot_id == 0x1000 && link_peer_caps(&host)->rx_slots == 8 &&
              link_peer_caps(&host)->fb_w == 4,
          "HELLO_ACK carries boot_id, RX_SLOTS and LIMITS");
    /* A HELLO_ACK lost: the host's retry (same nonce) gets the same session back. */
    memset(&hc, 0, sizeof(hc));
    hc.role = LINK_ROLE_HOST;
    hc.nonce_seed = 5;
    link_init(&host, &hc, now);
    link_connect(&host, now);
    collect();
    deliver_all();             /* HELLO reaches the device */
    collect();
    to_host.count = 0;         /* ... its HELLO_ACK is lost */
    uint8_t s1 = dev.link.session;
    now += LINK_HELLO_US;
    run_ms(3);
    CHECK(link_get_state(&host) == LINK_S_UP && host.session == s1 && dev.link.session == s1,
          "lost HELLO_ACK: the retried HELLO gets the same session (%u) back", s1);
    /* Each attempt is two HELLO copies and a new session two HELLO_ACK copies, so one frame
     * damaged on the line does not cost a 200 ms attempt (sim S9 seed 60 needed 4 attempts
     * with single copies). A new nonce seed for each story: the same nonce would be a
     * repeat for the device. */
    hc.nonce_seed = 6;
    link_init(&host, &hc, now);
    link_connect(&host, now);
    collect();
    CHECK(count_type(&to_dev, LINK_T_HELLO) == LINK_HELLO_COPIES && LINK_HELLO_COPIES == 2,
          "one attempt sends %u HELLO copies", count_type(&to_dev, LINK_T_HELLO));
    damage(&to_dev, 0);
    c0 = damaged(&dev.link);
    deliver_all();
    collect();
    CHECK(damaged(&dev.link) == c0 + 1 && count_type(&to_host, LINK_T_HELLO_ACK) == 2,
          "first HELLO damaged (dropped): the second copy opens a session, 2 HELLO_ACK copies");
    damage(&to_host, 0);
    deliver_all();
    CHECK(link_get_state(&host) == LINK_S_UP && host.hello_tries == 1 &&
              host.session == dev.link.session && damaged(&host) == 1,
          "first HELLO_ACK damaged too: up on the second copy, in attempt %u", host.hello_tries);
    /* Both HELLOs intact, the second after the device answered the first: the repeat gets
     * one more HELLO_ACK (3 in all), the session stays. */
    hc.nonce_seed = 7;
    link_init(&host, &hc, now);
    link_connect(&host, now);
    collect();
    app_rx(&dev, to_dev.b[0], to_dev.n[0], now);
    s1 = dev.link.session;
    collect();
    app_rx(&dev, to_dev.b[1], to_dev.n[1], now);
    to_dev.count = 0;
    collect();
    CHECK(count_type(&to_host, LINK_T_HELLO_ACK) == 3 && dev.link.session == s1,
          "two intact HELLOs: %u HELLO_ACKs for one session",
          count_type(&to_host, LINK_T_HELLO_ACK));
    while (to_host.count > 1) {
        drop(&to_host, 0); /* only the repeat's HELLO_ACK arrives */
    }
    deliver_all();
    CHECK(link_get_state(&host) == LINK_S_UP && host.session == s1,
          "the repeat's HELLO_ACK alone brings the host up in session %u", s1);
    /* No device at all: 10 HELLOs, then HELLO_FAIL. */
    link_init(&host, &hc, now);
    link_connect(&host, now);
    for (int i = 0; i < 3000; i++) {
        uint8_t w[LINK_MAX_WIRE + 4];

        int n;

        while ((n = link_tx(&host, now, w, sizeof(w))) > 0) {
            struct link_hdr h;

            to_dev.count = 0;
            enqueue(&to_dev, w, n);
            hellos += peek(&to_dev, 0, &h, NULL, NULL) == 0 && h.type == LINK_T_HELLO;
        }
        now += 1000;
    }
    to_dev.count = 0;
    ev = link_events(&host);
    CHECK((ev & LINK_EV_HELLO_FAIL) && link_get_state(&host) == LINK_S_FAILED &&
              host.hello_tries == LINK_HELLO_TRIES && hellos == LINK_HELLO_TRIES * 2u,
          "no answer: HELLO_FAIL after %u attempts (%u HELLO frames)", host.hello_tries, hellos);
}

static void
test_bad_input(void)
{
    uint8_t p[LINK_MAX_PAYLOAD] = {0}, w[600];
    struct link_hdr h;
    uint32_t c0;
    uint16_t ack0;
    int n;

    pair_up();
    to_host.count = 0;
    ack0 = dev.link.rx_ack;
    /* empty frames */
    c0 = dctr(LINK_C_EMPTY);
    app_rx(&dev, (const uint8_t[]){0, 0, 0}, 3, now);
    CHECK(dctr(LINK_C_EMPTY) == c0 + 3 && !dev_replied(LINK_T_ERROR, 0, NULL),
          "empty frames: counted, no reply");
    to_host.count = 0;
    /* garbage longer than a wire frame, without a delimiter */
    c0 = dctr(LINK_C_OVERSIZE);
    memset(w, 0x55, sizeof(w));
    app_rx(&dev, w, sizeof(w), now);
    app_rx(&dev, (const uint8_t[]){0}, 1, now);
    now += 1000;
    CHECK(dctr(LINK_C_OVERSIZE) == c0 + 1 && dev_replied(LINK_T_ACK, 0, &h) &&
              (h.flags & LINK_F_ERR_HINT) && dev.link.rx_ack == ack0,
          "oversize garbage: discarded to the delimiter, counted, ERR_HINT on the next ack");
    to_host.count = 0;
    now += 1000;
    /* bad COBS: a code pointing past the end */
    c0 = dctr(LINK_C_COBS_ERR);
    app_rx(&dev, (const uint8_t[]){0x09, 0x11, 0x22, 0x00}, 4, now);
    CHECK(dctr(LINK_C_COBS_ERR) == c0 + 1 && dev.link.rx_ack == ack0, "bad COBS: counted, dropped");
    /* runt */
    c0 = dctr(LINK_C_RUNT);
    n = cobs_encode((const uint8_t[]){0xB1, 0x21, 0, 1, 0, 0}, 6, w, sizeof(w));
    w[n] = 0;
    app_rx(&dev, w, (size_t)n + 1, now);
    CHECK(dctr(LINK_C_RUNT) == c0 + 1, "runt (6 decoded bytes): counted, dropped");
    /* len != decoded - 16 */
    {
        uint8_t f[LINK_MAX_FRAME];
        struct link_hdr hh = {LINK_MAGIC_VER, LINK_T_TRI_BATCH, 0, host.session, ack0, 0, 16,
                              0, 0};

        n = wire_frame_build(f, sizeof(f), &hh, p, 8);
        f[10] = 9; /* claims 9 payload bytes, carries 8 */
        wire_put32(f + n - 4, crc32c(f, (size_t)n - 4));
        c0 = dctr(LINK_C_LEN_ERR);
        n = cobs_encode(f, (size_t)n, w, sizeof(w));
        w[n] = 0;
        app_rx(&dev, w, (size_t)n + 1, now);
        CHECK(dctr(LINK_C_LEN_ERR) == c0 + 1, "len != decoded - 16: counted, dropped");
    }
    /* CRC mismatch (UART line error flagged: same path) */
    c0 = dctr(LINK_C_CRC_ERR);
    {
        struct link_hdr hh = {LINK_MAGIC_VER, LINK_T_SET_STATE, 0, host.session, ack0, 0, 16,
                              0, 0};

        n = wire_frame_encode(w, sizeof(w), &hh, p, 0);
        w[4] ^= 0x40;
        app_rx(&dev, w, (size_t)n, now);
        n = wire_frame_encode(w, sizeof(w), &hh, p, 0);
        link_rx_mark_bad(&dev.link);
        app_rx(&dev, w, (size_t)n, now);
    }
    CHECK(dctr(LINK_C_CRC_ERR) == c0 + 2 && dev.link.rx_ack == ack0,
          "CRC mismatch and a UART-flagged frame: counted, dropped, nothing delivered");
    to_host.count = 0;
    now += 200000; /* refill the ERROR token bucket */
    /* bad magic with a good CRC: ERROR(BAD_VERSION) */
    {
        uint8_t f[LINK_MAX_FRAME];
        struct link_hdr hh = {0xB2, LINK_T_SET_STATE, 0, host.session, ack0, 0, 16, 0, 0};

        n = wire_frame_build(f, sizeof(f), &hh, p, 0);
        c0 = dctr(LINK_C_BAD_MAGIC);
        n = cobs_encode(f, (size_t)n, w, sizeof(w));
        w[n] = 0;
        app_rx(&dev, w, (size_t)n + 1, now);
    }
    CHECK(dctr(LINK_C_BAD_MAGIC) == c0 + 1 && dev_replied(LINK_T_ERROR, LINK_E_BAD_VERSION, NULL),
          "bad magic 0xB2: counted, ERROR(BAD_VERSION)");
    to_host.count = 0;
    /* unknown incompatible flag */
    c0 = dctr(LINK_C_BAD_FLAGS);
    inject(LINK_T_SET_STATE, 0x04, host.session, ack0, p, 0);
    CHECK(dctr(LINK_C_BAD_FLAGS) == c0 + 1 && dev.link.rx_ack == ack0 &&
              dev_replied(LINK_T_ERROR, LINK_E_UNSUPPORTED_FLAG, NULL),
          "unknown incompatible flag: dropped, ERROR(UNSUPPORTED_FLAG)");
    to_host.count = 0;
    /* wrong session */
    c0 = dctr(LINK_C_BAD_SESSION);
    inject(LINK_T_SET_STATE, 0, (uint8_t)(host.session + 1), ack0, p, 0);
    CHECK(dctr(LINK_C_BAD_SESSION) == c0 + 1 && dev.link.rx_ack == ack0 &&
              dev_replied(LINK_T_ERROR, LINK_E_BAD_SESSION, &h) &&
              h.session == (uint8_t)(host.session + 1),
          "wrong session: dropped, ERROR(BAD_SESSION) naming the offending session");
    to_host.count = 0;
    /* outside the window */
    c0 = dctr(LINK_C_OUT_OF_WINDOW);
    inject(LINK_T_SET_STATE, 0, host.session, (uint16_t)(ack0 + 100), p, 0);
    CHECK(dctr(LINK_C_OUT_OF_WINDOW) == c0 + 1 && dev.link.rx_ack == ack0 &&
              dev_replied(LINK_T_ACK, 0, &h) && h.ack == ack0,
          "seq >= ack + credit: dropped, ACK with the current window");
    to_host.count = 0;
    /* unknown reliable type: acked, ERROR(UNSUPPORTED_TYPE), never executed */
    {
        int replied;

        c0 = dctr(LINK_C_UNSUPPORTED);
        inject(0x5A, 0, host.session, ack0, p, 3);
        replied = dev_replied(LINK_T_ERROR, LINK_E_UNSUPPORTED_TYPE, NULL);
        CHECK(dev.link.rx_ack == (uint16_t)(ack0 + 1) && dctr(LINK_C_UNSUPPORTED) == c0 + 1 &&
                  replied,
              "unknown type 0x5A: acked (ack %u), ERROR(UNSUPPORTED_TYPE)", dev.link.rx_ack);
        to_host.count = 0;
        /* duplicate: re-acked, not executed again */
        c0 = dctr(LINK_C_DUP);
        uint32_t u0 = dctr(LINK_C_UNSUPPORTED);
        inject(0x5A, 0, host.session, ack0, p, 3);
        replied = dev_replied(LINK_T_ACK, 0, &h);
        CHECK(dctr(LINK_C_DUP) == c0 + 1 && dctr(LINK_C_UNSUPPORTED) == u0 &&
                  dev.link.rx_ack == (uint16_t)(ack0 + 1) && replied && h.ack == ack0 + 1,
              "duplicate (seq < ack): counted, re-acked at once, not delivered again");
        to_host.count = 0;
    }
    /* a stalled partial frame is dropped after 50 ms */
    c0 = dctr(LINK_C_RX_TIMEOUT);
    app_rx(&dev, (const uint8_t[]){0x05, 0x11, 0x22}, 3, now);
    now += LINK_RX_STALL_US + 1000;
    collect();
    CHECK(dctr(LINK_C_RX_TIMEOUT) == c0 + 1 && !dev.link.dec.started,
          "partial frame stalled for 50 ms: discarded (rx_timeout)");
    to_host.count = 0;
    /* a flood of bad-session frames gets at most 10 ERROR replies per second */
    {
        unsigned errors = 0;

        now += 2000000;
        for (int i = 0; i < 1000; i++) {
            inject(LINK_T_SET_STATE, 0, (uint8_t)(host.session + 7), ack0, p, 0);
            collect();
            for (unsigned k = 0; k < to_host.count; k++) {
                struct link_hdr hh;

                errors += peek(&to_host, k, &hh, NULL, NULL) == 0 && hh.type == LINK_T_ERROR;
            }
            to_host.count = 0;
            now += 1000; /* 1000 frames in one second */
        }
        CHECK(errors >= 10 && errors <= 21 && dctr(LINK_C_RATE_LIMITED) > 900,
              "flood of 1000 bad frames in 1 s: %u ERROR replies (token bucket 10 + 10/s)",
              errors);
    }
}

/* Queue n SET_STATE messages on the host (as many as the window takes); returns queued. */
static unsigned
host_send_states(unsigned n)
{
    uint8_t p[LINK_MAX_PAYLOAD];
    size_t len = 0;
    struct msg_state_item it;
    unsigned k = 0;

    memset(&it, 0, sizeof(it));
    it.type = MSG_ST_SHADING;
    it.u.shading.method = MSG_SHADE_GOURAUD;
    msg_state_append(p, sizeof(p), &len, &it);
    while (k < n && link_send(&host, LINK_T_SET_STATE, p, len) == 0) {
        k++;
    }
    return k;
}

static void
test_arq(void)
{
    unsigned q;
    uint16_t start;

    pair_up();
    /* window full: the device's credit (8) bounds what the host may queue */
    q = host_send_states(100);
    CHECK(q == 8 && link_send_space(&host) == 0 &&
              link_send(&host, LINK_T_SET_STATE, "", 0) == -EAGAIN,
          "window full: %u queued (credit 8), then -EAGAIN", q);
    CHECK(dctr(LINK_C_SLOTS_HWM) == 0, "SLOTS_HWM is 0 before any message arrived");
    collect_side(0);
    deliver_all(); /* all 8 land in the device's slots before its handler runs */
    CHECK(dctr(LINK_C_SLOTS_HWM) == 8, "SLOTS_HWM counts the 8 slots held at once (%u)",
          dctr(LINK_C_SLOTS_HWM));
    run_ms(10);
    CHECK(link_tx_idle(&host) && dev.link.rx_ack == host.tx_next,
          "all 8 delivered and acked (ack %u)", dev.link.rx_ack);
    host_send_states(1);
    run_ms(10);
    CHECK(dctr(LINK_C_SLOTS_HWM) == 8, "SLOTS_HWM is a high-water mark: one more message "
          "later leaves it at 8 (%u)", dctr(LINK_C_SLOTS_HWM));
    /* lost data: drop one frame of a burst; SACK + fast retransmit repair it in order */
    start = dev.link.rx_ack;
    host_send_states(6);
    collect();
    memmove(&to_dev.b[1], &to_dev.b[2], (size_t)(to_dev.count - 2) * sizeof(to_dev.b[0]));
    memmove(&to_dev.n[1], &to_dev.n[2], (size_t)(to_dev.count - 2) * sizeof(to_dev.n[0]));
    to_dev.count--;
    deliver_all();
    CHECK(dev.link.rx_ack == (uint16_t)(start + 1) && dev.link.reorder[1] >= 0,
          "lost data: the receiver holds the frames after the hole (SACK)");
    run_ms(20);
    CHECK(link_tx_idle(&host) && dev.link.rx_ack == (uint16_t)(start + 6) &&
              host.stats.c[LINK_C_RETX] >= 1,
          "lost data repaired by retransmission, delivered in order (ack %u)", dev.link.rx_ack);
    /* lost ack and double fault: the data and its first retransmission lost, then the ack */
    start = dev.link.rx_ack;
    uint32_t dup0 = dctr(LINK_C_DUP);
    host_send_states(1);
    collect();
    to_dev.count = 0; /* data lost */
    for (int i = 0; i < 200 && host.stats.c[LINK_C_RETX] < 3u + 1u; i++) {
        now += 1000;
        collect();
        to_dev.count = 0; /* the retransmission lost too */
    }
    run_ms(40);
    collect();
    deliver_all();    /* delivered; now lose the ack */
    collect();
    to_host.count = 0;
    run_ms(100);
    CHECK(link_tx_idle(&host) && dev.link.rx_ack == (uint16_t)(start + 1) &&
              dctr(LINK_C_DUP) >= dup0,
          "double fault + lost ack: delivered exactly once (ack %u, dups re-acked %u)",
          dev.link.rx_ack, dctr(LINK_C_DUP) - dup0);
    /* zero window: a device that stops consuming (a raw device endpoint whose messages the
     * test releases by hand) drives the credit to 0; releasing re-opens it and acks at once */
    {
        struct link raw;
        struct link_config rc;
        struct link_msg m;
        uint8_t w[LINK_MAX_WIRE + 4];
        int n;
        unsigned sent = 0;

        memset(&rc, 0, sizeof(rc));
        rc.role = LINK_ROLE_DEVICE;
        rc.rx_slots = 4;
        link_init(&raw, &rc, now);
        link_connect(&host, now);
        for (int i = 0; i < 50; i++) {
            while ((n = link_tx(&host, now, w, sizeof(w))) > 0) {
                link_rx(&raw, w, (size_t)n, now);
            }
            while ((n = link_tx(&raw, now, w, sizeof(w))) > 0) {
                link_rx(&host, w, (size_t)n, now);
            }
            if (i == 5) {
                sent = host_send_states(100);
            }
            now += 1000;
        }
        CHECK(sent == 4 && raw.dl_count == 4 && link_send_space(&host) == 0 &&
                  host.peer_edge == host.peer_ack,
              "zero window: 4 held by the consumer, credit 0, host blocked");
        CHECK(link_recv(&raw, &m) == 1 && m.type == LINK_T_SET_STATE, "held message readable");
        link_recv_done(&raw);
        n = link_tx(&raw, now, w, sizeof(w));
        link_rx(&host, w, n > 0 ? (size_t)n : 0, now);
        CHECK(n > 0 && link_send_space(&host) == 1,
              "one released: the device acks at once with credit 1 (window re-opened)");
        pair_up();
    }
    /* READBACK of 16 bytes */
    {
        struct msg_readback_req r = {0, 0, 16};
        uint8_t p[16];
        int n = msg_readback_req_put(p, sizeof(p), &r);

        (void)link_send(&host, LINK_T_READBACK_REQ, p, (size_t)n);
        got_readback = 0;
        run_ms(10);
        CHECK(got_readback == 1, "READBACK of 16 bytes: one READBACK_DATA");
    }
    /* sequence wrap: 70000 messages through the pair */
    {
        unsigned total = 0;

        for (int i = 0; i < 400000 && total < 70000; i++) {
            total += host_send_states(70000 - total);
            collect();
            deliver_all();
            host_drain();
            now += 100;
        }
        run_ms(5);
        CHECK(total == 70000 && link_tx_idle(&host) && host.tx_next == (uint16_t)(host.tx_next) &&
                  dev.link.rx_ack == host.tx_next,
              "seq wrap: 70000 messages, ack follows across 65535 -> 0 (tx_next %u)",
              host.tx_next);
    }
    /* A lossy line to a live peer: every copy of a frame lost while the device keeps
     * answering (PONGs to the host's pings). The peer is heard after each copy, so the RTO
     * must not back off: sim S1 seed 13 at BER 1e-3 had a frame wait > 3 s while the RTO
     * doubled to 1 s per try although the device answered every damaged copy (ERR_HINT). */
    {
        uint32_t rto0 = host.rto, last = 0, gap_max = 0, rto_n0 = host.stats.c[LINK_C_RTO];
        uint16_t target = (uint16_t)(dev.link.rx_ack + 1u);

        host_send_states(1);
        for (int i = 0; i < 2000 && dev.link.rx_ack != target; i++) {
            uint32_t r = host.stats.c[LINK_C_RTO];

            link_ping(&host, (uint32_t)i);
            collect();
            if (host.stats.c[LINK_C_RTO] != r) {
                if (last != 0 && now - last > gap_max) {
                    gap_max = now - last;
                }
                last = now;
            }
            for (unsigned k = 0; host.stats.c[LINK_C_RTO] - rto_n0 < 6u && k < to_dev.count;) {
                struct link_hdr h;

                if (peek(&to_dev, k, &h, NULL, NULL) == 0 && h.type == LINK_T_SET_STATE) {
                    drop(&to_dev, k);
                } else {
                    k++;
                }
            }
            deliver_all();
            now += 1000;
        }
        CHECK(dev.link.rx_ack == target && host.stats.c[LINK_C_RTO] - rto_n0 >= 6u &&
                  gap_max <= rto0 + 1000u && host.stats.c[LINK_C_LINK_LOST] == 0,
              "lossy line, live peer: %u RTOs at most %u us apart (RTO %u us, not backed off), "
              "then delivered", host.stats.c[LINK_C_RTO] - rto_n0, gap_max, rto0);
        run_ms(20);
    }
    /* RTO backoff while the peer is silent, then link lost after 8 consecutive RTOs */
    {
        uint32_t rto0, ev, rto_max = 0;

        host_send_states(1);
        rto0 = host.rto;
        for (int i = 0; i < 20000 && link_get_state(&host) == LINK_S_UP; i++) {
            collect();
            to_dev.count = 0;
            to_host.count = 0;
            rto_max = host.rto > rto_max ? host.rto : rto_max;
            now += 1000;
        }
        ev = link_events(&host);
        CHECK((ev & LINK_EV_LOST) && link_get_state(&host) == LINK_S_IDLE &&
                  host.stats.c[LINK_C_LINK_LOST] == 1 && rto_max >= 64u * rto0,
              "silent device: RTO backed off from %u to %u us, LINK_LOST after %u RTOs", rto0,
              rto_max, LINK_LOST_RTOS);
    }
    /* A session's first data frame answered late (a device on a starved host: QEMU took
     * 250-450 ms for it on a loaded 2-core machine): before the first sample the RTO is 1 s,
     * so a 450 ms first answer is not resent (3 frame times + 20 ms resent it). */
    pair_up();
    {
        static struct wq held;
        uint32_t retx0 = host.stats.c[LINK_C_RETX], sp0 = host.spurious;

        host_send_states(1);
        collect_side(0);
        held = to_dev;
        to_dev.count = 0;
        for (unsigned ms = 0; ms < 450; ms++) {
            now += 1000;
            collect_side(0);
            to_dev.count = 0;
        }
        for (unsigned i = 0; i < held.count; i++) {
            app_rx(&dev, held.b[i], held.n[i], now);
        }
        run_ms(20);
        CHECK(host.stats.c[LINK_C_RETX] == retx0 && host.spurious == sp0 && link_tx_idle(&host),
              "first data frame answered after 450 ms: not resent (%u resent), delivered",
              host.stats.c[LINK_C_RETX] - retx0);
    }
    /* A stalled device: the original waits in its queue past the RTO, then original and copy
     * both arrive. The device flags the duplicate (LINK_F_DUP); the host calls the RTO
     * spurious and floors its timer at what the original took. With a damaged frame from the
     * device in between, the same duplicate may answer a lost ack: no floor. */
    pair_up();
    host_send_states(1); /* one RTT sample: a stall mid-session, not before the first answer */
    run_ms(20);
    for (int damaged_between = 0; damaged_between <= 1; damaged_between++) {
        static struct wq held;
        uint32_t sp0 = host.spurious, floor0 = host.rto_floor, retx0 = host.stats.c[LINK_C_RETX];
        uint32_t t0 = now;
        int dup_flag = 0;

        host_send_states(1);
        collect_side(0);
        held = to_dev; /* the original, stuck in the stalled device's queue */
        to_dev.count = 0;
        while (host.stats.c[LINK_C_RETX] == retx0 && now - t0 < 2000000u) {
            now += 1000;
            collect_side(0); /* the copy queues behind it */
        }
        if (damaged_between) {
            static const uint8_t bad_cobs[] = {0x00, 0x05, 0x11, 0x00};

            link_rx(&host, bad_cobs, sizeof(bad_cobs), now);
        }
        now += 5000; /* the device wakes */
        for (unsigned i = 0; i < held.count; i++) {
            app_rx(&dev, held.b[i], held.n[i], now);
        }
        deliver_all();
        collect_side(1);
        for (unsigned i = 0; i < to_host.count; i++) {
            struct link_hdr h;

            dup_flag |= peek(&to_host, i, &h, NULL, NULL) == 0 && (h.flags & LINK_F_DUP);
        }
        deliver_all();
        if (!damaged_between) {
            CHECK(dup_flag && host.spurious == sp0 + 1u && host.rto_floor >= now - t0 &&
                      host.rto >= host.rto_floor,
                  "stalled device: the copy is flagged DUP, the RTO was spurious, the timer "
                  "floors at %u us >= the %u us the original took (RTO %u)",
                  host.rto_floor, now - t0, host.rto);
        } else {
            CHECK(dup_flag && host.spurious == sp0 && host.rto_floor <= floor0,
                  "a damaged frame from the device in between (an ack may be lost): DUP does not "
                  "count as spurious, floor %u us not raised", host.rto_floor);
        }
        run_ms(20);
    }
}

static void
send_frame(uint32_t id, unsigned ntri, uint32_t first_index_bias)
{
    uint8_t p[LINK_MAX_PAYLOAD];
    struct msg_begin_frame b = {id, MSG_BEGIN_CLEAR_COLOR};
    struct msg_tri t;
    struct msg_tri_batch tb;
    uint32_t crc = CRC32C_INIT;
    int n;

    n = msg_begin_frame_put(p, sizeof(p), &b);
    (void)link_send(&host, LINK_T_BEGIN_FRAME, p, (size_t)n);
    memset(&t, 0, sizeof(t));
    for (unsigned i = 0; i < ntri; i++) {
        size_t len;

        tb = (struct msg_tri_batch){id, i + first_index_bias, 1, MSG_TRI_FMT_LIT, NULL};
        len = (size_t)msg_tri_batch_hdr_put(p, sizeof(p), &tb);
        t.v[0].x = (int16_t)i;
        t.material = (uint16_t)(i % 3);
        n = msg_tri_put(p + len, sizeof(p) - len, &t);
        crc = crc32c_update(crc, p + len, (size_t)n);
        (void)link_send(&host, LINK_T_TRI_BATCH, p, len + (size_t)n);
        run_ms(1);
    }
    struct msg_end_frame e = {id, ntri, crc ^ CRC32C_XOROUT};
    n = msg_end_frame_put(p, sizeof(p), &e);
    (void)link_send(&host, LINK_T_END_FRAME, p, (size_t)n);
    run_ms(5);
}

static void
test_app(void)
{
    uint8_t p[LINK_MAX_PAYLOAD];
    struct msg_frame_result first;
    int n;

    pair_up();
    got_results = 0;
    send_frame(7, 4, 0);
    CHECK(got_results == 1 && last_result.frame_id == 7 && last_result.status == MSG_FR_OK &&
              last_result.tri_count == 4 && last_result.tris_drawn == 4,
          "frame 7: FRAME_RESULT(ok), 4 triangles");
    first = last_result;
    /* END_FRAME repeated: the same answer, nothing re-rendered */
    struct msg_end_frame e = {7, 4, first.stream_crc};
    n = msg_end_frame_put(p, sizeof(p), &e);
    (void)link_send(&host, LINK_T_END_FRAME, p, (size_t)n);
    run_ms(5);
    CHECK(got_results == 2 && last_result.fb_crc == first.fb_crc && last_result.status == MSG_FR_OK,
          "repeated END_FRAME: the same FRAME_RESULT");
    /* a gap in first_index: the batch is refused, END_FRAME reports the mismatch */
    now += 2000000;
    send_frame(8, 3, 1);
    CHECK(got_results == 3 && last_result.frame_id == 8 && last_result.status == MSG_FR_MISMATCH &&
              last_result.tri_count == 0,
          "first_index gap: batches refused (ERROR BAD_INDEX), FRAME_RESULT(MISMATCH)");
    /* a batch for another frame */
    {
        struct msg_tri_batch tb = {99, 0, 1, MSG_TRI_FMT_LIT, NULL};
        struct msg_tri t;
        size_t len = (size_t)msg_tri_batch_hdr_put(p, sizeof(p), &tb);
        uint32_t rej = dev.rejects;

        memset(&t, 0, sizeof(t));
        len += (size_t)msg_tri_put(p + len, sizeof(p) - len, &t);
        (void)link_send(&host, LINK_T_TRI_BATCH, p, len);
        run_ms(3);
        CHECK(dev.rejects == rej + 1, "TRI_BATCH of a frame not open: rejected (BAD_FRAME_ID)");
        /* TRI_BATCH whose count does not match its length */
        p[3] = (uint8_t)(2 | (MSG_TRI_FMT_LIT << 4));
        (void)link_send(&host, LINK_T_TRI_BATCH, p, len);
        run_ms(3);
        CHECK(dev.rejects == rej + 2 && link_get_state(&dev.link) == LINK_S_UP,
              "TRI_BATCH count x 44 != len - 4: rejected (BAD_PAYLOAD), link kept");
    }
    /* material index out of range */
    {
        struct msg_tri_batch tb = {10, 0, 1, MSG_TRI_FMT_LIT, NULL};
        struct msg_begin_frame b = {10, 0};
        struct msg_tri t;
        size_t len;

        n = msg_begin_frame_put(p, sizeof(p), &b);
        (void)link_send(&host, LINK_T_BEGIN_FRAME, p, (size_t)n);
        len = (size_t)msg_tri_batch_hdr_put(p, sizeof(p), &tb);
        memset(&t, 0, sizeof(t));
        t.material = MSG_MAX_MATERIALS;
        len += (size_t)msg_tri_put(p + len, sizeof(p) - len, &t);
        (void)link_send(&host, LINK_T_TRI_BATCH, p, len);
        struct msg_end_frame e2 = {10, 1, crc32c(p + 4, 44)};
        n = msg_end_frame_put(p, sizeof(p), &e2);
        (void)link_send(&host, LINK_T_END_FRAME, p, (size_t)n);
        run_ms(5);
        CHECK(last_result.frame_id == 10 && last_result.status == MSG_FR_REJECTED &&
                  last_result.rejected == 1 && last_result.tri_count == 1,
              "material index 16: that triangle rejected, FRAME_RESULT(REJECTED, 1)");
    }
    /* READBACK outside the framebuffer, then a good one equal to the fb the CRC covers */
    {
        struct msg_readback_req r = {0, 8, 100};
        uint32_t rej = dev.rejects;

        n = msg_readback_req_put(p, sizeof(p), &r);
        (void)link_send(&host, LINK_T_READBACK_REQ, p, (size_t)n);
        run_ms(3);
        CHECK(dev.rejects == rej + 1 && !dev.rb_active, "READBACK past the framebuffer: BAD_REGION");
        r = (struct msg_readback_req){0, 0, 16};
        n = msg_readback_req_put(p, sizeof(p), &r);
        memset(readback, 0, sizeof(readback));
        (void)link_send(&host, LINK_T_READBACK_REQ, p, (size_t)n);
        run_ms(5);
        CHECK(crc32c(readback, 16) == last_result.fb_crc,
              "READBACK bytes hash to FRAME_RESULT's fb_crc");
    }
    /* A refused SET_STATE item: the frames that follow are refused, not rendered with the
     * state the host did not ask for (a viewport beyond the framebuffer used to render at
     * the old size; a light straight behind the scene used to fail every frame as
     * RAST_ERROR), until a SET_STATE is accepted whole. */
    {
        struct msg_state_item vp = {.type = MSG_ST_VIEWPORT};
        struct msg_state_item li = {.type = MSG_ST_LIGHT};
        size_t len;

        vp.u.viewport.w = (uint16_t)(dev.caps.fb_w + 1u);
        vp.u.viewport.h = dev.caps.fb_h;
        li.u.light.dir[2] = 16384; /* (0, 0, +1): H = L + V = 0 */
        for (int k = 0; k < 2; k++) {
            uint32_t rej = dev.rejects;
            int refused;

            now += 2000000; /* a full ERROR token bucket */
            len = 0;
            msg_state_append(p, sizeof(p), &len, k == 0 ? &vp : &li);
            (void)link_send(&host, LINK_T_SET_STATE, p, len);
            run_ms(1);
            refused = dev_replied(LINK_T_ERROR, LINK_E_BAD_STATE, NULL);
            run_ms(3);
            send_frame(20u + (uint32_t)k, 2, 0);
            CHECK(refused && dev.rejects == rej + 2 && last_result.frame_id == 20u + (uint32_t)k &&
                      last_result.status == MSG_FR_REJECTED && last_result.tris_drawn == 0 &&
                      last_result.tri_count == 2,
                  "SET_STATE %s: ERROR(BAD_STATE), then BEGIN_FRAME refused and the frame "
                  "answered REJECTED with nothing drawn (status %u, %u drawn)",
                  k == 0 ? "viewport one pixel wider than LIMITS fb_w" : "light (0, 0, +1)",
                  last_result.status, last_result.tris_drawn);
        }
        vp.u.viewport.w = dev.caps.fb_w;
        len = 0;
        msg_state_append(p, sizeof(p), &len, &vp);
        (void)link_send(&host, LINK_T_SET_STATE, p, len);
        run_ms(3);
        send_frame(22, 2, 0);
        CHECK(last_result.frame_id == 22 &&
                  last_result.status == MSG_FR_OK && last_result.tris_drawn == 2,
              "a SET_STATE accepted whole makes frames render again");
    }
    /* STATUS */
    got_status = 0;
    (void)link_send(&host, LINK_T_STATUS_REQ, "", 0);
    run_ms(3);
    CHECK(got_status == 1, "STATUS_REQ answered by STATUS");
    /* device reboot: the host sees ANNOUNCE (and a new boot_id) and must replay */
    {
        uint32_t ev;

        link_events(&host);
        boot(0x2000);
        run_ms(600);
        ev = link_events(&host);
        CHECK((ev & LINK_EV_PEER_RESET) && link_get_state(&host) == LINK_S_IDLE,
              "device reboot: ANNOUNCE seen, PEER_RESET, session dropped");
        link_connect(&host, now);
        run_ms(5);
        CHECK(link_get_state(&host) == LINK_S_UP && link_peer_boot_id(&host) == 0x2000,
              "reconnected within one HELLO, new boot_id 0x%x", link_peer_boot_id(&host));
    }
    /* A board without an RTC boots with boot_id 0: ANNOUNCE says 0 (not known), the id0
     * HELLO fixes a non-zero id, a second session keeps it (no PEER_RESET), and another boot
     * whose HELLO comes at another time with another nonce picks another id. */
    {
        uint32_t id0, ev;

        boot(0);
        run_ms(600);
        CHECK(link_peer_boot_id(&host) == 0 && !host.peer_boot_known,
              "no RTC: ANNOUNCE carries boot_id 0, the host records it as unknown");
        link_connect(&host, now);
        run_ms(5);
        id0 = link_peer_boot_id(&host);
        CHECK(link_get_state(&host) == LINK_S_UP && id0 != 0 && dev.link.cfg.boot_id == id0,
              "no RTC: the first HELLO fixes boot_id 0x%08x", id0);
        link_events(&host);
        link_connect(&host, now);
        run_ms(5);
        ev = link_events(&host);
        CHECK(link_get_state(&host) == LINK_S_UP && link_peer_boot_id(&host) == id0 &&
                  !(ev & LINK_EV_PEER_RESET),
              "no RTC: a second session keeps boot_id 0x%08x, no PEER_RESET (events 0x%x)",
              link_peer_boot_id(&host), ev);
        now += 12345;
        boot(0);
        run_ms(600);
        link_connect(&host, now);
        run_ms(5);
        CHECK(link_get_state(&host) == LINK_S_UP && link_peer_boot_id(&host) != id0 &&
                  link_peer_boot_id(&host) != 0,
              "no RTC: the next boot picks another id (0x%08x, before 0x%08x)",
              link_peer_boot_id(&host), id0);
        CHECK(link_boot_id(0) != 0 && link_boot_id(1) != link_boot_id(2) &&
                  link_boot_id(1ull << 40) != link_boot_id(1ull << 41),
              "link_boot_id: never 0, neighbouring inputs give different ids");
    }
}

/* The endpoint API's own error paths: configuration limits, bad calls, short buffers. */
static void
test_api(void)
{
    struct link l;
    struct link_config c;
    uint8_t w[LINK_MAX_WIRE + 8];
    uint16_t next;
    int n, bad = 0;

    memset(&c, 0, sizeof(c));
    c.role = LINK_ROLE_HOST;
    link_init(&l, &c, now);
    CHECK(l.cfg.rx_slots == 8 && l.cfg.byte_time_ns == 86806u &&
              link_send(&l, LINK_T_SET_STATE, "", 0) == -ENOTCONN && link_send_space(&l) == 0,
          "defaults: window 8, 115200 byte time; link_send before a session: -ENOTCONN");
    c.rx_slots = LINK_MAX_SLOTS + 20u;
    c.nonce_seed = 3915; /* its next nonce would be 0: HELLO nonces are never 0 */
    link_init(&l, &c, now);
    link_connect(&l, now);
    CHECK(l.cfg.rx_slots == LINK_MAX_SLOTS && l.nonce == 1 && link_batch_hint(&l, 0, 44, 22) == 0,
          "window %u clamped to %u, nonce 0 skipped (%u), batch hint of 0 records is 0",
          LINK_MAX_SLOTS + 20u, l.cfg.rx_slots, l.nonce);
    pair_up();
    next = host.tx_next;
    CHECK(link_send(&host, LINK_T_ACK, "", 0) == -EINVAL &&
              link_send(&host, LINK_T_SET_STATE, w, LINK_MAX_PAYLOAD + 1u) == -EMSGSIZE &&
              host.tx_next == next,
          "link_send of an unreliable type: -EINVAL; of %u bytes: -EMSGSIZE; nothing queued",
          LINK_MAX_PAYLOAD + 1u);
    {
        uint8_t cr = (uint8_t)(host.cfg.rx_slots - host.dl_count), pend = host.ack_pending;

        link_recv_done(&host);
        CHECK(host.dl_count == 0 && host.cfg.rx_slots - host.dl_count == cr &&
                  host.ack_pending == pend,
              "link_recv_done with nothing delivered changes nothing");
    }
    /* A buffer too small for the next frame: refused, nothing written past it, and the frame
     * is not lost (it counts as sent, so the ARQ sends it again). */
    for (size_t cap = 0; cap < 8; cap++) {
        host_send_states(1);
        memset(w, 0xA5, sizeof(w));
        n = link_tx(&host, now + 2000u, w, cap); /* idle: a leading 0x00 is due too */
        for (size_t k = cap; k < sizeof(w); k++) {
            bad += w[k] != 0xA5;
        }
        bad += n != -ENOSPC;
    }
    /* No RTT sample yet and nothing after them to reveal the loss (no SACK, no RACK): one
     * RTO each, oldest first (the single timer of RFC 6298), and with no sample Karn keeps
     * the initial RTO of a silent peer (1 s, also the backoff ceiling): 8 x 1 s at most. */
    run_ms(8 * 1000 + 20);
    CHECK(bad == 0 && link_tx_idle(&host) && dev.link.rx_ack == host.tx_next,
          "link_tx into 0..7 bytes: -ENOSPC, nothing written past the buffer; the 8 frames "
          "still delivered by retransmission (%d bad)", bad);
}

/* A damaged frame must be answered by an ERR_HINT within a few frame times whatever the
 * clock reads: the host's is the monotonic time since boot, in either half of its 2^32 us
 * cycle. With the last hint's stamp still 0 from init, the signed comparison held the hint
 * back for the whole upper half (2^31 to 2^32 us of uptime), so a host on such a machine
 * never sent one: a device whose readback frames all arrived damaged heard nothing, backed
 * off and dropped the session (tests/faultproxy/e2e.sh at BER 1e-3). */
static void
test_clock_halves(void)
{
    static const uint32_t starts[] = {0x00001000u, 0x80001000u, 0xFFFFF000u};
    uint8_t w[LINK_MAX_WIRE + 4];

    for (unsigned k = 0; k < sizeof(starts) / sizeof(starts[0]); k++) {
        struct link_hdr h = {LINK_MAGIC_VER, LINK_T_ACK, 0, 0, 0, 0, 16, 0, 0};
        int n, host_hint = 0, dev_hint = 0;
        uint32_t wait = 0;

        now = starts[k];
        pair_up();
        CHECK(link_get_state(&host) == LINK_S_UP, "clock at 0x%08lx: the pair is up",
              (unsigned long)starts[k]);
        /* A damaged frame to each side: one flipped bit, the CRC catches it. */
        h.session = host.session;
        n = wire_frame_encode(w, sizeof(w), &h, NULL, 0);
        w[n / 2] ^= 0x10;
        link_rx(&host, w, (size_t)n, now);
        app_rx(&dev, w, (size_t)n, now);
        wait = link_next_timeout(&host, now);
        for (unsigned ms = 0; ms < 10 && !(host_hint && dev_hint); ms++) {
            collect();
            for (unsigned i = 0; i < to_dev.count; i++) {
                host_hint |= peek(&to_dev, i, &h, NULL, NULL) == 0 && (h.flags & LINK_F_ERR_HINT);
            }
            for (unsigned i = 0; i < to_host.count; i++) {
                dev_hint |= peek(&to_host, i, &h, NULL, NULL) == 0 && (h.flags & LINK_F_ERR_HINT);
            }
            deliver_all();
            now += 1000;
        }
        CHECK(host_hint && dev_hint && wait <= host.frame_us,
              "clock at 0x%08lx: a damaged frame gets an ERR_HINT from the host (%d) and the "
              "device (%d) within 10 ms; the host's next timeout %lu us <= a frame time",
              (unsigned long)starts[k], host_hint, dev_hint, (unsigned long)wait);
    }
    now = 0;
}

/* A window lost whole: after one RTO the host resends every frame of it if the device has
 * sent an ERR_HINT since they went out (alive, dropping damaged frames), and only the oldest
 * if it has been silent (stalled: the others are likely in its queue). */
static void
test_window_lost(void)
{
    for (int hinted = 0; hinted <= 1; hinted++) {
        struct link_hdr h;
        uint8_t w[LINK_MAX_WIRE + 4];
        unsigned resent = 0, q;
        int n;

        pair_up();
        q = host_send_states(4);
        collect_side(0);
        to_dev.count = 0; /* all four lost on the line */
        if (hinted) {
            struct link_hdr a = {LINK_MAGIC_VER, LINK_T_ACK, 0, host.session, 0, host.rx_ack,
                                 8, 0, 0};

            n = wire_frame_encode(w, sizeof(w), &a, NULL, 0);
            w[n / 2] ^= 0x10;
            app_rx(&dev, w, (size_t)n, now); /* damage seen by the device: it hints */
            now += 1000;
            collect_side(1);
            CHECK(to_host.count > 0 && peek(&to_host, 0, &h, NULL, NULL) == 0 &&
                      (h.flags & LINK_F_ERR_HINT),
                  "window lost: the device's ack carries ERR_HINT");
            deliver_all();
        }
        unsigned seen = 0; /* the frames resent, by seq relative to the first */
        uint16_t first = host.peer_ack;

        /* up to one RTO (the loss probe may go first): no sample yet, so 1 s for a silent
         * device, the line's 3 frame times + 20 ms once it has hinted */
        for (unsigned ms = 0; ms < 1100; ms++) {
            collect_side(0);
            for (unsigned i = 0; i < to_dev.count; i++) {
                if (peek(&to_dev, i, &h, NULL, NULL) == 0 && h.type == LINK_T_SET_STATE &&
                    (h.flags & LINK_F_RETX) && (uint16_t)(h.seq - first) < 16u) {
                    seen |= 1u << (uint16_t)(h.seq - first);
                }
            }
            to_dev.count = 0;
            now += 1000;
            if (host.stats.c[LINK_C_RTO] > 0) {
                break;
            }
        }
        for (unsigned b = seen; b != 0; b &= b - 1) {
            resent++;
        }
        CHECK(q == 4 && resent == (hinted ? 4u : 1u),
              "window of 4 lost, %s: up to the first RTO, %u different frames resent (want %u)",
              hinted ? "an ERR_HINT since" : "the device silent", resent, hinted ? 4u : 1u);
        run_ms(5000); /* silent, no sample: one 1 s RTO per frame of the window at most */
        CHECK(link_tx_idle(&host) && dev.link.rx_ack == host.tx_next,
              "  and the line repaired, the window is delivered (ack %u)", dev.link.rx_ack);
    }
}

int
main(void)
{
    test_api();
    test_handshake();
    test_bad_input();
    test_arq();
    test_app();
    test_clock_halves();
    test_window_lost();
    return check_done();
}
