/*
 * firmware/link/link.c - the TRILINK v1 endpoint (API and contract in link.h, protocol in
 * firmware/link/PROTOCOL.md).
 *
 * Structure: rx side (decoder -> validation -> session -> handshake / ack processing ->
 * reorder window -> in-order delivery queue), tx side (control frames, retransmissions, new
 * data, acks; one wire frame per link_tx call) and the timers that drive both. No I/O, no
 * clock, no allocation; every loop is bounded by LINK_MAX_SLOTS or by the bytes handed in.
 */
#include "firmware/link/link.h"

#include <errno.h>
#include <string.h>

#include "firmware/link/crc32c.h"

/* Control frames pending for link_tx (struct link.ctl). */
#define CTL_ANNOUNCE  0x01u
#define CTL_HELLO     0x02u
#define CTL_HELLO_ACK 0x04u
#define CTL_RESET     0x08u
#define CTL_PONG      0x10u
#define CTL_PING      0x20u

#define OWN_FREE     0u
#define OWN_LANDING  1u
#define OWN_REORDER  2u
#define OWN_DELIVER  3u

#define IDLE_SYNC_US 1000u /* leading 0x00 after this much idle (PROTOCOL.md "Framing") */
#define ERR_BURST    10u   /* token bucket depth for ERROR replies */

static int
time_ge(uint32_t a, uint32_t b)
{
    return (int32_t)(a - b) >= 0;
}

/* At least d us since an event stamped `since` that may be arbitrarily old (the last ERR_HINT
 * sent, the last retransmission). time_ge() against since + d answers wrongly for half of
 * every 2^32 us once `since` is more than 2^31 us (35.8 min) behind, or still 0 from init:
 * on a host, whose clock is the monotonic time since boot, that half began at once, so no
 * ERR_HINT ever went out (tests/link/test_endpoint.c, test_clock_halves). The unsigned
 * elapsed time is wrong only in the first d us of each 71.6 min. */
static int
elapsed_ge(uint32_t now_us, uint32_t since, uint32_t d)
{
    return now_us - since >= d;
}

static void
bump(struct link *l, enum link_ctr c)
{
    if (l->stats.c[c] != UINT32_MAX) {
        l->stats.c[c]++;
    }
}

static uint8_t
window(const struct link *l)
{
    return l->cfg.rx_slots;
}

/* Credit we advertise: reserved free slots beyond rx_ack. */
static uint8_t
credit(const struct link *l)
{
    return (uint8_t)(window(l) - l->dl_count);
}

static uint32_t
rto_min(const struct link *l)
{
    return 2u * l->frame_us + 2000u;
}

/* The RTO before the first round-trip sample. A silent peer gets RFC 6298 2.1's
 * conservative 1 s (the backoff ceiling): a session's first data frame is answered only after
 * the peer's own first-frame setup, and a device on a starved host answers late (QEMU under
 * -icount on a loaded 2-core machine: 250-450 ms, where 3 frame times + 20 ms, 88 ms at
 * 115200, timed the first frame out spuriously in every render; tests/link/test_endpoint.c
 * checks a first answer after 450 ms). A peer that reports a damaged frame (ERR_HINT) is
 * alive and the line is what loses frames: it gets the line's own figure, rto_line_initial, at once
 * (process_hint), since 1 s per loss until the first sample made a BER 1e-3 line with resets
 * 35-50 % slower (sim, 921600, resets every 500-3000 frames). */
static uint32_t
rto_initial(const struct link *l)
{
    (void)l;
    return LINK_RTO_MAX_US;
}

static uint32_t
rto_line_initial(const struct link *l)
{
    return 3u * l->frame_us + 20000u;
}

/* ---- receive buffers ---- */

static void
rx_clear(struct link *l)
{
    memset(l->owner, OWN_FREE, sizeof(l->owner));
    for (unsigned i = 0; i < LINK_MAX_SLOTS; i++) {
        l->reorder[i] = -1;
        l->deliver[i] = -1;
    }
    l->dl_head = 0;
    l->dl_count = 0;
    l->landing = 0;
    l->owner[0] = OWN_LANDING;
    cobs_dec_init(&l->dec, l->rxbuf[0], LINK_MAX_FRAME);
    l->rx_bad = 0;
    l->rx_ack = 0;
    l->ack_pending = 0;
    l->ack_now = 0;
    l->err_hint = 0;
    l->dup_seen = 0;
    l->rx_errors = 0;
    l->rx_since_ack = 0;
}

/* Give the decoder a fresh landing buffer (one is always free: see the slot invariant in
 * PROTOCOL.md "Flow control"). Called once per accepted reliable frame, so it also keeps the
 * SLOTS_HWM counter: the most receive slots ever held at once (reordered or delivered and not
 * yet released), which tells whether the advertised window was ever used up. */
static void
new_landing(struct link *l)
{
    uint32_t held = 0;

    /* Every buffer not free holds a message now, the landing one included: it was just
     * accepted and is about to be reordered or delivered. */
    for (unsigned i = 0; i <= window(l); i++) {
        held += l->owner[i] != OWN_FREE;
    }
    if (held > l->stats.c[LINK_C_SLOTS_HWM]) {
        l->stats.c[LINK_C_SLOTS_HWM] = held;
    }
    for (unsigned i = 0; i <= window(l); i++) {
        if (l->owner[i] == OWN_FREE) {
            l->owner[i] = OWN_LANDING;
            l->landing = (uint8_t)i;
            cobs_dec_reset(&l->dec, l->rxbuf[i], LINK_MAX_FRAME);
            return;
        }
    }
    /* Unreachable by the invariant; keep the old buffer rather than write anywhere else. */
    cobs_dec_reset(&l->dec, l->rxbuf[l->landing], LINK_MAX_FRAME);
}

/* ---- session ---- */

static void
tx_clear(struct link *l)
{
    for (unsigned i = 0; i < LINK_MAX_SLOTS; i++) {
        l->tx[i].used = 0;
    }
    l->tx_next = 0;
    l->sack_high = 0;
    l->rack_valid = 0;
    l->peer_ack = 0;
    l->peer_edge = 0;
    l->srtt = 0;
    l->rttvar = 0;
    l->min_rtt = 0;
    l->rto_floor = 0;
    l->spur_delay = 0;
    l->rto = rto_initial(l);
    l->rto_count = 0;
}

static void
session_drop(struct link *l, uint32_t now_us)
{
    rx_clear(l);
    tx_clear(l);
    l->state = LINK_S_IDLE;
    l->ctl &= (uint8_t)(CTL_RESET | CTL_HELLO_ACK);
    l->timer_at = now_us;
    if (l->cfg.role == LINK_ROLE_DEVICE) {
        l->ctl |= CTL_ANNOUNCE;
    }
}

