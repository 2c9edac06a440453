/*
 * firmware/link/baud.c - the baud-rate switch, device and host (contract and sequence in
 * baud.h, protocol in firmware/link/PROTOCOL.md section 8). No I/O, no clock; integer only.
 */
#include "firmware/link/baud.h"

#include <errno.h>

static int
time_ge(uint32_t a, uint32_t b)
{
    return (int32_t)(a - b) >= 0;
}

/* ---- payloads ---- */

int
baud_config_put(uint8_t *p, size_t cap, uint32_t baud)
{
    if (cap < MSG_CONFIG_SIZE) {
        return -EMSGSIZE;
    }
    wire_put32(p + MSG_CONFIG_BAUD, baud);
    return (int)MSG_CONFIG_SIZE;
}

int
baud_config_get(const uint8_t *p, size_t len, uint32_t *baud)
{
    if (len < MSG_CONFIG_SIZE) {
        return -EBADMSG;
    }
    *baud = wire_get32(p + MSG_CONFIG_BAUD);
    return 0;
}

int
baud_config_ack_put(uint8_t *p, size_t cap, const struct baud_config_ack *a)
{
    if (cap < MSG_CONFIG_ACK_SIZE) {
        return -EMSGSIZE;
    }
    wire_put32(p + MSG_CONFIG_ACK_BAUD, a->baud);
    wire_put16(p + MSG_CONFIG_ACK_STATUS, a->status);
    wire_put16(p + MSG_CONFIG_ACK_FALLBACK_MS, a->fallback_ms);
    return (int)MSG_CONFIG_ACK_SIZE;
}

int
baud_config_ack_get(const uint8_t *p, size_t len, struct baud_config_ack *a)
{
    if (len < MSG_CONFIG_ACK_SIZE) {
        return -EBADMSG;
    }
    a->baud = wire_get32(p + MSG_CONFIG_ACK_BAUD);
    a->status = wire_get16(p + MSG_CONFIG_ACK_STATUS);
    a->fallback_ms = wire_get16(p + MSG_CONFIG_ACK_FALLBACK_MS);
    return 0;
}

int
baud_listed(const uint32_t *rates, unsigned n, uint32_t rate)
{
    for (unsigned i = 0; i < n; i++) {
        if (rates[i] == rate) {
            return 1;
        }
    }
    return 0;
}

/* ---- device ---- */

void
baud_dev_init(struct baud_dev *d, uint32_t start, uint32_t now_us)
{
    d->start = d->cur = start;
    d->due = 0;
    d->ack_seq = 0;
    d->session = 0;
    d->since = now_us;
    d->switches = d->fallbacks = 0;
}

void
baud_dev_on_config(struct baud_dev *d, struct link *l, const struct link_msg *m)
{
    struct baud_config_ack a = {d->cur, 0, (uint16_t)(BAUD_FALLBACK_US / 1000u)};
    uint8_t p[MSG_CONFIG_ACK_SIZE];
    uint32_t rate;

    if (baud_config_get(m->payload, m->len, &rate) < 0) {
        a.status = LINK_E_BAD_PAYLOAD;
    } else if (d->due != 0) {
        a.status = LINK_E_RATE_BUSY;
    } else if (!baud_listed(l->caps.rates, l->caps.n_rates, rate)) {
        a.status = LINK_E_BAD_RATE;
    } else {
        a.baud = rate;
    }
    d->ack_seq = l->tx_next;
    if (baud_config_ack_put(p, sizeof(p), &a) < 0 ||
        link_send(l, LINK_T_CONFIG_ACK, p, sizeof(p)) < 0) {
        return; /* the caller checked for a send slot; a session gone meanwhile: nothing to do */
    }
    if (a.status == 0 && rate != d->cur) {
        d->due = rate;
        d->session = l->session;
    }
}

uint32_t
baud_dev_due(struct baud_dev *d, struct link *l, uint32_t now_us)
{
    if (d->due != 0) {
        if (l->state != LINK_S_UP || l->session != d->session) {
            d->due = 0; /* a new HELLO overtook the CONFIG_ACK: that session stays here */
        } else if (link_seq_sent(l, d->ack_seq)) {
            return d->due;
        } else {
            return 0;
        }
    }
    if (d->cur != d->start) {
        uint32_t last = time_ge(l->heard_at, d->since) ? l->heard_at : d->since;

        if (l->state != LINK_S_UP || !time_ge(last + BAUD_FALLBACK_US, now_us)) {
            if (l->state == LINK_S_UP) {
                link_reset(l, LINK_RESET_PROTOCOL); /* the session at this rate is over */
            }
            d->fallbacks++;
            return d->start;
        }
    }
    return 0;
}

uint32_t
baud_dev_wait_us(const struct baud_dev *d, const struct link *l, uint32_t now_us)
{
    uint32_t last, end;

    if (d->due != 0 || d->cur == d->start) {
        return UINT32_MAX; /* a pending switch waits for link_tx, an event, not the clock */
    }
    if (l->state != LINK_S_UP) {
        return 0u;
    }
    last = time_ge(l->heard_at, d->since) ? l->heard_at : d->since;
    end = last + BAUD_FALLBACK_US;
    return time_ge(now_us, end) ? 0u : end - now_us;
}

