/*
 * host-tools/tristream/session.c - host side of a TRILINK session (see session.h).
 *
 * One event loop: write every frame link_tx() has, wait for bytes (bounded by the link's next
 * timer), feed them to link_rx(), handle delivered messages and link events. The frame's
 * messages are produced on demand from a cursor into the stream, so a replay is just "cursor
 * back to the start with a new frame id".
 */
#include "host-tools/tristream/session.h"

#include <errno.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>
#include <unistd.h>

#include "firmware/link/crc32c.h"
#include "host-tools/tristream/progress.h"
#include "host-tools/tristream/rlerx.h"
#include "host-tools/tristream/text.h"
#include "host-tools/tristream/tool.h"

#define HOST_RX_SLOTS 16u
#define WRITE_TIMEOUT_MS 2000
#define PUMP_MAX_FRAMES (2u * LINK_MAX_SLOTS + 8u) /* data, retransmissions, control, acks */

enum phase {
    PH_STATE,  /* SET_STATE next, from state item `state_next` */
    PH_BEGIN,  /* BEGIN_FRAME next */
    PH_TRIS,   /* TRI_BATCH from tri index `next` */
    PH_END,    /* END_FRAME next */
    PH_RESULT, /* waiting for FRAME_RESULT */
    PH_RBREQ,  /* READBACK_REQ next */
    PH_RBDATA, /* receiving READBACK_DATA */
    PH_DONE
};

struct run {
    const struct stream *f;
    struct session_result *r;
    enum phase ph;
    uint32_t frame_id;
    int state_next;       /* next state item to send */
    size_t next;          /* next triangle to batch */
    size_t rb_got;        /* readback bytes received */
    size_t rb_len;
    /* Triangles carried by the reliable messages of this attempt, in send order, for the
     * "acked" figure of the progress bar. */
    size_t *msg_tris;
    size_t nmsg, msg_cap;
    double t_start, t_result;
    int tris_bar_done;    /* the triangles' progress line was ended (readback drawn next) */
    int use_rle;          /* the device offers READBACK_RLE (MSG_FEAT_READBACK_RLE) */
    struct rle_rx rle;    /* its answer being applied to r->fb */
};

/* The monotonic clock, read in one place: seconds for the session's bounds and figures,
 * wrapping microseconds for the link's timers (link.h takes a uint32_t now). */
static struct timespec
monotonic(void)
{
    struct timespec ts;

    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts;
}