void
link_init(struct link *l, const struct link_config *cfg, uint32_t now_us)
{
    memset(l, 0, sizeof(*l));
    l->cfg = *cfg;
    if (l->cfg.rx_slots == 0) {
        l->cfg.rx_slots = 8;
    }
    if (l->cfg.rx_slots > LINK_MAX_SLOTS) {
        l->cfg.rx_slots = LINK_MAX_SLOTS;
    }
    link_set_byte_time(l, l->cfg.byte_time_ns); /* 0: 115200 8N1 */
    if (cfg->caps != NULL) {
        l->caps = *cfg->caps;
    }
    l->nonce = cfg->nonce_seed;
    l->err_tokens_at = now_us - ERR_BURST * LINK_ERR_RATE_US;
    session_drop(l, now_us);
    l->ctl = 0;
    if (l->cfg.role == LINK_ROLE_DEVICE) {
        l->ctl = CTL_ANNOUNCE;
    }
    l->timer_at = now_us;
}

void
link_set_byte_time(struct link *l, uint32_t byte_time_ns)
{
    l->cfg.byte_time_ns = byte_time_ns != 0 ? byte_time_ns : 86806u;
    l->frame_us = (uint32_t)(((uint64_t)LINK_MAX_WIRE * l->cfg.byte_time_ns + 999u) / 1000u);
}

void
link_connect(struct link *l, uint32_t now_us)
{
    session_drop(l, now_us);
    l->nonce = (uint16_t)(l->nonce * 25173u + 13849u);
    if (l->nonce == 0) {
        l->nonce = 1;
    }
    l->state = LINK_S_HELLO;
    l->hello_tries = 0;
    l->ctl |= CTL_HELLO;
    l->timer_at = now_us;
}

void
link_reset(struct link *l, uint8_t reason)
{
    if (l->state == LINK_S_UP) {
        l->reset_reason = reason;
        l->reset_session = l->session;
        l->ctl |= CTL_RESET;
    }
    session_drop(l, l->last_tx_at);
}

static void
queue_error(struct link *l, uint16_t code, uint8_t ref_type, uint16_t ref_seq,
            uint32_t detail, uint8_t session, uint32_t now_us)
{
    uint32_t floor = now_us - ERR_BURST * LINK_ERR_RATE_US;

    if (!time_ge(l->err_tokens_at, floor)) {
        l->err_tokens_at = floor;
    }
    if (!time_ge(now_us, l->err_tokens_at + LINK_ERR_RATE_US) || l->err_n >= 2) {
        bump(l, LINK_C_RATE_LIMITED);
        return;
    }
    l->err_tokens_at += LINK_ERR_RATE_US;
    l->err_q[l->err_n].code = code;
    l->err_q[l->err_n].ref_type = ref_type;
    l->err_q[l->err_n].ref_seq = ref_seq;
    l->err_q[l->err_n].detail = detail;
    l->err_session[l->err_n] = session;
    l->err_n++;
}

int
link_send_error(struct link *l, uint16_t code, uint8_t ref_type, uint16_t ref_seq,
                uint32_t detail, uint32_t now_us)
{
    uint32_t before = l->stats.c[LINK_C_RATE_LIMITED];

    queue_error(l, code, ref_type, ref_seq, detail, l->state == LINK_S_UP ? l->session : 0,
                now_us);
    return l->stats.c[LINK_C_RATE_LIMITED] != before ? -EAGAIN : 0;
}

/* ---- ack processing (sender side) ---- */

static struct link_txslot *
slot_of(struct link *l, uint16_t seq)
{
    struct link_txslot *s = &l->tx[seq % LINK_MAX_SLOTS];

    return (s->used && s->seq == seq) ? s : NULL;
}

static void
rtt_sample(struct link *l, uint32_t r)
{
    if (l->min_rtt == 0 || r < l->min_rtt) {
        l->min_rtt = r > 0 ? r : 1;
    }
    if (l->srtt == 0) {
        l->srtt = r > 0 ? r : 1;
        l->rttvar = r / 2;
    } else {
        uint32_t d = l->srtt > r ? l->srtt - r : r - l->srtt;

        l->rttvar = (3u * l->rttvar + d) / 4u;
        l->srtt = (7u * l->srtt + r) / 8u;
        if (l->srtt == 0) {
            l->srtt = 1;
        }
    }
}

static void
rto_update(struct link *l)
{
    uint32_t r = l->srtt == 0 ? rto_initial(l) : l->srtt + 4u * l->rttvar;

    if (r < rto_min(l)) {
        r = rto_min(l);
    }
    if (r < l->rto_floor) {
        r = l->rto_floor;
    }
    if (r > LINK_RTO_MAX_US) {
        r = LINK_RTO_MAX_US;
    }
    l->rto = r;
}

/* A valid round-trip sample (Karn: from a frame sent once, at its cumulative ack or its SACK):
 * the smoothed figures learn it, the floor learnt from spurious RTOs fades a step, and the RTO
 * is recomputed, which also ends a backoff. Both kinds of sample must reach the RTO: on a
 * lossy line nearly every frame is either resent or SACKed before the cumulative ack covers
 * it, and with SACK samples feeding only SRTT a backed-off RTO stayed at its 1 s ceiling for
 * the rest of a readback (tests/faultproxy/e2e.sh at BER 1e-3: one resend every ~12 s of wall
 * time from a QEMU device, whose -icount clock runs ~10x slower than the wall). */
static void
rtt_take(struct link *l, uint32_t r)
{
    l->rto_floor -= l->rto_floor >> 7; /* the floor fades over ~128 samples */
    rtt_sample(l, r);
    rto_update(l);
}

/* RACK: the newest transmission known delivered. A retransmitted frame acked sooner than
 * the smallest round trip after its copy went out was delivered by its original (RFC 8985
 * 6.2 step 2): taking the copy's time would call every frame sent between the two lost (a
 * stalled peer's whole window, resent for nothing). */
static void
rack_update(struct link *l, const struct link_txslot *s, uint32_t now_us)
{
    if (!s->sent || (s->retx && (uint32_t)(now_us - s->sent_at) < l->min_rtt)) {
        return;
    }
    if (!l->rack_valid || time_ge(s->sent_at, l->rack_sent)) {
        l->rack_sent = s->sent_at;
        l->rack_valid = 1;
    }
}

