/*
 * firmware/link/link.h - the TRILINK v1 endpoint: one sans-IO implementation for the firmware
 * (role DEVICE) and the host tool (role HOST).
 *
 * Owns framing state, header validation, the session and handshake (ANNOUNCE / HELLO /
 * HELLO_ACK), selective-repeat ARQ (cumulative ack + 32-bit SACK, RTO with backoff, fast
 * retransmit), receiver credits and every link counter. It does no I/O and reads no clock:
 *   - wire bytes go in with link_rx() and come out with link_tx() (one whole wire frame per
 *     call, delimiter included);
 *   - time is passed in by the caller as a free-running microsecond count (uint32_t, wraps);
 *   - application messages come out in order, exactly once per session, with link_recv() and
 *     STAY in their slot (and out of the advertised credit) until link_recv_done(): credit is
 *     the number of free reserved slots, so a slow consumer throttles the sender and no
 *     accepted frame is ever dropped for lack of space;
 *   - reliable messages go in with link_send(); -EAGAIN means "window or slots full, retry
 *     after link_rx()/link_tx()".
 * All storage is inside struct link (static on the device, no malloc). Integer only.
 *
 * Typical loop (either side):
 *     link_rx(l, bytes, n, now);
 *     while (link_recv(l, &m) > 0) { handle(&m); link_recv_done(l); }
 *     ev = link_events(l);  ... react (replay on LINK_EV_PEER_RESET / LINK_EV_LOST) ...
 *     while ((n = link_tx(l, now, wire, sizeof wire)) > 0) write(fd, wire, n);
 *     sleep at most link_next_timeout(l, now) microseconds or until bytes arrive.
 */
#ifndef FIRMWARE_LINK_LINK_H
#define FIRMWARE_LINK_LINK_H

#include <stddef.h>
#include <stdint.h>

#include "firmware/link/cobs.h"
#include "firmware/link/msg.h"
#include "firmware/link/wire.h"

/* Compile-time capacity (static buffers). The window actually used is link_config.rx_slots
 * (receive) and the peer's credit (send), both <= LINK_MAX_SLOTS. The SACK bitmap is 32 bits
 * wide, so the window must fit in it. */
#ifndef LINK_MAX_SLOTS
#define LINK_MAX_SLOTS 16u
#endif
_Static_assert(LINK_MAX_SLOTS >= 1u && LINK_MAX_SLOTS <= 32u, "window must fit the SACK bitmap");
_Static_assert(COBS_MAX_ENCODED(LINK_MAX_FRAME) + 1u <= LINK_MAX_WIRE, "one wire frame per slot");

enum link_role {
    LINK_ROLE_HOST = 0,
    LINK_ROLE_DEVICE = 1
};

enum link_state {
    LINK_S_IDLE = 0,   /* no session: the device announces; the host waits for link_connect */
    LINK_S_HELLO,      /* host: HELLO sent, waiting for HELLO_ACK                          */
    LINK_S_UP,         /* session established                                              */
    LINK_S_FAILED      /* host: handshake gave up or versions are incompatible              */
};

/* Events, returned (and cleared) by link_events(). */
#define LINK_EV_UP         0x01u /* a session came up (host: HELLO_ACK accepted; device: HELLO) */
#define LINK_EV_PEER_RESET 0x02u /* the peer restarted: host saw ANNOUNCE, a new boot_id or
                                    ERROR(BAD_SESSION); device saw a new HELLO. Everything sent
                                    and not completed must be replayed by the application.   */
#define LINK_EV_LOST       0x04u /* 8 consecutive RTOs with no valid frame: session dropped    */
#define LINK_EV_VERSION    0x08u /* host: the device speaks another major version            */
#define LINK_EV_ERROR      0x10u /* an ERROR frame arrived: see link_last_error()            */
#define LINK_EV_ANNOUNCE   0x20u /* host: an ANNOUNCE arrived (see link_peer_boot_id())      */
#define LINK_EV_HELLO_FAIL 0x40u /* host: no HELLO_ACK after LINK_HELLO_TRIES attempts        */

