/*
 * tests/fuzz/lib_script.c - the link event-script interpreter (see lib_script.h).
 *
 * Script: a sequence of operations, each an op byte followed by its arguments (missing bytes
 * read as 0). op & 7:
 *   0  reliable frame of the peer: type = rx_types[u8 % n], len u8, payload; seq = the next
 *      seq the target expects, ack = the target's current peer ack, credit 8, right session.
 *   1  the same with a modifier byte m and the fields it selects, in this order:
 *      m&1 raw type u8, m&2 flags u8, m&4 seq delta i8, m&8 ack delta i8, m&16 credit u8,
 *      m&32 session xor u8, m&64 fed in chunks of (u8 % 16 + 1) bytes. The magic stays valid
 *      and the CRC correct (that path is the point; op 3's raw bytes cover the rest).
 *   2  unreliable frame: type from {ACK, PING, PONG, RESET, ERROR, HELLO, HELLO_ACK, ANNOUNCE}
 *      (u8 % 8), len u8, payload; sessionless types get session 0; when op & 0x80 a payload's
 *      first two bytes are replaced by the target's nonce (so HELLO_ACK TLVs get parsed).
 *   3  raw wire bytes: n u8, bytes.
 *   4  time step dt = u16 * 16 us, then the real channel: target's frames to the peer and the
 *      peer's frames back (the peer's application consumes everything).
 *   5  the target's application consumes up to u8 % 10 delivered messages (an application
 *      target: one turn of its main loop, whatever u8 says).
 *   6  the target's application sends tx_types[u8 % n] with len u8 bytes of payload (a bare
 *      link target only; an application target sends its own replies).
 *   7  control, u8 % 5: link_reset, link_connect (host) or a new HELLO (device peer),
 *      link_ping, link_send_error, link_rx_mark_bad.
 * Every operation also advances time by 100 us.
 */
#include "tests/fuzz/lib_script.h"

#include <errno.h>
#include <string.h>

#include "tests/fuzz/fuzz.h"

static struct link host, dev;

static const uint8_t ctl_types[8] = {LINK_T_ACK,   LINK_T_PING,      LINK_T_PONG,
                                     LINK_T_RESET, LINK_T_ERROR,     LINK_T_HELLO,
                                     LINK_T_HELLO_ACK, LINK_T_ANNOUNCE};

struct ctx {
    const struct fz_script *s;
    struct link *t, *peer;
    uint32_t now;
};

static void
to_link(void *c, const uint8_t *b, size_t n)
{
    struct ctx *x = c;

    link_rx(x->peer, b, n, x->now);
}

static void
target_rx(struct ctx *x, const uint8_t *b, size_t n)
{
    if (x->s->ep_rx != NULL) {
        x->s->ep_rx(b, n, x->now);
    } else {
        link_rx(x->t, b, n, x->now);
    }
}

static void
to_target(void *c, const uint8_t *b, size_t n)
{
    target_rx(c, b, n);
}

/* Everything the target sends goes to sink (the peer, or nowhere); bounded like
 * fz_link_drain. */
static void
target_drain(struct ctx *x, void (*sink)(void *c, const uint8_t *b, size_t n))
{
    uint8_t wire[LINK_MAX_WIRE + 1];
    int n;

    if (x->s->ep_tx == NULL) {
        fz_link_drain(x->t, x->now, sink, x);
        return;
    }
    for (int i = 0; i < 64 && (n = x->s->ep_tx(x->now, wire, sizeof(wire))) > 0; i++) {
        FZ_CHECK((size_t)n <= sizeof(wire) && wire[n - 1] == 0,
                 "the application sent %d bytes not ending with the delimiter", n);
        if (sink != NULL) {
            sink(x, wire, (size_t)n);
        }
    }
}

/* A CRC-correct frame to the target, whole or in chunks of chunk bytes. */
static void
feed(struct ctx *x, struct link_hdr *h, const uint8_t *p, size_t len, size_t chunk)
{
    uint8_t wire[LINK_MAX_WIRE + 1];
    int n = wire_frame_encode(wire, sizeof(wire), h, p, len);

    FZ_CHECK(n > 0, "a %zu-byte payload did not encode (%d)", len, n);
    if (chunk == 0) {
        chunk = (size_t)n;
    }
    for (size_t off = 0; off < (size_t)n; off += chunk) {
        target_rx(x, wire + off, (size_t)n - off < chunk ? (size_t)n - off : chunk);
    }
}