static void
process_ack(struct link *l, uint16_t ack, uint8_t cr, uint32_t now_us)
{
    uint16_t edge = (uint16_t)(ack + cr);
    int advanced = 0;
    uint32_t sample = 0, spur = 0;
    int have_sample = 0;

    /* An ack older than the one we have (reordered frame) or beyond what we sent is ignored. */
    if (wire_seq_diff(ack, l->peer_ack) < 0 || wire_seq_diff(l->tx_next, ack) < 0) {
        return;
    }
    while (l->peer_ack != ack) {
        struct link_txslot *s = slot_of(l, l->peer_ack);

        if (s != NULL) {
            /* Karn: no sample from a retransmitted frame; none either from one the peer
             * already SACKed (it waited for a hole, its sample was taken at the SACK). */
            if (s->sent && !s->retx && !s->sacked) {
                sample = now_us - s->sent_at;
                have_sample = 1;
            }
            rack_update(l, s, now_us);
            /* Resent, and nothing from the peer arrived damaged since the original went
             * out (so no ack of ours was lost): if the peer says it got a copy twice
             * (LINK_F_DUP), the original arrived, and this is how long it really took. */
            if (s->retx && s->damage_mark == l->rx_damage) {
                spur = now_us - s->first_at;
            }
            s->used = 0;
            l->fer -= l->fer >> 5; /* an acked frame: a success for the error estimate */
        }
        l->peer_ack++;
        advanced = 1;
    }
    if (wire_seq_diff(l->sack_high, l->peer_ack) < 0) {
        l->sack_high = l->peer_ack;
    }
    /* The right edge never moves backwards (a reordered frame may carry an older one). */
    if (wire_seq_diff(edge, l->peer_edge) > 0) {
        l->peer_edge = edge;
    }
    if (advanced) {
        l->tlp_armed = 1;
        l->acked_at = now_us;
        if (spur != 0) {
            l->spur_delay = spur; /* the candidate until LINK_F_DUP or a newer one */
        }
        /* Karn's algorithm in full: an ack without a sample (every frame it covers was
         * retransmitted, or SACKed and sampled then) keeps a backed-off RTO. Recomputing it from the old SRTT there let
         * a slow peer's queue grow into a storm: every frame timed out again, none gave a
         * sample, and SRTT never learnt the longer round trip (issue 16, a pty with a
         * stalled QEMU: 3038 retransmissions of 3305 frames). */
        if (have_sample) {
            rtt_take(l, sample);
        }
    }
}

/* A spurious retransmission: the peer got a frame twice (LINK_F_DUP) that we had resent
 * while nothing from the peer arrived damaged, so no ack of ours was lost: the original was
 * delivered and the peer was slow or stalled, not the line lossy (Eifel detection, RFC 3522,
 * with the flag in place of timestamps). A lost ack makes the peer see a copy twice too,
 * but on a serial line a lost frame arrives damaged (CRC, COBS, length), and that case is
 * left out: it must not raise the timer. Response (RFC 4015 in spirit): no RTO or probe
 * shorter than what the original took, plus a quarter, until ~128 fresh samples say
 * otherwise; the backoff is undone down to that. */
static void
spurious_rto(struct link *l)
{
    uint32_t floor = l->spur_delay + l->spur_delay / 4u;

    l->spurious++;
    l->spur_delay = 0;
    if (floor > LINK_RTO_MAX_US) {
        floor = LINK_RTO_MAX_US;
    }
    if (floor > l->rto_floor) {
        l->rto_floor = floor;
    }
    rto_update(l);
}

/* SACK relative to ack (the ACK frame's own cumulative ack): bit i = seq ack+1+i held. */
static void
process_sack(struct link *l, uint16_t ack, uint32_t sack, uint32_t now_us)
{
    uint32_t rtt = l->srtt != 0 ? l->srtt : l->frame_us;
    int highest = -1;

    if (ack != l->peer_ack) {
        return; /* a reordered, older ACK: its bitmap is relative to another base */
    }
    for (int i = 0; i < 32; i++) {
        if (sack & (1u << i)) {
            struct link_txslot *s = slot_of(l, (uint16_t)(ack + 1u + (unsigned)i));

            if (s != NULL && !s->sacked) {
                s->sacked = 1;
                rack_update(l, s, now_us);
                if (wire_seq_diff(s->seq, l->sack_high) > 0) {
                    l->sack_high = s->seq;
                }
                if (s->sent && !s->retx) {
                    rtt_take(l, now_us - s->sent_at);
                }
            }
            highest = i;
        }
    }
    /* Fast retransmit: every hole below the highest SACKed frame (offset j from ack; j = 0
     * is the cumulative hole), at most once per RTT per frame. */
    for (int j = 0; j <= highest; j++) {
        struct link_txslot *s = slot_of(l, (uint16_t)(ack + (unsigned)j));

        if (j > 0 && (sack & (1u << (j - 1)))) {
            continue;
        }
        if (s != NULL && s->sent && !s->sacked && !s->fast &&
            time_ge(now_us, s->sent_at + rtt)) {
            s->fast = 1;
        }
    }
}

/* ERR_HINT: the peer dropped a damaged frame; retransmit the oldest unacked one if it should
 * have been acked by now and nothing was retransmitted in the last half RTT. */
static void
process_hint(struct link *l, uint32_t now_us)
{
    struct link_txslot *s = slot_of(l, l->peer_ack);
    uint32_t rtt = l->srtt != 0 ? l->srtt : l->frame_us;

    l->hints_rx++;
    if (l->srtt == 0 && l->rto_count == 0 && l->rto > rto_line_initial(l)) {
        l->rto = rto_line_initial(l); /* alive and damaging: see rto_initial */
    }

    if (s != NULL && s->sent && !s->sacked && time_ge(now_us, s->sent_at + rtt) &&
        elapsed_ge(now_us, l->last_retx_at, rtt / 2u)) {
        s->fast = 1;
    }
}

/* ---- handshake ---- */

/* What both sides do when a session opens (the device on HELLO, the host on HELLO_ACK): up,
 * the peer's credit edge from the header, both liveness clocks from now. */
static void
session_up(struct link *l, const struct link_hdr *h, uint32_t now_us)
{
    l->state = LINK_S_UP;
    l->peer_edge = h->credit;
    l->heard_at = now_us;
    l->acked_at = now_us;
    l->events |= LINK_EV_UP;
    bump(l, LINK_C_HANDSHAKES);
}

static void
on_hello(struct link *l, const struct link_hdr *h, const uint8_t *p, uint32_t now_us)
{
    struct msg_hello m;

    if (l->cfg.role != LINK_ROLE_DEVICE || msg_hello_get(p, h->len, &m) < 0) {
        bump(l, LINK_C_UNSUPPORTED);
        return;
    }
    if (l->state == LINK_S_UP && m.nonce == l->nonce) {
        /* our HELLO_ACK was lost (or this is the attempt's second HELLO): repeat it, keep
         * the session */
        if (!(l->ctl & CTL_HELLO_ACK)) {
            l->copies_left = 1;
        }
        l->ctl |= CTL_HELLO_ACK;
        return;
    }
    if (l->state == LINK_S_UP) {
        l->events |= LINK_EV_PEER_RESET;
    }
    session_drop(l, now_us);
    l->ctl &= (uint8_t)~CTL_ANNOUNCE;
    if (l->cfg.boot_id == 0) {
        /* No RTC: the boot id is fixed now, once per boot, from the time the first HELLO
         * arrived (the host's pace, not the firmware's) and the host's random nonce. */
        l->cfg.boot_id = link_boot_id((uint64_t)now_us << 16 | m.nonce);
    }
    l->nonce = m.nonce;
    l->session = (uint8_t)(l->last_session % 255u + 1u);
    l->last_session = l->session;
    /* Sent twice: one lost HELLO_ACK (90 bytes, 8 % of them at BER 1e-4) would otherwise
     * cost a whole 200 ms attempt. */
    l->copies_left = LINK_HELLO_ACK_COPIES;
    l->ctl |= CTL_HELLO_ACK;
    session_up(l, h, now_us);
}