/* Timing constants (PROTOCOL.md "Reliability"). */
#define LINK_ANNOUNCE_US    500000u /* device: ANNOUNCE period while no session           */
#define LINK_HELLO_US       200000u /* host: HELLO retry period                           */
#define LINK_HELLO_TRIES    10u
#define LINK_HELLO_COPIES   2u      /* host: HELLO frames per attempt, back to back       */
#define LINK_HELLO_ACK_COPIES 2u    /* device: HELLO_ACK frames for a new session        */
#define LINK_RTO_MAX_US     1000000u
#define LINK_LOST_RTOS      8u      /* consecutive RTOs without a valid frame = link lost */
#define LINK_RX_STALL_US    50000u  /* partial frame with no byte for this long: dropped  */
#define LINK_ERR_RATE_US    100000u /* at most 10 ERROR replies per second (token bucket) */

struct link_config {
    enum link_role role;
    uint8_t rx_slots;      /* receive window W (1..LINK_MAX_SLOTS); 0 = default 8          */
    uint32_t byte_time_ns; /* time of one byte on the line (8N1: 10^10 / baud); 0 = 115200 */
    uint32_t boot_id;      /* device: changes on every boot (link_boot_id()); 0: the link
                              picks it at the first HELLO (boards without an RTC); host:
                              ignored                                                   */
    uint16_t nonce_seed;   /* host: seed for HELLO nonces (any value)                      */
    uint16_t board;        /* device: board id for ANNOUNCE                                */
    const struct msg_hello_ack *caps; /* device: capability TLVs for HELLO_ACK (copied)   */
    /* Test hook (NULL in products): called with every decoded frame that passed the CRC and
     * header checks, before the session/window checks. */
    void (*on_frame)(void *ctx, const uint8_t *frame, size_t n);
    void *hook_ctx;
};

/* A delivered application message: valid until link_recv_done(). */
struct link_msg {
    uint8_t type;
    uint16_t seq;
    uint16_t len;
    const uint8_t *payload;
};

struct link_stats {
    uint32_t c[LINK_C_COUNT]; /* indexed by enum link_ctr */
};

/* One reliable frame kept for (re)transmission. */
struct link_txslot {
    uint8_t used;           /* holds a frame not yet cumulatively acked         */
    uint8_t sent;           /* transmitted at least once                       */
    uint8_t retx;           /* retransmitted at least once (Karn: no sample)   */
    uint8_t sacked;         /* the peer holds it (SACK): do not retransmit     */
    uint8_t fast;           /* fast retransmission requested                   */
    uint8_t type;
    uint16_t seq, len;
    uint32_t sent_at;       /* last (re)transmission time, us                  */
    uint32_t first_at;      /* first transmission time, us                     */
    uint8_t damage_mark;    /* link.rx_damage at the first transmission        */
    uint8_t hint_mark;      /* link.hints_rx at the last transmission          */
    uint8_t payload[LINK_MAX_PAYLOAD];
};

struct link {
    struct link_config cfg;
    struct msg_hello_ack caps;   /* device: own capabilities; host: the peer's        */
    enum link_state state;
    uint8_t session, last_session, events;
    uint16_t nonce;
    uint32_t peer_boot_id;
    uint8_t peer_boot_known;
    uint32_t frame_us;           /* time of one maximal wire frame on the line        */

    /* receive: W reorder/delivery slots + 1 landing slot, moved by index (no copies) */
    uint8_t rxbuf[LINK_MAX_SLOTS + 1u][LINK_MAX_FRAME];
    uint8_t rxlen[LINK_MAX_SLOTS + 1u];
    uint8_t owner[LINK_MAX_SLOTS + 1u]; /* 0 free, 1 landing, 2 reorder, 3 delivered */
    int8_t reorder[LINK_MAX_SLOTS]; /* buffer held for seq rx_ack + i, or -1          */
    int8_t deliver[LINK_MAX_SLOTS]; /* delivered in order, not yet released (FIFO)    */
    uint8_t dl_head, dl_count;
    uint8_t landing;                /* buffer the decoder writes into                 */
    struct cobs_dec dec;
    uint8_t rx_bad;                 /* current frame marked bad (UART error)          */
    uint32_t rx_last_byte;
    uint16_t rx_ack;                /* next seq expected from the peer                */
    uint8_t ack_pending, ack_now, err_hint, rx_errors, rx_since_ack;
    uint8_t dup_seen;               /* a duplicate arrived: LINK_F_DUP on the next frame */
    uint8_t rx_damage;              /* damaged frames received (wraps; compared only) */
    uint8_t hints_rx;               /* ERR_HINTs from the peer (wraps; compared only) */
    uint32_t ack_due;               /* delayed ack deadline                           */
    uint32_t hint_at;               /* last ERR_HINT sent (rate limit)                */