static double
now_s(void)
{
    struct timespec ts = monotonic();

    return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

static uint32_t
now_us(void)
{
    struct timespec ts = monotonic();

    return (uint32_t)((uint64_t)ts.tv_sec * 1000000u + (uint64_t)ts.tv_nsec / 1000u);
}

static void vlog(const struct session *ss, const char *fmt, ...)
    __attribute__((format(printf, 2, 3)));

static void
vlog(const struct session *ss, const char *fmt, ...)
{
    va_list ap;

    if (ss->o.verbose) {
        va_start(ap, fmt);
        fprintf(stderr, "tristream: ");
        vfprintf(stderr, fmt, ap);
        fputc('\n', stderr);
        va_end(ap);
    }
}

/* A frame type for messages: its name (wire_type_name), or "type 0x.." when v1 has none. */
static const char *
type_label(char buf[16], uint8_t type)
{
    const char *name = wire_type_name(type);

    if (name != NULL) {
        return name;
    }
    snprintf(buf, 16, "type 0x%02x", type);
    return buf;
}

/* -v -v: one decoded header. */
static void
trace_hdr(const struct session *ss, const char *dir, const struct link_hdr *h)
{
    char buf[16];

    vlog(ss, "%s %s seq %u ack %u credit %u flags 0x%02x len %u", dir, type_label(buf, h->type),
         h->seq, h->ack, h->credit, h->flags, h->len);
}

/* -v -v: one line per frame sent (decoded header). */
static void
trace(const struct session *ss, const char *dir, const uint8_t *wire, size_t n)
{
    uint8_t frame[LINK_MAX_FRAME];
    struct link_hdr h;
    size_t lead = 0;
    int len;

    while (lead < n && wire[lead] == 0) {
        lead++;
    }
    len = cobs_decode(wire + lead, n - lead - 1, frame, sizeof(frame));
    if (len < (int)LINK_HDR_SIZE) {
        return;
    }
    wire_hdr_get(frame, &h);
    trace_hdr(ss, dir, &h);
}

/* -v -v: one line per valid frame received (the link's test hook). */
static void
rx_trace(void *ctx, const uint8_t *frame, size_t n)
{
    const struct session *ss = ctx;
    struct link_hdr h;

    if (n >= LINK_HDR_SIZE) {
        wire_hdr_get(frame, &h);
        trace_hdr(ss, "rx", &h);
    }
}

#define PUMP_FAILED -1 /* the port failed (message printed) */
#define PUMP_LOST   -2 /* the port was lost: the peer closed it, the device went away */

/* Sends what the link has, waits up to wait_ms for bytes, feeds them. Returns the link events
 * (LINK_EV_*), PUMP_FAILED or PUMP_LOST. */
static int
pump(struct session *ss, int wait_ms)
{
    uint8_t wire[LINK_MAX_WIRE + 1], buf[4096];
    uint32_t t = now_us(), due;
    unsigned frames = 0;
    ssize_t n;
    int len;

    baud_host_keepalive(&ss->baud, ss->link, t);
    /* Bounded: even a misbehaving link state cannot flood the line from one call. */
    while (frames++ < PUMP_MAX_FRAMES && (len = link_tx(ss->link, t, wire, sizeof(wire))) > 0) {
        if (ss->o.verbose > 1) {
            trace(ss, "tx", wire, (size_t)len);
        }
        if (port_write(ss->port, wire, (size_t)len, WRITE_TIMEOUT_MS) != 0) {
            return ss->port->lost ? PUMP_LOST : PUMP_FAILED;
        }
    }
    due = link_next_timeout(ss->link, t) / 1000u;
    if (due < (uint32_t)wait_ms) {
        wait_ms = (int)due;
    }
    n = port_read(ss->port, buf, sizeof(buf), wait_ms < 1 ? 1 : wait_ms);
    if (n < 0) {
        return ss->port->lost ? PUMP_LOST : PUMP_FAILED;
    }
    if (n > 0) {
        link_rx(ss->link, buf, (size_t)n, now_us());
    }
    if (!port_alive(ss->port)) {
        tool_error(EXIT_LINK, "%s: the emulator exited", ss->port->name);
        return PUMP_FAILED;
    }
    return (int)link_events(ss->link);
}

/* The port was lost and will not be reopened: say so (once) and return EXIT_LINK. */
static int
lost_error(const struct session *ss)
{
    return tool_error(EXIT_LINK, "%s: the device closed the connection", ss->port->name);
}

/* The rates of TLV 11 as text ("115200, 921600"), for messages. */
static const char *
rates_text(char *buf, size_t cap, const struct msg_hello_ack *c)
{
    size_t n = 0;

    buf[0] = '\0';
    for (unsigned i = 0; i < c->n_rates && n + 1 < cap; i++) {
        n += (size_t)snprintf(buf + n, cap - n, "%s%lu", i ? ", " : "", (unsigned long)c->rates[i]);
    }
    return c->n_rates ? buf : "none";
}

/* The switch's outcome, said once: 0, or the EXIT_* code of a rate the device will not take. */
static int
baud_outcome(struct session *ss)
{
    const struct baud_host *b = &ss->baud;
    const char *name = ss->port->name;
    char list[160];

    if (ss->baud_said || b->outcome == BAUD_PENDING) {
        return 0;
    }
    ss->baud_said = 1;
    switch (b->outcome) {
    case BAUD_NO_FEATURE:
        tool_warn("%s: the device has no baud switch (TRILINK %u.%u, no FEATURES 0x20): staying "
                  "at %lu baud", name, ss->caps.major, ss->caps.minor, (unsigned long)b->cur);
        return 0;
    case BAUD_NOT_LISTED:
        return tool_error(EXIT_USAGE, "%s: the device does not offer %lu baud (it offers %s)",
                          name, (unsigned long)b->target,
                          rates_text(list, sizeof(list), &ss->caps));
    case BAUD_REFUSED:
        return tool_error(EXIT_DEVICE, "%s: the device refused %lu baud (error code %u)", name,
                          (unsigned long)b->target, b->refused_code);
    case BAUD_FELL_BACK:
        tool_warn("%s: no answer at %lu baud within %u ms; both ends are back at %lu baud",
                  name, (unsigned long)b->target, BAUD_TRY_US / 1000u, (unsigned long)b->cur);
        return 0;
    default:
        if (b->cur != b->start) {
            vlog(ss, "%s: switched to %lu baud", name, (unsigned long)b->cur);
        }
        return 0;
    }
}

/* Drives the switch with the link's events ev and any CONFIG_ACK delivered; sets the port's
 * rate when it says so. Returns 0 or EXIT_LINK (the port refused the rate: printed). */
static int
baud_drive(struct session *ss, uint32_t ev)
{
    struct link_msg m;
    uint32_t rate = baud_host_step(&ss->baud, ss->link, ev, NULL, now_us());

    while (rate == 0 && link_recv(ss->link, &m) > 0) {
        if (m.type == LINK_T_CONFIG_ACK) {
            rate = baud_host_step(&ss->baud, ss->link, 0, &m, now_us());
        }
        link_recv_done(ss->link); /* nothing else is in flight during the handshake */
    }
    if (rate == 0) {
        return 0;
    }
    vlog(ss, "%s: line rate %lu -> %lu baud", ss->port->name, (unsigned long)ss->baud.cur,
         (unsigned long)rate);
    if (port_set_baud(ss->port, rate) != 0) {
        return EXIT_LINK;
    }
    baud_host_switched(&ss->baud, ss->link, rate, now_us());
    return 0;
}

/* Returns 0 or EXIT_LINK (reported, except a lost port: ss->port->lost, the caller's), or
 * baud_outcome's code. */
static int
handshake(struct session *ss)
{
    double deadline = now_s() + ss->o.timeout_s;
    unsigned tries = 0;
    int ev;

    link_connect(ss->link, now_us());
    while (now_s() < deadline) {
        ev = pump(ss, 50);
        if (ev < 0) {
            return EXIT_LINK; /* PUMP_LOST: ss->port->lost, reported by the caller */
        }
        if (ev & LINK_EV_VERSION) {
            return tool_error(EXIT_LINK,
                              "%s: the device speaks another TRILINK major version (this tool "
                              "speaks %u)",
                              ss->port->name, LINK_PROTO_MAJOR);
        }
        if ((ev & LINK_EV_UP) && link_get_state(ss->link) != LINK_S_UP) {
            /* Up and dropped again in the same batch of bytes (a stale ERROR(BAD_SESSION)
             * about the previous session arrived after HELLO_ACK): shake hands again. */
            vlog(ss, "%s: the new session was dropped at once; shaking hands again",
                 ss->port->name);
            link_connect(ss->link, now_us());
            continue;
        }
        if (ev & LINK_EV_UP) {
            ss->caps = *link_peer_caps(ss->link);
            vlog(ss, "link up with %s (boot id %lu)", ss->port->name,
                 (unsigned long)ss->caps.boot_id);
        }
        if (baud_drive(ss, (uint32_t)ev) != 0) {
            return EXIT_LINK;
        }
        if (link_get_state(ss->link) == LINK_S_UP && !baud_host_busy(&ss->baud)) {
            return baud_outcome(ss);
        }
        if (ev & LINK_EV_HELLO_FAIL) {
            tries++;
            link_connect(ss->link, now_us());
        }
    }
    return tool_error(EXIT_LINK,
                      "%s: no answer from the device within %u s (%u rounds of HELLO); is the "
                      "firmware running and is this the right port?",
                      ss->port->name, ss->o.timeout_s, tries + 1);
}

int
session_open(struct session *ss, struct port *p, const struct session_opts *o)
{
    struct link_config cfg;
    int rc;

    memset(ss, 0, sizeof(*ss));
    ss->port = p;
    ss->o = *o;
    if (!ss->o.timeout_s) {
        ss->o.timeout_s = SESSION_DEFAULT_TIMEOUT_S;
    }
    if (!ss->o.window) {
        ss->o.window = SESSION_DEFAULT_WINDOW;
    }
    ss->link = tool_calloc(1, sizeof(*ss->link));
    memset(&cfg, 0, sizeof(cfg));
    cfg.role = LINK_ROLE_HOST;
    cfg.rx_slots = HOST_RX_SLOTS;
    cfg.byte_time_ns = p->byte_time_ns;
    cfg.nonce_seed = (uint16_t)(now_us() ^ (uint32_t)getpid());
    if (o->verbose > 1) {
        cfg.on_frame = rx_trace;
        cfg.hook_ctx = ss;
    }
    link_init(ss->link, &cfg, now_us());
    baud_host_init(&ss->baud, p->baud, p->want_baud != 0 ? p->want_baud : p->baud);
    rc = handshake(ss);
    return rc && ss->port->lost ? lost_error(ss) : rc;
}

static size_t
outstanding(const struct link *l)
{
    size_t i, n = 0;

    for (i = 0; i < LINK_MAX_SLOTS; i++) {
        n += l->tx[i].used != 0;
    }
    return n;
}

static size_t
acked_tris(const struct session *ss, const struct run *run)
{
    size_t out = outstanding(ss->link), acked = 0, i;

    for (i = 0; i + out < run->nmsg; i++) {
        acked += run->msg_tris[i];
    }
    return acked;
}

static int
send_msg(struct session *ss, struct run *run, uint8_t type, const uint8_t *p, size_t len,
         size_t tris)
{
    int rc = link_send(ss->link, type, p, len);

    if (rc == 0) {
        run->msg_tris = tool_grow(run->msg_tris, run->nmsg, &run->msg_cap, 256, sizeof(size_t));
        run->msg_tris[run->nmsg++] = tris;
    }
    return rc;
}

/* Queues as many of the frame's messages as the window takes. Returns 0 or EXIT_INTERNAL. */
static int
feed(struct session *ss, struct run *run)
{
    uint8_t p[LINK_MAX_PAYLOAD];
    size_t len = 0, count = 0;
    uint8_t type = 0;
    int n, state_after = 0;

    while (link_send_space(ss->link) > 0 && outstanding(ss->link) < ss->o.window) {
        switch (run->ph) {
        case PH_STATE:
            state_after = run->state_next;
            len = stream_state_payload(run->f, &state_after, p, sizeof(p));
            if (state_after == run->state_next) {
                return tool_error(EXIT_INTERNAL, "state item %d does not fit in a message",
                                  run->state_next);
            }
            type = LINK_T_SET_STATE;
            break;
        case PH_BEGIN: {
            struct msg_begin_frame b = {run->frame_id, run->f->begin_flags};

            if ((ss->caps.features & MSG_FEAT_READBACK_RLE) && !ss->o.want_fb_crc) {
                b.flags |= MSG_BEGIN_NO_FB_CRC; /* fb_crc not wanted: the device skips it */
            }

            n = msg_begin_frame_put(p, sizeof(p), &b);
            len = (size_t)n;
            type = LINK_T_BEGIN_FRAME;
            break;
        }
        case PH_TRIS:
            len = stream_batch_payload(run->f, run->frame_id, run->next, p, sizeof(p), &count);
            type = LINK_T_TRI_BATCH;
            break;
        case PH_END: {
            struct msg_end_frame e = {run->frame_id, (uint32_t)run->f->ntri,
                                      run->f->stream_crc};

            n = msg_end_frame_put(p, sizeof(p), &e);
            len = (size_t)n;
            type = LINK_T_END_FRAME;
            break;
        }
        case PH_RBREQ: {
            struct msg_readback_req q = {run->frame_id, 0, (uint32_t)run->rb_len};
            struct msg_rle_req rq = {run->frame_id, 0}; /* no earlier frame held: base 0 */

            n = run->use_rle ? msg_rle_req_put(p, sizeof(p), &rq)
                             : msg_readback_req_put(p, sizeof(p), &q);
            len = (size_t)n;
            type = run->use_rle ? LINK_T_READBACK_RLE_REQ : LINK_T_READBACK_REQ;
            break;
        }
        default:
            return 0;
        }
        n = send_msg(ss, run, type, p, len, count);
        if (n == -EAGAIN) {
            return 0;
        }
        if (n != 0) {
            char buf[16];

            return tool_error(EXIT_INTERNAL, "cannot queue %s: %s", type_label(buf, type),
                              strerror(-n));
        }
        switch (run->ph) {
        case PH_STATE:
            run->state_next = state_after;
            if (run->state_next >= run->f->nitems) {
                run->ph = PH_BEGIN;
            }
            break;
        case PH_BEGIN:
            run->ph = run->f->ntri ? PH_TRIS : PH_END;
            break;
        case PH_TRIS:
            run->next += count;
            count = 0;
            if (run->next >= run->f->ntri) {
                run->ph = PH_END;
            }
            break;
        case PH_END:
            run->ph = PH_RESULT;
            break;
        case PH_RBREQ:
            run->ph = PH_RBDATA;
            break;
        default:
            break;
        }
    }
    return 0;
}

static const char *
fr_status_name(unsigned s)
{
    static const char *names[] = {"ok", "mismatch", "rasterizer error", "rasterizer timeout",
                                  "commands rejected"};

    return s < sizeof(names) / sizeof(names[0]) ? names[s] : "unknown status";
}

/* Restart the frame under a new id (after a reset or MISMATCH). */
static void
restart(struct run *run)
{
    run->ph = PH_STATE;
    run->state_next = 0;
    run->frame_id++;
    run->next = 0;
    run->rb_got = 0;
    run->nmsg = 0;
    run->t_start = now_s();
    run->tris_bar_done = 0;
}

/* Handles one delivered message. Returns 0, -1 to restart the frame, or an EXIT_* code. */
static int
handle(struct session *ss, struct run *run, const struct link_msg *m)
{
    struct session_result *r = run->r;

    if (m->type == LINK_T_FRAME_RESULT) {
        struct msg_frame_result fr;

        if (msg_frame_result_get(m->payload, m->len, &fr) != 0) {
            return tool_error(EXIT_DEVICE, "malformed FRAME_RESULT from the device");
        }
        if (fr.frame_id != run->frame_id || run->ph != PH_RESULT) {
            return 0; /* a result of an abandoned attempt */
        }
        if (fr.status == MSG_FR_MISMATCH) {
            r->mismatches++;
            vlog(ss, "%s: FRAME_RESULT says the stream differs; re-sending (%lu)",
                 ss->port->name, (unsigned long)r->mismatches);
            return r->mismatches > SESSION_MAX_REPLAYS
                       ? tool_error(EXIT_DEVICE, "the device keeps reporting a stream mismatch")
                       : -1;
        }
        if (fr.status != MSG_FR_OK) {
            return tool_error(EXIT_DEVICE,
                              "the device could not render the frame: %s (rasterizer status "
                              "0x%04x, %lu commands rejected)",
                              fr_status_name(fr.status), fr.rast_status,
                              (unsigned long)fr.rejected);
        }
        if (fr.tri_count != run->f->ntri || fr.stream_crc != run->f->stream_crc) {
            return tool_error(EXIT_MISMATCH,
                              "FRAME_RESULT(ok) for %lu triangles with stream CRC %08lx, but "
                              "%zu were sent with CRC %08lx",
                              (unsigned long)fr.tri_count, (unsigned long)fr.stream_crc,
                              run->f->ntri, (unsigned long)run->f->stream_crc);
        }
        if (fr.fb_w == 0 || fr.fb_h == 0 || fr.fb_w > SCREEN_MAX_DIM ||
            fr.fb_h > SCREEN_MAX_DIM || ss->caps.fb_bpp == 0 || ss->caps.fb_bpp > 4) {
            return tool_error(EXIT_DEVICE, "the device reports an unusable framebuffer %ux%u, "
                              "%u bytes per pixel", fr.fb_w, fr.fb_h, ss->caps.fb_bpp);
        }
        r->fr = fr;
        run->t_result = now_s();
        r->fb_w = fr.fb_w;
        r->fb_h = fr.fb_h;
        r->fb_bpp = ss->caps.fb_bpp;
        r->fb_format = ss->caps.fb_format;
        run->rb_len = (size_t)fr.fb_w * fr.fb_h * ss->caps.fb_bpp;
        free(r->fb);
        r->fb = NULL;
        r->fb_len = 0;
        run->rb_got = 0;
        if (ss->o.no_readback) {
            run->ph = PH_DONE;
            return 0;
        }
        r->fb = tool_calloc(run->rb_len, 1);
        r->fb_len = run->rb_len;
        /* READBACK_RLE codes 4-byte pixels (firmware/link/rle.h) */
        run->use_rle = (ss->caps.features & MSG_FEAT_READBACK_RLE) && ss->caps.fb_bpp == 4;
        if (run->use_rle) {
            rle_rx_start(&run->rle, r->fb, fr.fb_w, fr.fb_h, run->frame_id, 0);
        }
        run->ph = PH_RBREQ;
        return 0;
    }
    if (run->use_rle && run->ph == PH_RBDATA) {
        int got = rle_rx_msg(&run->rle, m);

        if (got < 0) {
            return tool_error(EXIT_DEVICE, "%s: refused the device's readback: %s",
                              ss->port->name, run->rle.err);
        }
        if (got != 2) { /* 2: not READBACK_RLE's, handled below */
            run->rb_got = rle_rx_bytes(&run->rle); /* progress for the no-progress bound */
            run->ph = got == 1 ? PH_DONE : run->ph;
            return 0;
        }
    }
    if (m->type == LINK_T_READBACK_DATA && run->ph == PH_RBDATA) {
        struct msg_readback_data d;

        if (msg_readback_data_get(m->payload, m->len, &d) != 0) {
            return tool_error(EXIT_DEVICE, "malformed READBACK_DATA from the device");
        }
        /* Untrusted: the chunk must continue exactly where the last one ended. */
        if (d.offset != run->rb_got || d.n > run->rb_len - run->rb_got) {
            return tool_error(EXIT_DEVICE,
                              "READBACK_DATA at offset %lu (+%u) does not continue the %zu "
                              "bytes received of %zu",
                              (unsigned long)d.offset, d.n, run->rb_got, run->rb_len);
        }
        memcpy(r->fb + run->rb_got, d.data, d.n);
        run->rb_got += d.n;
        if (run->rb_got == run->rb_len) {
            run->ph = PH_DONE;
        }
        return 0;
    }
    return 0; /* STATUS or a late message of an earlier attempt */
}

/* The port was lost mid-frame (QEMU killed and restarted on its TCP port, a USB-UART bridge
 * unplugged and plugged back): reopen it with backoff (50 ms doubling to 1 s) until
 * timeout_s, shake hands again; the caller replays the frame. One message when the port is
 * lost, one when it is back. Returns 0 or EXIT_LINK once the time is up. */
static int
reconnect(struct session *ss, struct session_result *r)
{
    double t0 = now_s(), deadline = t0 + ss->o.timeout_s;
    unsigned wait_ms = 50;

    tool_warn("%s: the device closed the connection; reopening (up to %u s)", ss->port->name,
              ss->o.timeout_s);
    while (now_s() < deadline) {
        if (port_reopen(ss->port) == 0) {
            unsigned keep = ss->o.timeout_s;
            int rc;

            /* a reopened serial port is at the start rate, and so is a replugged device */
            baud_host_init(&ss->baud, ss->port->baud,
                           ss->port->want_baud != 0 ? ss->port->want_baud : ss->port->baud);
            /* the handshake gets what is left of the bound */
            ss->o.timeout_s = (unsigned)(deadline - now_s()) + 1u;
            rc = handshake(ss);
            ss->o.timeout_s = keep;
            if (rc == 0) {
                r->reconnects++;
                tool_warn("%s: reopened after %.1f s; replaying the frame", ss->port->name,
                          now_s() - t0);
                return 0;
            }
            if (!ss->port->lost) {
                return rc; /* open, but the device does not answer: reported */
            }
        }
        usleep(wait_ms * 1000u);
        wait_ms = wait_ms * 2u > 1000u ? 1000u : wait_ms * 2u;
    }
    return tool_error(EXIT_LINK, "%s: the device closed the connection and the port did not "
                      "come back within %u s", ss->port->name, ss->o.timeout_s);
}

/* The counters of a STATUS message, by name (msg_status_name; an id from a newer firmware
 * keeps its number: "counter_200"): JSON members, or name=value lines of at most 100 columns
 * under the label "status". */
static void
print_status(FILE *out, int json, const struct link_msg *m)
{
    size_t off = 0;
    unsigned col = 0;
    uint8_t id;
    uint32_t val;

    while (msg_status_next(m->payload, m->len, &off, &id, &val) > 0) {
        const char *name = msg_status_name(id);
        char unknown[24], item[48];
        int n;

        if (name == NULL) {
            snprintf(unknown, sizeof(unknown), "counter_%u", id);
            name = unknown;
        }
        if (json) {
            fprintf(out, "%s\"%s\": %lu", col ? ", " : "", name, (unsigned long)val);
            col = 1;
            continue;
        }
        n = snprintf(item, sizeof(item), "%s=%lu", name, (unsigned long)val);
        if (col == 0) {
            col = (unsigned)fprintf(out, "%-13s %s", "status", item);
        } else if (col + 2u + (unsigned)n > 100u) {
            col = (unsigned)fprintf(out, ",\n%-13s %s", "", item) - 2u;
        } else {
            col += (unsigned)fprintf(out, ", %s", item);
        }
    }
}

/* The triangles' bar while streaming, then (its line ended) the readback's. */
static void
draw_progress(struct session *ss, struct run *run, int final)
{
    int readback = run->ph >= PH_RBREQ;

    if (!ss->o.progress) {
        return;
    }
    if (!readback || !run->tris_bar_done) {
        double dt = (readback ? run->t_result : now_s()) - run->t_start;
        size_t acked = readback ? run->f->ntri : acked_tris(ss, run);

        progress_draw(readback ? run->f->ntri : run->next, acked, run->f->ntri,
                      dt > 0 ? acked / dt : 0.0, link_get_stats(ss->link)->c[LINK_C_RETX],
                      final || readback);
        run->tris_bar_done = readback;
    }
    if (readback) {
        double dt = now_s() - run->t_result;
        size_t got = run->rb_got, total = run->rb_len;

        if (run->use_rle) { /* the framebuffer bytes decoded of the rectangle's */
            rle_rx_progress(&run->rle, &got, &total);
            got *= 4u;
            total = total ? total * 4u : run->rb_len; /* before the REGION: the framebuffer */
        }
        progress_draw_readback(got, total, dt > 0 ? got / dt : 0.0, final);
    }
}

static const char *
state_item_name(unsigned type)
{
    static const char *names[] = {"?", "light", "material", "viewport", "shading", "clear"};

    return type < sizeof(names) / sizeof(names[0]) ? names[type] : "?";
}

void
session_link_figures(const struct session *ss, struct session_result *r)
{
    const struct link_stats *st = link_get_stats(ss->link);
    struct link_timer t = link_get_timer(ss->link);

    r->retx = st->c[LINK_C_RETX];
    r->rto_expiries = st->c[LINK_C_RTO];
    r->fast_retx = st->c[LINK_C_FAST_RETX];
    r->link_lost = st->c[LINK_C_LINK_LOST];
    r->spurious_retx = t.spurious;
    r->rto_us = t.rto_us;
    r->srtt_us = t.srtt_us;
}

int
session_render(struct session *ss, const struct stream *f, struct session_result *r)
{
    struct run run;
    double last_rx = now_s(), last_draw = 0.0, last_progress = now_s();
    uint32_t rx_ok = 0;
    uint16_t acked = 0;
    enum phase ph = PH_STATE;
    size_t rb_got = 0;
    int rc = 0, ev;
    struct link_msg m;

    memset(r, 0, sizeof(*r));
    memset(&run, 0, sizeof(run));
    run.f = f;
    run.r = r;
    run.frame_id = (uint32_t)time(NULL) << 8;
    restart(&run);
    while (run.ph != PH_DONE) {
        rc = feed(ss, &run);
        if (rc) {
            break;
        }
        ev = pump(ss, 20);
        if (ev == PUMP_LOST) {
            rc = reconnect(ss, r);
            if (rc) {
                break;
            }
            restart(&run);
            last_rx = last_progress = now_s();
            continue;
        }
        if (ev < 0) {
            rc = EXIT_LINK;
            break;
        }
        while (rc == 0 && link_recv(ss->link, &m) > 0) {
            int h = handle(ss, &run, &m);

            link_recv_done(ss->link);
            if (h < 0) {
                restart(&run);
            } else {
                rc = h;
            }
        }
        if (rc) {
            break;
        }
        if (ev & LINK_EV_ERROR) {
            const struct msg_error *e = link_last_error(ss->link);
            char buf[16];

            r->errors++;
            vlog(ss, "%s: the device sent ERROR code %lu about %s seq %u", ss->port->name,
                 (unsigned long)e->code, type_label(buf, e->ref_type), e->ref_seq);
            /* The device no longer holds the frame to read back (it began another, or lost
             * it): render it again. */
            if (e->ref_type == LINK_T_READBACK_RLE_REQ && e->code == LINK_E_NO_SUCH_FRAME &&
                run.ph == PH_RBDATA && run.use_rle) {
                if (++r->replays > SESSION_MAX_REPLAYS) {
                    rc = tool_error(EXIT_DEVICE, "%s: the device keeps losing the frame before "
                                    "its readback", ss->port->name);
                    break;
                }
                restart(&run);
                continue;
            }
            /* A refused state item makes the device refuse the frame (firmware/link/PROTOCOL.md 6):
             * stop now rather than stream every triangle for nothing. */
            if (e->ref_type == LINK_T_SET_STATE) {
                unsigned type = e->detail < (uint32_t)f->nitems ? f->item[e->detail].type : 0;

                rc = tool_error(EXIT_DEVICE, "%s: the device refused scene state item %lu "
                                "(%s, error code %u); nothing was rendered", ss->port->name,
                                (unsigned long)e->detail, state_item_name(type), e->code);
                break;
            }
        }
        if (link_get_state(ss->link) != LINK_S_UP) {
            ev |= LINK_EV_LOST; /* the session went away without saying why */
        }
        if (ev & (LINK_EV_PEER_RESET | LINK_EV_LOST)) {
            r->device_resets += (ev & LINK_EV_PEER_RESET) != 0;
            if (++r->replays > SESSION_MAX_REPLAYS) {
                rc = tool_error(EXIT_DEVICE, "%s: the device reset or dropped the link %u "
                                "times during one frame; giving up", ss->port->name,
                                r->replays);
                break;
            }
            vlog(ss, "%s: %s; reconnecting and replaying the frame (replay %u)",
                 ss->port->name,
                 (ev & LINK_EV_PEER_RESET) ? "the device restarted" : "link lost", r->replays);
            baud_host_rejoin(&ss->baud, now_us());
            rc = handshake(ss);
            if (rc && ss->port->lost) {
                rc = reconnect(ss, r);
            }
            if (rc) {
                break;
            }
            restart(&run);
            last_progress = now_s(); /* a new session: its own bound from here */
        }
        /* Two bounds: a device that sends nothing valid (EXIT_LINK), and one that talks but
         * moves the frame no further (EXIT_DEVICE): no new ack of ours, no result, no readback
         * byte. Acks that acknowledge nothing, or a frame acked and never answered, reset only
         * the first (tests/tristream/link.sh, fakedev idleack / ackall). */
        if (link_get_stats(ss->link)->c[LINK_C_FRAMES_RX_OK] != rx_ok) {
            rx_ok = link_get_stats(ss->link)->c[LINK_C_FRAMES_RX_OK];
            last_rx = now_s();
        } else if (now_s() - last_rx > ss->o.timeout_s) {
            rc = tool_error(EXIT_LINK, "%s: the device stopped answering (nothing for %u s)",
                            ss->port->name, ss->o.timeout_s);
            break;
        }
        if (ss->link->peer_ack != acked || run.ph != ph || run.rb_got != rb_got) {
            acked = ss->link->peer_ack;
            ph = run.ph;
            rb_got = run.rb_got;
            last_progress = now_s();
        } else if (now_s() - last_progress > ss->o.timeout_s) {
            rc = tool_error(EXIT_DEVICE,
                            "%s: the device answers but the frame makes no progress (no new "
                            "ack, result or readback byte for %u s; %s)",
                            ss->port->name, ss->o.timeout_s,
                            run.ph == PH_RESULT   ? "END_FRAME was acked, no FRAME_RESULT came"
                            : run.ph >= PH_RBREQ ? "the readback stopped"
                                                 : "nothing sent was acked");
            break;
        }
        if (now_s() - last_draw > (ss->o.progress ? 0.1 : 1.0)) {
            const struct link_stats *st = link_get_stats(ss->link);

            draw_progress(ss, &run, 0);
            vlog(ss, "phase %d: %zu sent, %zu acked, readback %zu/%zu; link %lu frames out, "
                 "%lu in, %lu retransmitted, %lu RTOs",
                 run.ph, run.next, acked_tris(ss, &run), run.rb_got, run.rb_len,
                 (unsigned long)st->c[LINK_C_FRAMES_TX], (unsigned long)st->c[LINK_C_FRAMES_RX_OK],
                 (unsigned long)st->c[LINK_C_RETX], (unsigned long)st->c[LINK_C_RTO]);
            last_draw = now_s();
        }
    }
    if (ss->o.progress) {
        draw_progress(ss, &run, 1);
    }
    session_log_link(ss);
    session_link_figures(ss, r);
    if (rc == 0) {
        r->seconds = run.t_result - run.t_start;
        r->readback_seconds = now_s() - run.t_result;
        r->readback_rle = run.use_rle;
        r->readback_bytes = ss->o.no_readback ? 0 : run.use_rle ? rle_rx_bytes(&run.rle)
                                                                : run.rb_len;
        /* fb_crc is there unless the host told a READBACK_RLE device it need not be */
        r->fb_crc_checked = !ss->o.no_readback &&
                            (!(ss->caps.features & MSG_FEAT_READBACK_RLE) || ss->o.want_fb_crc);
    }
    if (rc == 0 && !r->fb_crc_checked && r->fb != NULL) {
        /* The device was told not to compute it: the summary's fb_crc is the readback's. */
        r->fr.fb_crc = crc32c(r->fb, r->fb_len);
    }
    if (rc == 0 && r->fb_crc_checked) {
        if (crc32c(r->fb, r->fb_len) != r->fr.fb_crc) {
            rc = tool_error(EXIT_MISMATCH,
                            "the framebuffer read back has CRC %08lx, FRAME_RESULT said %08lx",
                            (unsigned long)crc32c(r->fb, r->fb_len),
                            (unsigned long)r->fr.fb_crc);
        }
    }
    free(run.msg_tris);
    return rc;
}

int
session_info(struct session *ss, FILE *out, int json)
{
    const struct msg_hello_ack *c = &ss->caps;
    uint8_t p[LINK_MAX_PAYLOAD];
    double deadline = now_s() + ss->o.timeout_s;
    struct link_msg m;
    int sent = 0, ev;

    char v[8][256];
    const struct {
        const char *key, *label;
    } rows[8] = {
        {"port", "port"},           {"proto", "protocol"},     {"boot_id", "boot id"},
        {"board", "board"},         {"firmware", "firmware"},  {"link", "link"},
        {"limits", "limits"},       {"rasterizer", "rasterizer"},
    };
    int i;

    snprintf(v[0], sizeof(v[0]), "%s", ss->port->name);
    snprintf(v[1], sizeof(v[1]), "TRILINK %u.%u", c->major, c->minor);
    snprintf(v[2], sizeof(v[2]), "%lu", (unsigned long)c->boot_id);
    snprintf(v[3], sizeof(v[3]), "%04x:%04x rev %u", c->board_vendor, c->board_id, c->board_rev);
    snprintf(v[4], sizeof(v[4]), "%s", c->fw_id);
    {
        char list[160];

        snprintf(v[5], sizeof(v[5]), "max frame %u bytes, %u receive slots, features 0x%08lx, "
                 "rates %s", c->max_frame, c->rx_slots, (unsigned long)c->features,
                 rates_text(list, sizeof(list), c));
    }
    snprintf(v[6], sizeof(v[6]), "%lu triangles per frame, %u materials, %u lights, "
             "framebuffer %ux%u format %u (%u bytes per pixel)", (unsigned long)c->max_tris,
             c->n_materials, c->n_lights, c->fb_w, c->fb_h, c->fb_format, c->fb_bpp);
    snprintf(v[7], sizeof(v[7]), "id 0x%08lx version 0x%08lx", (unsigned long)c->rast_id,
             (unsigned long)c->rast_version);
    for (i = 0; i < 8; i++) {
        /* The firmware id is the device's bytes: escaped for JSON, and for the terminal. */
        if (json) {
            fprintf(out, "%s\"%s\": ", i ? ", " : "{", rows[i].key);
            text_json_string(out, v[i]);
        } else {
            char safe[4 * sizeof(v[i])];

            fprintf(out, "%-13s %s\n", rows[i].label,
                    text_safe(safe, sizeof(safe), v[i], sizeof(v[i])));
        }
    }
    if (json) {
        fprintf(out, ", \"status\": {");
    }
    while (now_s() < deadline) {
        if (!sent && link_send(ss->link, LINK_T_STATUS_REQ, p, 0) == 0) {
            sent = 1;
        }
        ev = pump(ss, 50);
        if (ev < 0) {
            fprintf(out, json ? "}}\n" : "\n");
            return ev == PUMP_LOST ? lost_error(ss) : EXIT_LINK;
        }
        while (link_recv(ss->link, &m) > 0) {
            if (m.type == LINK_T_STATUS) {
                print_status(out, json, &m);
                link_recv_done(ss->link);
                fprintf(out, json ? "}}\n" : "\n");
                return 0;
            }
            link_recv_done(ss->link);
        }
    }
    fprintf(out, json ? "}}\n" : "\n");
    return tool_error(EXIT_LINK, "%s: no STATUS from the device within %u s", ss->port->name,
                      ss->o.timeout_s);
}

void
session_log_link(const struct session *ss)
{
    const struct link_stats *st = link_get_stats(ss->link);

    vlog(ss, "link: %lu frames sent (%lu bytes), %lu received ok, %lu retransmitted, %lu RTOs, "
         "%lu CRC errors, %lu duplicates", (unsigned long)st->c[LINK_C_FRAMES_TX],
         (unsigned long)st->c[LINK_C_BYTES_TX], (unsigned long)st->c[LINK_C_FRAMES_RX_OK],
         (unsigned long)st->c[LINK_C_RETX], (unsigned long)st->c[LINK_C_RTO],
         (unsigned long)st->c[LINK_C_CRC_ERR], (unsigned long)st->c[LINK_C_DUP]);
}

int
session_pump(struct session *ss, int wait_ms)
{
    int ev = pump(ss, wait_ms);

    return ev == PUMP_LOST ? SESSION_PUMP_LOST : ev == PUMP_FAILED ? SESSION_PUMP_FAILED : ev;
}

int
session_rehandshake(struct session *ss, struct session_result *r)
{
    int rc = handshake(ss);

    if (rc && ss->port->lost) {
        rc = reconnect(ss, r);
    }
    return rc;
}

void
session_close(struct session *ss)
{
    uint8_t wire[LINK_MAX_WIRE + 1];
    int len, i;

    if (!ss->link) {
        return;
    }
    if (ss->port->lost) {
        free(ss->link);
        ss->link = NULL;
        return; /* nobody to tell */
    }
    /* Let the last acks out, then tell the device we are gone. */
    for (i = 0; i < 5 && !link_tx_idle(ss->link); i++) {
        if (pump(ss, 20) < 0) {
            break;
        }
    }
    link_reset(ss->link, LINK_RESET_HOST_CLOSE);
    while ((len = link_tx(ss->link, now_us(), wire, sizeof(wire))) > 0) {
        if (port_write(ss->port, wire, (size_t)len, 200) != 0) {
            break;
        }
    }
    free(ss->link);
    ss->link = NULL;
}