static void
on_hello_ack(struct link *l, const struct link_hdr *h, const uint8_t *p, uint32_t now_us)
{
    struct msg_hello_ack m;

    if (l->cfg.role != LINK_ROLE_HOST || msg_hello_ack_get(p, h->len, &m) < 0) {
        bump(l, LINK_C_UNSUPPORTED);
        return;
    }
    if (l->state != LINK_S_HELLO || m.nonce != l->nonce || m.session == 0) {
        return; /* stale or duplicate */
    }
    if (m.major != LINK_PROTO_MAJOR) {
        l->state = LINK_S_FAILED;
        l->ctl &= (uint8_t)~CTL_HELLO;
        l->events |= LINK_EV_VERSION;
        return;
    }
    if (l->peer_boot_known && m.boot_id != l->peer_boot_id) {
        l->events |= LINK_EV_PEER_RESET;
        bump(l, LINK_C_PEER_RESETS);
    }
    l->caps = m;
    l->peer_boot_id = m.boot_id;
    l->peer_boot_known = 1;
    l->session = m.session;
    l->ctl &= (uint8_t)~CTL_HELLO;
    l->peer_ack = 0;
    l->rto_count = 0;
    l->timer_at = now_us;
    session_up(l, h, now_us);
}

static void
on_announce(struct link *l, const struct link_hdr *h, const uint8_t *p, uint32_t now_us)
{
    struct msg_announce m;

    if (l->cfg.role != LINK_ROLE_HOST || msg_announce_get(p, h->len, &m) < 0) {
        bump(l, LINK_C_UNSUPPORTED);
        return;
    }
    l->events |= LINK_EV_ANNOUNCE;
    if (l->state == LINK_S_UP) {
        /* A device in a session never announces: it rebooted or dropped the session. */
        l->events |= LINK_EV_PEER_RESET;
        bump(l, LINK_C_PEER_RESETS);
        session_drop(l, now_us);
    }
    /* boot_id 0: a device without an RTC that has not chosen its id yet (it does at the
     * first HELLO); it booted since any session we knew, which ANNOUNCE says anyway. */
    l->peer_boot_id = m.boot_id;
    l->peer_boot_known = m.boot_id != 0;
}

/* ---- receive path ---- */

/* Accept reliable frame (in the landing buffer) into the window. */
static void
rx_reliable(struct link *l, const struct link_hdr *h, uint32_t now_us)
{
    int d = wire_seq_diff(h->seq, l->rx_ack);

    if (d < 0) {
        bump(l, LINK_C_DUP); /* our ack was lost, or the copy was spurious: re-ack, never
                                re-execute, and say so (LINK_F_DUP) */
        l->ack_pending = l->ack_now = 1;
        l->dup_seen = 1;
        return;
    }
    if (d >= credit(l)) {
        bump(l, d < window(l) ? LINK_C_CREDIT_VIOLATION : LINK_C_OUT_OF_WINDOW);
        l->ack_pending = l->ack_now = 1;
        return;
    }
    if (d > 0 && l->reorder[d] >= 0) {
        bump(l, LINK_C_DUP);
        l->ack_pending = l->ack_now = 1;
        return;
    }
    l->rxlen[l->landing] = (uint8_t)(LINK_OVERHEAD + h->len);
    if (d > 0) {
        l->owner[l->landing] = OWN_REORDER;
        l->reorder[d] = (int8_t)l->landing;
        l->ack_pending = l->ack_now = 1; /* out of order: tell the sender now (SACK) */
        new_landing(l);
        return;
    }
    l->reorder[0] = (int8_t)l->landing;
    new_landing(l);
    /* Deliver the contiguous run starting at rx_ack. */
    while (l->reorder[0] >= 0) {
        int8_t b = l->reorder[0];

        l->owner[(uint8_t)b] = OWN_DELIVER;
        l->deliver[(l->dl_head + l->dl_count) % LINK_MAX_SLOTS] = b;
        l->dl_count++;
        for (unsigned i = 0; i + 1 < LINK_MAX_SLOTS; i++) {
            l->reorder[i] = l->reorder[i + 1];
        }
        l->reorder[LINK_MAX_SLOTS - 1] = -1;
        l->rx_ack++;
    }
    if (!l->ack_pending) {
        l->ack_due = now_us + l->frame_us;
    }
    l->ack_pending = 1;
    if (++l->rx_since_ack >= 2 || (h->flags & LINK_F_ACK_NOW)) {
        l->ack_now = 1;
    }
}

static void
rx_damaged(struct link *l, enum link_ctr c)
{
    bump(l, c);
    l->rx_damage++;
    if (l->state == LINK_S_UP) {
        if (l->rx_errors != 0xFF) {
            l->rx_errors++;
        }
        l->err_hint = 1;
    }
}

static void
rx_frame(struct link *l, size_t n, uint32_t now_us)
{
    const uint8_t *f = l->rxbuf[l->landing];
    const uint8_t *p = f + LINK_HDR_SIZE;
    struct link_hdr h;
    int bad = wire_frame_check(f, n, &h);

    if (bad == LINK_C_BAD_MAGIC) {
        bump(l, LINK_C_BAD_MAGIC);
        if (l->cfg.role == LINK_ROLE_DEVICE) {
            queue_error(l, LINK_E_BAD_VERSION, f[1], 0, LINK_MAGIC_VER, 0, now_us);
        }
        return;
    }
    if (bad == LINK_C_BAD_FLAGS) {
        bump(l, LINK_C_BAD_FLAGS);
        queue_error(l, LINK_E_UNSUPPORTED_FLAG, h.type, h.seq, h.flags, h.session, now_us);
        return;
    }
    if (bad != 0) {
        rx_damaged(l, (enum link_ctr)bad);
        return;
    }
    if (l->cfg.on_frame != NULL) {
        l->cfg.on_frame(l->cfg.hook_ctx, f, n);
    }
    if (LINK_TYPE_IS_SESSIONLESS(h.type)) {
        if (h.session != 0) {
            bump(l, LINK_C_BAD_SESSION);
            return;
        }
        bump(l, LINK_C_FRAMES_RX_OK);
        if (h.type == LINK_T_HELLO) {
            on_hello(l, &h, p, now_us);
        } else if (h.type == LINK_T_HELLO_ACK) {
            on_hello_ack(l, &h, p, now_us);
        } else {
            on_announce(l, &h, p, now_us);
        }
        return;
    }
    /* ERROR(BAD_SESSION) is sent with the session it complains about, from a device that may
     * have none: accept it when it names ours. */
    if (l->state != LINK_S_UP || h.session != l->session) {
        bump(l, LINK_C_BAD_SESSION);
        if (l->cfg.role == LINK_ROLE_DEVICE && h.session != 0) {
            queue_error(l, LINK_E_BAD_SESSION, h.type, h.seq, l->caps.boot_id, h.session,
                        now_us);
        }
        return;
    }
    bump(l, LINK_C_FRAMES_RX_OK);
    l->rto_count = 0;
    l->heard_at = now_us;
    if (h.type != LINK_T_ERROR) {
        process_ack(l, h.ack, h.credit, now_us);
    }
    if ((h.flags & LINK_F_DUP) && l->spur_delay != 0) {
        spurious_rto(l);
    }
    if (h.flags & LINK_F_ERR_HINT) {
        process_hint(l, now_us);
    }
    if (LINK_TYPE_IS_RELIABLE(h.type)) {
        rx_reliable(l, &h, now_us);
        return;
    }
    switch (h.type) {
    case LINK_T_ACK: {
        struct msg_ack a;

        if (msg_ack_get(p, h.len, &a) == 0 && a.has_sack) {
            process_sack(l, h.ack, a.sack, now_us);
            if (a.rx_errors != 0) {
                process_hint(l, now_us);
            }
        }
        break;
    }
    case LINK_T_PING: {
        struct msg_ping m;

        if (msg_ping_get(p, h.len, &m) == 0) {
            l->pong_token = m.token;
            l->ctl |= CTL_PONG;
        }
        break;
    }
    case LINK_T_PONG:
        break; /* ack and credit already taken from the header */
    case LINK_T_RESET:
        l->events |= LINK_EV_PEER_RESET;
        bump(l, LINK_C_PEER_RESETS);
        session_drop(l, now_us);
        break;
    case LINK_T_ERROR:
        if (msg_error_get(p, h.len, &l->last_error) == 0) {
            l->events |= LINK_EV_ERROR;
            if (l->last_error.code == LINK_E_BAD_SESSION && l->cfg.role == LINK_ROLE_HOST) {
                /* The device no longer knows our session: it rebooted or dropped it. */
                l->events |= LINK_EV_PEER_RESET;
                bump(l, LINK_C_PEER_RESETS);
                l->peer_boot_id = l->last_error.detail;
                session_drop(l, now_us);
            }
        }
        break;
    default:
        bump(l, LINK_C_UNSUPPORTED);
        break;
    }
}