void
baud_dev_switched(struct baud_dev *d, struct link *l, uint32_t rate, uint32_t now_us)
{
    d->switches += rate != d->start;
    d->cur = rate;
    d->due = 0;
    d->since = now_us;
    link_set_byte_time(l, baud_byte_ns(rate));
}

/* ---- host ---- */

void
baud_host_init(struct baud_host *b, uint32_t start, uint32_t target)
{
    b->start = b->cur = start;
    b->target = target != 0 ? target : start;
    b->st = BH_IDLE;
    b->outcome = BAUD_PENDING;
    b->refused_code = 0;
    b->failed = 0;
    b->deadline = 0;
}

/* A session is up at cur: propose the target if it is not reached and may be. */
static void
propose(struct baud_host *b, struct link *l, uint32_t now_us)
{
    const struct msg_hello_ack *caps = link_peer_caps(l);
    uint8_t p[MSG_CONFIG_SIZE];

    b->st = BH_IDLE;
    if (b->cur == b->target) {
        if (b->outcome == BAUD_PENDING) {
            b->outcome = BAUD_OK;
        }
        return;
    }
    if (b->failed) {
        return;
    }
    if (!(caps->features & MSG_FEAT_BAUD)) {
        b->outcome = BAUD_NO_FEATURE;
        b->failed = 1;
        return;
    }
    if (!baud_listed(caps->rates, caps->n_rates, b->target)) {
        b->outcome = BAUD_NOT_LISTED;
        b->failed = 1;
        return;
    }
    if (baud_config_put(p, sizeof(p), b->target) < 0 ||
        link_send(l, LINK_T_CONFIG, p, sizeof(p)) < 0) {
        return; /* a new session has its whole window: not reached; tried at the next one */
    }
    b->st = BH_CONFIG;
    b->deadline = now_us + BAUD_CONFIG_WAIT_US;
}

uint32_t
baud_host_step(struct baud_host *b, struct link *l, uint32_t ev, const struct link_msg *m,
               uint32_t now_us)
{
    if (m != NULL) {
        struct baud_config_ack a = {0, LINK_E_BAD_PAYLOAD, 0};

        if (m->type != LINK_T_CONFIG_ACK || b->st != BH_CONFIG) {
            return 0; /* stale: an earlier session's answer */
        }
        if (baud_config_ack_get(m->payload, m->len, &a) < 0 || a.status != 0 ||
            a.baud != b->target) {
            b->outcome = BAUD_REFUSED;
            b->refused_code = a.status != 0 ? a.status : LINK_E_BAD_PAYLOAD;
            b->failed = 1;
            b->st = BH_IDLE;
            return 0;
        }
        return b->target;
    }
    if (ev & LINK_EV_UP) {
        if (b->st == BH_TRY) {
            b->outcome = BAUD_OK;
        }
        if (b->st == BH_START && b->failed && b->outcome == BAUD_PENDING) {
            b->outcome = BAUD_FELL_BACK;
        }
        propose(b, l, now_us);
        return 0;
    }
    switch (b->st) {
    case BH_CONFIG:
        /* No CONFIG_ACK: it may have been lost after the device switched; the new rate is
         * tried, and the start rate after it. */
        return time_ge(now_us, b->deadline) ? b->target : 0;
    case BH_TRY:
    case BH_REJOIN:
        if (time_ge(now_us, b->deadline)) {
            if (b->st == BH_TRY) {
                b->failed = 1;
                b->outcome = BAUD_PENDING; /* BAUD_FELL_BACK once up at the start rate */
            }
            return b->start;
        }
        return 0;
    case BH_IDLE:
        baud_host_keepalive(b, l, now_us);
        return 0;
    default:
        return 0;
    }
}

void
baud_host_keepalive(struct baud_host *b, struct link *l, uint32_t now_us)
{
    if (b->st == BH_IDLE && b->cur != b->start && l->state == LINK_S_UP &&
        time_ge(now_us, l->last_tx_at + BAUD_KEEPALIVE_US)) {
        link_ping(l, now_us); /* the device keeps a switched rate only while it hears us */
    }
}

void
baud_host_switched(struct baud_host *b, struct link *l, uint32_t rate, uint32_t now_us)
{
    b->st = rate == b->start ? BH_START : BH_TRY;
    b->cur = rate;
    b->deadline = now_us + BAUD_TRY_US;
    link_set_byte_time(l, baud_byte_ns(rate));
    link_connect(l, now_us);
}

void
baud_host_rejoin(struct baud_host *b, uint32_t now_us)
{
    if (b->st == BH_CONFIG) {
        b->st = BH_IDLE; /* that session is gone; the next one proposes again */
    }
    if (b->st == BH_IDLE && b->cur != b->start) {
        b->st = BH_REJOIN; /* the device may have reset to its start rate */
        b->deadline = now_us + BAUD_TRY_US;
    }
}