/* Host and target to a common session through the real handshake. */
static void
pair_up(struct ctx *x)
{
    struct link_config hc = {.role = LINK_ROLE_HOST, .rx_slots = 16, .nonce_seed = 7};

    if (x->s->ep_init == NULL) {
        fz_link_pair_up(&host, &dev, x->now);
        return;
    }
    x->t = x->s->ep_init(x->now);
    link_init(&host, &hc, x->now);
    link_connect(&host, x->now);
    for (int round = 0; round < 4 && link_get_state(&host) != LINK_S_UP; round++) {
        fz_link_drain(&host, x->now, to_target, x);
        target_drain(x, to_link);
    }
    FZ_CHECK(link_get_state(&host) == LINK_S_UP && link_get_state(x->t) == LINK_S_UP,
             "clean handshake with the application failed (host %d, target %d)",
             link_get_state(&host), link_get_state(x->t));
    (void)link_events(&host);
}

static void
consume(struct ctx *x, unsigned max)
{
    struct link_msg m;

    if (x->s->app == NULL) {
        target_drain(x, to_link); /* one main-loop turn: the application handles, replies */
        return;
    }
    for (unsigned i = 0; i < max && link_recv(x->t, &m) > 0; i++) {
        FZ_CHECK(m.len <= LINK_MAX_PAYLOAD && LINK_TYPE_IS_RELIABLE(m.type),
                 "delivered type %02x len %u", m.type, m.len);
        x->s->app(x->t, &m, x->now);
        link_recv_done(x->t);
    }
}

static void
peer_consume(struct link *p)
{
    struct link_msg m;

    for (int i = 0; i < 64 && link_recv(p, &m) > 0; i++) {
        link_recv_done(p);
    }
}

/* The host application's reaction to link events (as host-tools/tristream/session.c does). */
static void
events(struct ctx *x)
{
    uint32_t ev = x->s->ep_init != NULL ? 0 : link_events(x->t); /* an app reads its own */

    if (x->t->cfg.role == LINK_ROLE_HOST &&
        (ev & (LINK_EV_PEER_RESET | LINK_EV_LOST | LINK_EV_HELLO_FAIL))) {
        link_connect(x->t, x->now);
    }
    (void)link_events(x->peer);
}

static void
frame(struct ctx *x, struct fz_in *in, uint8_t op, int mods)
{
    struct link_hdr h;
    const uint8_t *p;
    uint8_t m = mods ? fz_u8(in) : 0, len, buf[LINK_MAX_PAYLOAD];
    size_t n, chunk = 0;

    memset(&h, 0, sizeof(h));
    h.magic_ver = LINK_MAGIC_VER;
    h.type = x->s->rx_types[fz_u8(in) % x->s->n_rx_types];
    h.seq = x->t->rx_ack;
    h.ack = x->t->peer_ack;
    h.credit = 8;
    h.session = x->t->session;
    if (m & 1u) {
        h.type = fz_u8(in);
    }
    if (m & 2u) {
        h.flags = fz_u8(in);
    }
    if (m & 4u) {
        h.seq = (uint16_t)(h.seq + (int8_t)fz_u8(in));
    }
    if (m & 8u) {
        h.ack = (uint16_t)(h.ack + (int8_t)fz_u8(in));
    }
    if (m & 16u) {
        h.credit = fz_u8(in);
    }
    if (m & 32u) {
        h.session ^= fz_u8(in);
    }
    if (m & 64u) {
        chunk = fz_u8(in) % 16u + 1u;
    }
    len = fz_u8(in);
    n = fz_bytes(in, len > LINK_MAX_PAYLOAD ? LINK_MAX_PAYLOAD : len, &p);
    memcpy(buf, p, n);
    if (!LINK_TYPE_IS_RELIABLE(h.type)) {
        h.seq = 0;
    }
    if (LINK_TYPE_IS_SESSIONLESS(h.type) && !(m & 32u)) {
        h.session = 0;
    }
    if ((op & 0x80u) && n >= 2) {
        wire_put16(buf, x->t->nonce);
    }
    feed(x, &h, buf, n, chunk);
}