void
link_rx(struct link *l, const uint8_t *buf, size_t n, uint32_t now_us)
{
    for (size_t i = 0; i < n; i++) {
        enum cobs_rx r = cobs_dec_byte(&l->dec, buf[i]);

        switch (r) {
        case COBS_MORE:
            break;
        case COBS_EMPTY:
            bump(l, LINK_C_EMPTY);
            l->rx_bad = 0;
            break;
        case COBS_OVERSIZE:
            rx_damaged(l, LINK_C_OVERSIZE);
            break;
        case COBS_BAD:
            rx_damaged(l, LINK_C_COBS_ERR);
            l->rx_bad = 0;
            break;
        case COBS_FRAME:
            if (l->rx_bad) {
                l->rx_bad = 0;
                rx_damaged(l, LINK_C_CRC_ERR);
                break;
            }
            rx_frame(l, l->dec.len, now_us);
            l->dec.len = 0;
            break;
        }
    }
    l->stats.c[LINK_C_BYTES_RX] += (uint32_t)n;
    if (n > 0) {
        l->rx_last_byte = now_us;
    }
}

void
link_rx_mark_bad(struct link *l)
{
    l->rx_bad = 1;
}

/* ---- delivery ---- */

static int
known_type(const struct link *l, uint8_t type)
{
    if (type == LINK_T_CONFIG || type == LINK_T_CONFIG_ACK) { /* a device without the feature
                                                                  answers UNSUPPORTED_TYPE */
        return l->cfg.role == LINK_ROLE_DEVICE ? type == LINK_T_CONFIG &&
                                                     (l->caps.features & MSG_FEAT_BAUD) != 0
                                               : type == LINK_T_CONFIG_ACK;
    }
    /* v1.1 READBACK_RLE (firmware/link/msg_rle.h): the request one way, the answers the other */
    if (type >= LINK_T_READBACK_RLE_REQ && type <= LINK_T_READBACK_RLE_END) {
        return (l->cfg.role == LINK_ROLE_DEVICE) == (type == LINK_T_READBACK_RLE_REQ);
    }
    if (l->cfg.role == LINK_ROLE_DEVICE) {
        return type == LINK_T_STATUS_REQ || type == LINK_T_BEGIN_FRAME ||
               type == LINK_T_TRI_BATCH || type == LINK_T_SET_STATE ||
               type == LINK_T_END_FRAME || type == LINK_T_READBACK_REQ ||
               (type >= LINK_T_MESH_BEGIN && type <= LINK_T_DRAW); /* v1.1 MESH */
    }
    return type == LINK_T_STATUS || type == LINK_T_FRAME_RESULT || type == LINK_T_READBACK_DATA ||
           type == LINK_T_MESH_STATUS || type == LINK_T_MESH_LIST; /* v1.1 MESH */
}

int
link_recv(struct link *l, struct link_msg *m)
{
    while (l->dl_count > 0) {
        uint8_t b = (uint8_t)l->deliver[l->dl_head];
        const uint8_t *f = l->rxbuf[b];
        struct link_hdr h;

        wire_hdr_get(f, &h);
        if (!known_type(l, h.type)) {
            /* Acked at link level (it is in sequence), never executed. */
            bump(l, LINK_C_UNSUPPORTED);
            queue_error(l, LINK_E_UNSUPPORTED_TYPE, h.type, h.seq, 0, l->session,
                        l->rx_last_byte);
            link_recv_done(l);
            continue;
        }
        m->type = h.type;
        m->seq = h.seq;
        m->len = h.len;
        m->payload = f + LINK_HDR_SIZE;
        return 1;
    }
    return 0;
}

void
link_recv_done(struct link *l)
{
    if (l->dl_count == 0) {
        return;
    }
    l->owner[(uint8_t)l->deliver[l->dl_head]] = OWN_FREE;
    l->deliver[l->dl_head] = -1;
    l->dl_head = (uint8_t)((l->dl_head + 1u) % LINK_MAX_SLOTS);
    l->dl_count--;
    /* The window re-opened from zero: say so at once (zero-window deadlock). Otherwise the
     * new credit rides on the next (delayed) ack. */
    if (credit(l) == 1) {
        l->ack_now = 1;
    }
    if (!l->ack_pending) {
        l->ack_due = l->rx_last_byte + l->frame_us;
    }
    l->ack_pending = 1;
}

uint32_t
link_events(struct link *l)
{
    uint32_t e = l->events;

    l->events = 0;
    return e;
}

uint32_t
link_boot_id(uint64_t entropy)
{
    uint64_t h = entropy;

    h ^= h >> 33;
    h *= 0xff51afd7ed558ccdull;
    h ^= h >> 33;
    h *= 0xc4ceb9fe1a85ec53ull;
    h ^= h >> 33;
    return (uint32_t)h != 0 ? (uint32_t)h : 1u;
}

void
link_ping(struct link *l, uint32_t token)
{
    l->ping_token = token;
    l->ctl |= CTL_PING;
}

/* ---- send path ---- */

int
link_send(struct link *l, uint8_t type, const void *payload, size_t len)
{
    struct link_txslot *s;

    if (!LINK_TYPE_IS_RELIABLE(type)) {
        return -EINVAL;
    }
    if (len > LINK_MAX_PAYLOAD) {
        return -EMSGSIZE;
    }
    if (l->state != LINK_S_UP) {
        return -ENOTCONN;
    }
    if (link_send_space(l) == 0) {
        return -EAGAIN;
    }
    s = &l->tx[l->tx_next % LINK_MAX_SLOTS];
    s->used = 1;
    s->sent = 0;
    s->retx = 0;
    s->sacked = 0;
    s->fast = 0;
    s->type = type;
    s->seq = l->tx_next;
    s->len = (uint16_t)len;
    if (len > 0) {
        memcpy(s->payload, payload, len);
    }
    l->tx_next++;
    return 0;
}