    /* send */
    struct link_txslot tx[LINK_MAX_SLOTS]; /* tx[seq % LINK_MAX_SLOTS]                */
    uint16_t tx_next;               /* next seq to assign                             */
    uint16_t peer_ack;              /* peer's cumulative ack                          */
    uint16_t peer_edge;             /* peer's window right edge: ack + credit         */
    uint16_t sack_high;             /* highest seq the peer SACKed (>= peer_ack)      */
    uint32_t rack_sent;             /* send time of the newest frame known delivered  */
    uint8_t rack_valid;
    uint8_t tlp_armed;              /* a tail-loss probe may fire (reset by progress) */
    uint32_t srtt, rttvar, rto;     /* us; srtt == 0 means "no sample yet"            */
    uint32_t min_rtt;               /* smallest sample of the session (0: none)       */
    uint8_t rto_count;              /* consecutive RTOs without a valid frame         */
    uint32_t heard_at;              /* last valid frame of the session from the peer  */
    uint32_t acked_at;              /* last advance of the peer's cumulative ack: the
                                       retransmission timer restarts there (RFC 6298 5.3) */
    uint32_t rto_floor;             /* learnt from spurious RTOs (0: none); decays    */
    uint32_t spur_delay;            /* first send -> ack of a retransmitted frame acked
                                       by its original (0: none), see spurious_rto()   */
    uint32_t spurious;              /* spurious RTOs detected (LINK_F_DUP)            */
    uint32_t last_retx_at;
    uint32_t last_tx_at;
    uint8_t tx_started;

    /* unreliable control frames waiting for link_tx() */
    uint8_t ctl;                    /* CTL_* bits (link.c)                            */
    uint32_t ping_token, pong_token;
    uint8_t reset_reason, reset_session;
    struct msg_error err_q[2];
    uint8_t err_session[2];
    uint8_t err_n;
    uint32_t err_tokens_at;         /* token bucket for ERROR replies                 */
    uint32_t timer_at;              /* ANNOUNCE / HELLO timer                         */
    uint8_t hello_tries;
    uint8_t copies_left;            /* HELLO (host) / HELLO_ACK (device) copies to send */

    struct msg_error last_error;    /* last ERROR received                            */
    struct link_stats stats;

    /* host: frame error rate estimate for link_batch_hint (EWMA, UQ0.16) */
    uint32_t fer;
    uint8_t batch_k;
    /* the last link_batch_hint computation (fer, kmax, rec_size, fixed, batch_k before ->
     * after): the same inputs give the same answer without the bisection */
    uint32_t hint_fer, hint_kmax, hint_rec, hint_fixed;
    uint8_t hint_k_in, hint_k_out;
};

/* Set up an endpoint (no session). The device starts announcing at once. */
void link_init(struct link *l, const struct link_config *cfg, uint32_t now_us);

/* The line rate changed (baud switch, firmware/link/baud.h): byte_time_ns as in link_config
 * (0 = 115200). The timers scale with it; call link_connect (host) or let the next HELLO (device)
 * start the session at the new rate. */
void link_set_byte_time(struct link *l, uint32_t byte_time_ns);

/* 1 once reliable frame seq has been handed to link_tx's caller at least once (or acked). */
static inline int
link_seq_sent(const struct link *l, uint16_t seq)
{
    const struct link_txslot *s = &l->tx[seq % LINK_MAX_SLOTS];

    return !(s->used && s->seq == seq) || s->sent;
}

/* Host: start (or restart) the handshake with a fresh nonce; any session is dropped.
 * Progress is reported by LINK_EV_UP / LINK_EV_HELLO_FAIL / LINK_EV_VERSION. */
void link_connect(struct link *l, uint32_t now_us);

/* Either side: queue a RESET(reason) and drop the session (RESET goes out on the next
 * link_tx). */
void link_reset(struct link *l, uint8_t reason);

/* Feed received wire bytes. Bounded work per byte. */
void link_rx(struct link *l, const uint8_t *buf, size_t n, uint32_t now_us);

/* The transport saw a line error (UART OE/FE/PE/BI or RX ring overflow) in the byte stream:
 * the frame being received is dropped at its delimiter and counted as crc_err. The uart_*
 * counters of PROTOCOL.md live in the UART driver. */