static void
control(struct ctx *x, struct fz_in *in)
{
    switch (fz_u8(in) % 5u) {
    case 0:
        link_reset(x->t, LINK_RESET_PROTOCOL);
        break;
    case 1:
        if (x->t->cfg.role == LINK_ROLE_HOST) {
            link_connect(x->t, x->now);
        } else {
            link_connect(x->peer, x->now); /* the host restarts: a new HELLO */
        }
        break;
    case 2:
        link_ping(x->t, fz_u32(in));
        break;
    case 3:
        (void)link_send_error(x->t, fz_u16(in), fz_u8(in), fz_u16(in), fz_u32(in), x->now);
        break;
    default:
        link_rx_mark_bad(x->t);
        break;
    }
}

void
fz_script_run(const struct fz_script *s, const uint8_t *data, size_t size)
{
    struct fz_in in = {data, size};
    struct ctx x = {s, NULL, NULL, 1000};
    const uint8_t *p;
    int steps = 0;

    x.t = s->target_role == LINK_ROLE_HOST ? &host : &dev;
    x.peer = s->target_role == LINK_ROLE_HOST ? &dev : &host;
    pair_up(&x);
    if (s->app_reset != NULL) {
        s->app_reset();
    }
    while (in.n > 0 && steps++ < 4096) {
        uint8_t op = fz_u8(&in), len;
        size_t n;

        switch (op & 7u) {
        case 0:
        case 1:
            frame(&x, &in, op, op & 1u);
            break;
        case 2: {
            struct link_hdr h;
            uint8_t buf[LINK_MAX_PAYLOAD];

            memset(&h, 0, sizeof(h));
            h.magic_ver = LINK_MAGIC_VER;
            h.type = ctl_types[fz_u8(&in) % 8u];
            h.ack = x.t->peer_ack;
            h.credit = 8;
            h.session = LINK_TYPE_IS_SESSIONLESS(h.type) ? 0 : x.t->session;
            len = fz_u8(&in);
            n = fz_bytes(&in, len > LINK_MAX_PAYLOAD ? LINK_MAX_PAYLOAD : len, &p);
            memcpy(buf, p, n);
            if ((op & 0x80u) && n >= 2) {
                wire_put16(buf, x.t->nonce);
            }
            feed(&x, &h, buf, n, 0);
            break;
        }
        case 3:
            len = fz_u8(&in);
            n = fz_bytes(&in, len, &p);
            target_rx(&x, p, n);
            break;
        case 4:
            x.now += (uint32_t)fz_u16(&in) * 16u;
            target_drain(&x, to_link);
            peer_consume(x.peer);
            fz_link_drain(x.peer, x.now, to_target, &x);
            break;
        case 5:
            consume(&x, fz_u8(&in) % 10u);
            break;
        case 6: {
            uint8_t type = s->tx_types[fz_u8(&in) % s->n_tx_types];
            int rc;

            len = fz_u8(&in);
            n = fz_bytes(&in, len > LINK_MAX_PAYLOAD ? LINK_MAX_PAYLOAD : len, &p);
            if (s->ep_tx != NULL) {
                break;
            }
            rc = link_send(x.t, type, p, n);
            FZ_CHECK(rc == 0 || rc == -EAGAIN || rc == -ENOTCONN, "link_send returned %d", rc);
            break;
        }
        default:
            control(&x, &in);
            break;
        }
        x.now += 100u;
        events(&x);
        fz_link_check(x.t);
        fz_link_check(x.peer);
    }
    /* Drain: the application takes everything, the channel runs clean for a while. */
    for (int i = 0; i < 8; i++) {
        consume(&x, 64);
        x.now += 20000u;
        target_drain(&x, to_link);
        peer_consume(x.peer);
        fz_link_drain(x.peer, x.now, to_target, &x);
        events(&x);
        fz_link_check(x.t);
        fz_link_check(x.peer);
    }
}