unsigned
link_send_space(const struct link *l)
{
    int in_flight, win;

    if (l->state != LINK_S_UP) {
        return 0;
    }
    in_flight = wire_seq_diff(l->tx_next, l->peer_ack);
    win = wire_seq_diff(l->peer_edge, l->tx_next);
    if (in_flight >= (int)LINK_MAX_SLOTS || win <= 0) {
        return 0;
    }
    return (unsigned)((int)LINK_MAX_SLOTS - in_flight < win ? (int)LINK_MAX_SLOTS - in_flight
                                                            : win);
}

int
link_tx_idle(const struct link *l)
{
    return l->tx_next == l->peer_ack;
}

static uint32_t
sack_bits(const struct link *l)
{
    uint32_t bits = 0;

    for (unsigned i = 1; i < LINK_MAX_SLOTS && i <= 32; i++) {
        if (l->reorder[i] >= 0) {
            bits |= 1u << (i - 1u);
        }
    }
    return bits;
}

/* Encode one frame with the current ack/credit into out. */
static int
emit(struct link *l, uint8_t *out, size_t cap, uint8_t type, uint8_t flags, uint8_t session,
     uint16_t seq, const uint8_t *payload, size_t len, uint32_t now_us)
{
    struct link_hdr h;
    size_t lead = 0;
    int n;

    if (!l->tx_started || elapsed_ge(now_us, l->last_tx_at, IDLE_SYNC_US + 1u)) {
        if (cap < 1) {
            return -ENOSPC;
        }
        out[0] = 0x00; /* resynchronise a receiver that may hold a partial frame */
        lead = 1;
    }
    h.magic_ver = LINK_MAGIC_VER;
    h.type = type;
    h.flags = flags;
    h.session = session;
    h.seq = seq;
    h.ack = l->state == LINK_S_UP ? l->rx_ack : 0;
    h.credit = l->state == LINK_S_UP ? credit(l) : window(l);
    h.rsvd = 0;
    if (l->state == LINK_S_UP && l->dup_seen) {
        h.flags |= LINK_F_DUP;
        l->dup_seen = 0;
    }
    if (l->state == LINK_S_UP && l->err_hint && elapsed_ge(now_us, l->hint_at, l->frame_us)) {
        h.flags |= LINK_F_ERR_HINT;
        l->err_hint = 0;
        l->hint_at = now_us;
    }
    n = wire_frame_encode(out + lead, cap - lead, &h, payload, len);
    if (n < 0) {
        return n;
    }
    if (l->state == LINK_S_UP) {
        /* Every frame carries the cumulative ack: nothing else is owed unless SACK is. */
        if (type != LINK_T_ACK && sack_bits(l) == 0) {
            l->ack_pending = 0;
            l->ack_now = 0;
            l->rx_since_ack = 0;
        }
    }
    l->tx_started = 1;
    l->last_tx_at = now_us;
    bump(l, LINK_C_FRAMES_TX);
    l->stats.c[LINK_C_BYTES_TX] += (uint32_t)(n + (int)lead);
    return n + (int)lead;
}

/* One copy of a repeated control frame goes out; the last one clears its request. */
static void
take_copy(struct link *l, uint8_t bit)
{
    if (l->copies_left > 1u) {
        l->copies_left--;
    } else {
        l->copies_left = 0;
        l->ctl &= (uint8_t)~bit;
    }
}

static int
tx_control(struct link *l, uint8_t *out, size_t cap, uint32_t now_us)
{
    uint8_t p[LINK_MAX_PAYLOAD];
    int n;

    if (l->ctl & CTL_RESET) {
        l->ctl &= (uint8_t)~CTL_RESET;
        p[0] = l->reset_reason;
        return emit(l, out, cap, LINK_T_RESET, 0, l->reset_session, 0, p, 1, now_us);
    }
    if (l->ctl & CTL_HELLO_ACK) {
        take_copy(l, CTL_HELLO_ACK);
        if (l->state != LINK_S_UP) {
            return 0;
        }
        l->caps.nonce = l->nonce;
        l->caps.major = LINK_PROTO_MAJOR;
        l->caps.minor = LINK_PROTO_MINOR;
        l->caps.session = l->session;
        l->caps.boot_id = l->cfg.boot_id;
        l->caps.max_frame = LINK_MAX_FRAME;
        l->caps.rx_slots = window(l);
        n = msg_hello_ack_put(p, sizeof(p), &l->caps);
        if (n < 0) {
            return n;
        }
        return emit(l, out, cap, LINK_T_HELLO_ACK, 0, 0, 0, p, (size_t)n, now_us);
    }
    if (l->ctl & CTL_HELLO) {
        struct msg_hello m = {l->nonce, LINK_PROTO_MAJOR, LINK_PROTO_MAJOR, window(l)};

        take_copy(l, CTL_HELLO);
        n = msg_hello_put(p, sizeof(p), &m);
        if (n < 0) {
            return n;
        }
        return emit(l, out, cap, LINK_T_HELLO, 0, 0, 0, p, (size_t)n, now_us);
    }
    if (l->ctl & CTL_ANNOUNCE) {
        struct msg_announce m = {LINK_PROTO_MAJOR, LINK_PROTO_MAJOR, l->cfg.board,
                                 l->cfg.boot_id};

        l->ctl &= (uint8_t)~CTL_ANNOUNCE;
        n = msg_announce_put(p, sizeof(p), &m);
        return emit(l, out, cap, LINK_T_ANNOUNCE, 0, 0, 0, p, (size_t)n, now_us);
    }
    if (l->ctl & (CTL_PONG | CTL_PING)) {
        uint8_t type = (l->ctl & CTL_PONG) ? LINK_T_PONG : LINK_T_PING;
        struct msg_ping m = {type == LINK_T_PONG ? l->pong_token : l->ping_token,
                             l->cfg.boot_id, l->rx_ack, credit(l)};

        l->ctl &= (uint8_t)~(type == LINK_T_PONG ? CTL_PONG : CTL_PING);
        if (l->state != LINK_S_UP) {
            return 0;
        }
        n = msg_ping_put(p, sizeof(p), &m);
        return emit(l, out, cap, type, 0, l->session, 0, p, (size_t)n, now_us);
    }
    if (l->err_n > 0) {
        uint8_t session = l->err_session[0];

        n = msg_error_put(p, sizeof(p), &l->err_q[0]);
        l->err_q[0] = l->err_q[1];
        l->err_session[0] = l->err_session[1];
        l->err_n--;
        return emit(l, out, cap, LINK_T_ERROR, 0, session, 0, p, (size_t)n, now_us);
    }
    return 0;
}