void link_rx_mark_bad(struct link *l);

/* Produce the next wire frame to send (COBS, delimiter included, and a leading 0x00 after
 * idle) into out (cap >= LINK_MAX_WIRE + 1). Returns its length, or 0 when nothing is due.
 * Priority: control frames, due retransmissions, new data, acks. Call until it returns 0
 * whenever the line can take a frame. */
int link_tx(struct link *l, uint32_t now_us, uint8_t *out, size_t cap);

/* Microseconds until link_tx() may have something new to send because of a timer (bounded
 * by 1 s); 0 if it has something now. */
uint32_t link_next_timeout(const struct link *l, uint32_t now_us);

/* Queue a reliable message (type >= 0x09). Returns 0, -ENOTCONN (no session), -EAGAIN
 * (peer window or TX slots full), -EMSGSIZE (len > LINK_MAX_PAYLOAD) or -EINVAL (type). */
int link_send(struct link *l, uint8_t type, const void *payload, size_t len);

/* How many link_send() calls would succeed now (0 when not connected). */
unsigned link_send_space(const struct link *l);

/* 1 when every reliable message sent so far has been acknowledged. */
int link_tx_idle(const struct link *l);

/* Queue an application-level ERROR(code, ref_type, ref_seq, detail); rate-limited (token
 * bucket, 10/s). Returns 0 or -EAGAIN when rate-limited (counted in LINK_C_RATE_LIMITED). */
int link_send_error(struct link *l, uint16_t code, uint8_t ref_type, uint16_t ref_seq,
                    uint32_t detail, uint32_t now_us);

/* Next in-order application message: 1 (m filled), 0 (none). The same message is returned
 * until link_recv_done() releases it. */
int link_recv(struct link *l, struct link_msg *m);
void link_recv_done(struct link *l);

/* Events since the last call (LINK_EV_* bits), cleared on read. */
uint32_t link_events(struct link *l);

/* How many records of rec_size bytes to put in the next frame (1..kmax; the host's TRI_BATCH,
 * the device's READBACK_DATA), from an
 * EWMA of the frame error rate (retransmissions vs. acked frames): maximises
 * k * (1 - e)^wire(k) / wire(k) with e the per-byte error rate and wire(k) = k * rec_size +
 * fixed bytes (header, batch header, CRC, COBS), with 2 % hysteresis (PROTOCOL.md "Adaptive
 * batch size"). Integer only. */
unsigned link_batch_hint(struct link *l, unsigned kmax, unsigned rec_size, unsigned fixed);

/* A boot id (never 0) from entropy the caller has: a board's RTC and cycle counter at boot
 * (firmware/main.c), or the link's own choice at the first HELLO (its arrival time and the
 * host's nonce). A 64-bit finaliser (MurmurHash3 fmix64): every input bit reaches every output
 * bit, so two clocks a nanosecond apart give unrelated ids. */
uint32_t link_boot_id(uint64_t entropy);

/* Host: ask the peer for a PONG (window probe, liveness); token is echoed. */
void link_ping(struct link *l, uint32_t token);

static inline enum link_state
link_get_state(const struct link *l)
{
    return l->state;
}

static inline const struct link_stats *
link_get_stats(const struct link *l)
{
    return &l->stats;
}

/* The retransmission timer's state (RFC 6298 with Karn's rule; PROTOCOL.md section 8), for
 * reports: microseconds, 0 = no RTT sample yet (srtt, min_rtt) or none learnt (rto_floor). */
struct link_timer {
    uint32_t rto_us, srtt_us, rttvar_us, min_rtt_us, rto_floor_us;
    uint32_t spurious; /* retransmissions the peer reported as spurious (LINK_F_DUP) */
};

static inline struct link_timer
link_get_timer(const struct link *l)
{
    struct link_timer t = {l->rto, l->srtt, l->rttvar, l->min_rtt, l->rto_floor, l->spurious};

    return t;
}

/* Host: the device's capabilities from HELLO_ACK (valid once LINK_EV_UP was reported). */
static inline const struct msg_hello_ack *
link_peer_caps(const struct link *l)
{
    return &l->caps;
}

static inline uint32_t
link_peer_boot_id(const struct link *l)
{
    return l->peer_boot_id;
}

static inline const struct msg_error *
link_last_error(const struct link *l)
{
    return &l->last_error;
}

#endif /* FIRMWARE_LINK_LINK_H */