/* ANNOUNCE / HELLO timers, stalled partial frames, and the link-lost rule. */
static void
timers(struct link *l, uint32_t now_us)
{
    if (l->dec.started && time_ge(now_us, l->rx_last_byte + LINK_RX_STALL_US)) {
        bump(l, LINK_C_RX_TIMEOUT);
        cobs_dec_reset(&l->dec, l->rxbuf[l->landing], LINK_MAX_FRAME);
        l->rx_bad = 0;
    }
    if (!time_ge(now_us, l->timer_at)) {
        return;
    }
    if (l->cfg.role == LINK_ROLE_DEVICE && l->state == LINK_S_IDLE) {
        l->ctl |= CTL_ANNOUNCE;
        l->timer_at = now_us + LINK_ANNOUNCE_US;
    } else if (l->cfg.role == LINK_ROLE_HOST && l->state == LINK_S_HELLO) {
        if (l->hello_tries >= LINK_HELLO_TRIES) {
            l->state = LINK_S_FAILED;
            l->events |= LINK_EV_HELLO_FAIL;
            return;
        }
        l->hello_tries++;
        /* Each attempt sends its HELLO twice, back to back (26 bytes each): with one copy, a
         * HELLO damaged on the line cost the whole 200 ms attempt, and 3 attempts were not
         * enough for 1 reset in 10^3 at 115200 with BER 1e-4 (sim S9, seed 60). */
        l->copies_left = LINK_HELLO_COPIES;
        l->ctl |= CTL_HELLO;
        l->timer_at = now_us + LINK_HELLO_US;
    }
}

/* Tail-loss probe threshold: with nothing new to send (so no later frame can reveal a loss
 * by SACK), an unacked frame older than this is presumed lost instead of waiting for the
 * RTO. Twice the smoothed RTT leaves room for the peer's delayed ack. */
static uint32_t
tlp_time(const struct link *l)
{
    uint32_t t = 2u * l->srtt + 4u * l->rttvar + l->frame_us / 4u;

    return t > l->rto_floor ? t : l->rto_floor; /* no probe faster than a learnt stall */
}

/* The retransmission timer (RFC 6298 5.1-5.3) runs for the oldest unacked frame, from its
 * last transmission or the last ack that advanced, whichever is later. A frame behind it
 * gets a timer of its own only once the peer has sent an ERR_HINT since that frame's last
 * transmission: the peer is alive and dropping damaged frames, so a frame it has not acked
 * within an RTO is lost, not queued. Without that evidence frames behind the oldest are
 * resent only by SACK, RACK or the tail-loss probe: when a stalled peer comes back, the
 * window's frames are all in its queue, and a timer per frame had resent every one of them
 * (a window's worth of spurious copies per stall). With it, a line that loses most frames
 * (BER 1e-3, 238-byte readback chunks: 87 %) gets the window resent per expiry instead of
 * one frame: from a device whose clock is slow against the wall (QEMU's -icount under load:
 * 10-100x) one frame per expiry had made the readback take minutes (tests/faultproxy/e2e.sh,
 * firmware/link/PROTOCOL.md section 8). */
static uint32_t
rto_base(const struct link *l, const struct link_txslot *s)
{
    return time_ge(l->acked_at, s->sent_at) ? l->acked_at : s->sent_at;
}

static int
rto_due(const struct link *l, uint16_t q, const struct link_txslot *s, uint32_t now_us)
{
    return (q == l->peer_ack || s->hint_mark != l->hints_rx) &&
           time_ge(now_us, rto_base(l, s) + l->rto);
}

/* 1 if a new frame could go out now (queued and inside the peer's window). */
static int
can_send_fresh(struct link *l)
{
    for (uint16_t q = l->peer_ack; q != l->tx_next; q++) {
        struct link_txslot *s = slot_of(l, q);

        if (s != NULL && !s->sent) {
            return wire_seq_diff(l->peer_edge, q) > 0;
        }
    }
    return 0;
}

static int
tx_data(struct link *l, uint8_t *out, size_t cap, uint32_t now_us)
{
    struct link_txslot *s, *fresh = NULL;
    int idle = l->srtt != 0 && !can_send_fresh(l);

    /* Retransmissions first, oldest first. */
    for (uint16_t q = l->peer_ack; q != l->tx_next; q++) {
        s = slot_of(l, q);
        if (s == NULL) {
            continue;
        }
        if (!s->sent) {
            if (fresh == NULL) {
                fresh = s;
            }
            continue;
        }
        if (s->sacked) {
            continue;
        }
        /* A hole below a SACKed frame, still unacked a full RTT after its last
         * transmission, is lost: resend it without waiting for the RTO (the window may be
         * blocked on it, so no further SACK would trigger a fast retransmit). */
        if (!s->fast && l->srtt != 0 &&
            ((wire_seq_diff(l->sack_high, q) > 0 && !s->retx) ||
             (int32_t)(l->rack_sent - s->sent_at) > (int32_t)(l->frame_us / 8u)) &&
            time_ge(now_us, s->sent_at + l->srtt + 4u * l->rttvar + l->frame_us / 8u)) {
            s->fast = 1;
        }
        if (!s->fast && idle && l->tlp_armed && time_ge(now_us, s->sent_at + tlp_time(l))) {
            s->fast = 1;
            l->tlp_armed = 0; /* one probe per progress; then the RTO and its backoff rule */
        }
        if (s->fast || rto_due(l, q, s, now_us)) {
            uint8_t flags = LINK_F_RETX;

            if (!s->fast) {
                bump(l, LINK_C_RTO);
            }
            if (!s->fast && q == l->peer_ack) {
                /* The oldest frame timed out: back off (RFC 6298 5.5) while the peer is
                 * silent (stalled, rebooting, unplugged). A peer heard from since this
                 * frame went out (typically its ERR_HINT ack for our damaged copy) is
                 * alive and the line is what loses the frame: waiting longer does not
                 * help there, and doubling to 1 s per try left frames undelivered for
                 * > 3 s at BER 1e-3 (sim S1, seed 13). No congestion on a UART. A frame
                 * behind the oldest (rto_due) neither backs off nor counts to LOST. */
                if (l->rto_count > 0 || !time_ge(l->heard_at, s->sent_at + 1u)) {
                    l->rto = l->rto * 2u > LINK_RTO_MAX_US ? LINK_RTO_MAX_US : l->rto * 2u;
                }
                if (++l->rto_count >= LINK_LOST_RTOS) {
                    l->events |= LINK_EV_LOST;
                    bump(l, LINK_C_LINK_LOST);
                    session_drop(l, now_us);
                    return 0;
                }
            } else if (s->fast) {
                bump(l, LINK_C_FAST_RETX);
            }
            s->fast = 0;
            s->retx = 1;
            s->hint_mark = l->hints_rx;
            l->fer += (65536u - l->fer) >> 5; /* a lost frame for the error estimate */
            s->sent_at = now_us;
            l->last_retx_at = now_us;
            bump(l, LINK_C_RETX);
            return emit(l, out, cap, s->type, flags | LINK_F_ACK_NOW, l->session, s->seq,
                        s->payload, s->len, now_us);
        }
    }
    if (fresh != NULL && wire_seq_diff(l->peer_edge, fresh->seq) > 0) {
        uint8_t flags = 0;
        struct link_txslot *next = slot_of(l, (uint16_t)(fresh->seq + 1u));

        /* Last frame we can send for now: ask for an immediate ack. */
        if (next == NULL || wire_seq_diff(l->peer_edge, (uint16_t)(fresh->seq + 1u)) <= 0) {
            flags |= LINK_F_ACK_NOW;
        }
        fresh->sent = 1;
        fresh->sent_at = now_us;
        fresh->first_at = now_us;
        fresh->damage_mark = l->rx_damage;
        fresh->hint_mark = l->hints_rx;
        l->tlp_armed = 1;
        return emit(l, out, cap, fresh->type, flags, l->session, fresh->seq, fresh->payload,
                    fresh->len, now_us);
    }
    return 0;
}

static int
tx_ack(struct link *l, uint8_t *out, size_t cap, uint32_t now_us)
{
    uint8_t p[MSG_ACK_SACK_SIZE];
    struct msg_ack a;
    int n;

    /* A pending ERR_HINT alone is owed only once it is due: emit() clears it only then, so
     * answering it earlier would repeat this ACK on every call (an ACK storm). */
    int hint_due = l->err_hint && elapsed_ge(now_us, l->hint_at, l->frame_us);

    if (!l->ack_pending && !hint_due) {
        return 0;
    }
    if (!l->ack_now && !hint_due && !time_ge(now_us, l->ack_due)) {
        return 0;
    }
    a.sack = sack_bits(l);
    a.has_sack = (a.sack != 0 || l->rx_errors != 0) ? 1 : 0;
    a.rx_errors = l->rx_errors;
    n = msg_ack_put(p, sizeof(p), &a);
    if (n < 0) {
        return n;
    }
    l->rx_errors = 0;
    l->ack_pending = 0;
    l->ack_now = 0;
    l->rx_since_ack = 0;
    return emit(l, out, cap, LINK_T_ACK, 0, l->session, 0, p, (size_t)n, now_us);
}

int
link_tx(struct link *l, uint32_t now_us, uint8_t *out, size_t cap)
{
    int n;

    timers(l, now_us);
    n = tx_control(l, out, cap, now_us);
    if (n != 0 || l->state != LINK_S_UP) {
        return n;
    }
    n = tx_data(l, out, cap, now_us);
    if (n != 0 || l->state != LINK_S_UP) {
        return n;
    }
    return tx_ack(l, out, cap, now_us);
}

uint32_t
link_next_timeout(const struct link *l, uint32_t now_us)
{
    uint32_t best = 1000000u;
    uint32_t t;

#define CONSIDER(at)                                                                         \
    do {                                                                                     \
        t = time_ge(now_us, (at)) ? 0u : (uint32_t)((at) - now_us);                          \
        if (t < best) {                                                                      \
            best = t;                                                                        \
        }                                                                                    \
    } while (0)

    if (l->ctl != 0 || l->err_n != 0) {
        return 0;
    }
    if ((l->cfg.role == LINK_ROLE_DEVICE && l->state == LINK_S_IDLE) ||
        (l->cfg.role == LINK_ROLE_HOST && l->state == LINK_S_HELLO)) {
        CONSIDER(l->timer_at);
    }
    if (l->dec.started) {
        CONSIDER(l->rx_last_byte + LINK_RX_STALL_US);
    }
    if (l->state == LINK_S_UP) {
        if (l->ack_pending) {
            CONSIDER(l->ack_now ? now_us : l->ack_due);
        }
        if (l->err_hint) {
            CONSIDER(elapsed_ge(now_us, l->hint_at, l->frame_us) ? now_us
                                                                 : l->hint_at + l->frame_us);
        }
        for (uint16_t q = l->peer_ack; q != l->tx_next; q++) {
            const struct link_txslot *s = &l->tx[q % LINK_MAX_SLOTS];

            if (!s->used || s->seq != q || s->sacked) {
                continue;
            }
            if (!s->sent) {
                if (wire_seq_diff(l->peer_edge, q) > 0) {
                    return 0;
                }
                continue;
            }
            if (s->fast) {
                CONSIDER(now_us);
            } else if (q == l->peer_ack || s->hint_mark != l->hints_rx) {
                CONSIDER(rto_base(l, s) + l->rto);
            }
            if (l->srtt != 0 && l->tlp_armed) {
                CONSIDER(s->sent_at + tlp_time(l));
            }
            if (l->srtt != 0 && ((wire_seq_diff(l->sack_high, q) > 0 && !s->retx) ||
                                 (int32_t)(l->rack_sent - s->sent_at) >
                                     (int32_t)(l->frame_us / 8u))) {
                CONSIDER(s->sent_at + l->srtt + 4u * l->rttvar + l->frame_us / 8u);
            }
        }
    }
#undef CONSIDER
    return best;
}

/* x^n for x in UQ0.32 (x < 2^32 means < 1), by squaring. */
static uint64_t
pow_q32(uint64_t x, unsigned n)
{
    uint64_t r = 1ull << 32;

    while (n) {
        if (n & 1u) {
            r = (r * x) >> 32;
        }
        x = (x * x) >> 32;
        n >>= 1;
    }
    return r;
}

unsigned
link_batch_hint(struct link *l, unsigned kmax, unsigned rec_size, unsigned fixed)
{
    uint64_t ok, lo = 0, hi = 1ull << 32, best_v = 0, cur_v = 0;
    unsigned best = kmax, w0;

    if (kmax == 0) {
        return 0;
    }
    if (l->batch_k == 0 || l->batch_k > kmax) {
        l->batch_k = (uint8_t)kmax;
    }
    /* Memo of the last call: on a clean line the estimate never moves, and the bisection
     * below (32 steps, each a 64-bit power by squaring) would run again for every batch. */
    if (l->hint_k_in == l->batch_k && l->hint_fer == l->fer && l->hint_kmax == kmax &&
        l->hint_rec == rec_size && l->hint_fixed == fixed) {
        l->batch_k = l->hint_k_out;
        return l->batch_k;
    }
    l->hint_k_in = l->batch_k;
    l->hint_fer = l->fer;
    l->hint_kmax = kmax;
    l->hint_rec = rec_size;
    l->hint_fixed = fixed;
    w0 = l->batch_k * rec_size + fixed;
    ok = (uint64_t)(65536u - l->fer) << 16; /* P(frame ok), UQ0.32 */
    /* Per-byte survival s with s^w0 = ok, by bisection. */
    for (int i = 0; i < 32; i++) {
        uint64_t mid = (lo + hi) / 2;

        if (pow_q32(mid, w0) < ok) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    for (unsigned k = 1; k <= kmax; k++) {
        unsigned w = k * rec_size + fixed;
        uint64_t v = (k * pow_q32(hi, w)) / w;

        if (v > best_v) {
            best_v = v;
            best = k;
        }
        if (k == l->batch_k) {
            cur_v = v;
        }
    }
    if (best_v > cur_v + cur_v / 50u) {
        l->batch_k = (uint8_t)best;
    }
    l->hint_k_out = l->batch_k;
    return l->batch_k;
}
