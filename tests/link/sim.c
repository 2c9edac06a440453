/*
 * tests/link/sim.c - the seeded channel simulator: the real host link endpoint and the real
 * firmware command handler (firmware/app/app.c with its link endpoint), compiled natively,
 * connected through a simulated full-duplex UART line with faults.
 *
 * Line: 8N1 symbols at the configured baud (10 bit times per byte); a frame occupies the line
 * for its length and arrives when its last byte does. Faults, all from one seeded generator:
 *   per bit   : BER over the 10-bit symbol; a data-bit hit flips that bit, a start/stop-bit
 *               hit is a framing error (random byte, LSR error flag -> link_rx_mark_bad);
 *   per byte  : drops, insertions of a random byte, bursts of 1-16 random bytes;
 *   per frame : duplication, adjacent reordering, truncation (the tail and its delimiter lost);
 *   baud      : the host switches from the start rate --baud to --switch B (CONFIG,
 *               firmware/link/baud.h); each direction carries bytes at its sender's rate and a
 *               receiver at another rate gets noise (framing errors); --lose-new N loses the
 *               first N frames each side sends at a rate other than the start rate;
 *   device    : stalls of U[1,100] ms (bytes pile up in a 1024-byte UART ring, overflow drops
 *               them and flags the frame), periodic pauses (stopped A ms in every B ms: a
 *               stalled or slow firmware, like a QEMU under SIGSTOP/SIGCONT), resets of either
 *               side after U[a,b] frames, a tenth of them re-armed to hit within the next
 *               handshake.
 * Oracle:
 *   - every frame an endpoint accepts (the link's on_frame hook, after its CRC) must equal,
 *     byte for byte (64-bit hash), a frame the other side emitted recently: otherwise it is an
 *     UNDETECTED corrupted frame;
 *   - every FRAME_RESULT(ok) the host accepts must certify, through the simulated rasterizer's
 *     framebuffer CRC (tests/link/frame_sim.c), exactly the triangles the host sent for that
 *     frame, once each and in order; frames complete in order, each once; MISMATCH results
 *     (the device's own end-to-end check) are counted and must be 0 with CRC-32C.
 * Figures: triangles/s delivered in FRAME_RESULT(ok) frames per simulated second, as a share
 * of the line's byte rate, retransmissions, resets and handshake attempts per recovery.
 *
 * Usage: sim [--frames N] [--baud B] [--ber P] [--drop P] [--insert P] [--burst P] [--dup P]
 *            [--reorder P] [--trunc P] [--stall A:B] [--pause A:B] [--reset-dev A:B]
 *            [--reset-host A:B] [--switch B] [--lose-new N]
 *            [--tris N] [--rgb-every N] [--batch K] [--window W] [--seed S] [--matrix]
 *            [--quick] [--regress]
 * --matrix runs the acceptance matrix (make test; --quick for a smaller count) and prints one
 * check line per figure; --regress replays the seeded failures fixed so far; otherwise one run
 * is reported.
 */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "firmware/app/app.h"
#include "firmware/link/baud.h"
#include "firmware/link/cobs.h"
#include "firmware/link/crc32c.h"
#include "firmware/link/link.h"
#include "hal/uart_rates.h"
#include "tests/link/sim_tri.h"
#include "tests/target/check.h"
#include "tests/target/rng.h"

#ifndef LINK_WEAK_CHECK
#define LINK_WEAK_CHECK 0
#endif

/* ---- configuration and results ---- */

struct sim_cfg {
    uint64_t seed;
    uint32_t baud;
    double ber, p_drop, p_insert, p_burst, p_dup, p_reorder, p_trunc;
    uint32_t stall_a, stall_b;   /* frames between stalls (0 = none) */
    uint32_t pause_ms, period_ms; /* device stopped pause_ms in every period_ms (0 = never) */
    uint32_t rdev_a, rdev_b;     /* frames between device resets (0 = none) */
    uint32_t rhost_a, rhost_b;   /* frames between host resets (0 = none) */
    uint64_t frames;             /* host link frames to emit */
    uint32_t tris;               /* triangles per rendered frame */
    uint32_t rgb_every;          /* every n-th rendered frame uses RGB records (0: never) */
    uint32_t batch;              /* fixed records per TRI_BATCH (0: link_batch_hint) */
    uint8_t window;
    uint32_t switch_to;          /* the host asks for this rate after the first HELLO (0: no) */
    uint32_t lose_new;           /* frames lost per side at a rate other than the start rate */
    int dev_plain;               /* the device offers no baud switch (a v1.0 device) */
    int claim_listed;            /* the host believes the device lists switch_to (it does not) */
};

/* The simulated device's rates: the ULX3S's (boards/ulx3s/README.md: its 16550 at 191.67 MHz
 * behind an FT231X, up to 3 Mbaud). */
#define SIM_UART_CLK      191666667u
#define SIM_UART_MAX_BAUD 3000000u

struct sim_res {
    uint64_t host_frames, dev_frames, sim_ns;
    uint64_t tris_ok, frames_ok;
    uint64_t undetected, accepted, mismatches, bad_result, rejected_results, stuck;
    uint64_t resets_dev, resets_host, connects, max_hello_tries, stalls;
    uint64_t hello_hist[5];      /* sessions up after 1, 2, 3, 4, >= 5 HELLO attempts */
    uint64_t max_recovery_ns;    /* from a reset to the next session up */
    uint64_t max_frame_ns;       /* from a frame's first BEGIN_FRAME to its FRAME_RESULT(ok) */
    uint64_t stuck_at_frames;    /* host frames emitted when the watchdog first fired */
    uint64_t retx, ring_overflow, credit_violation, damaged;
    uint64_t host_retx, dev_dup;  /* host retransmissions; copies the device already had */
    uint64_t bad_emit;           /* an endpoint emitted a frame that does not decode */
    enum baud_outcome outcome;   /* the host's baud switch */
    uint16_t refused_code;
    uint32_t host_rate, dev_rate; /* at the end */
    uint64_t switched_ns;        /* when the host reached BAUD_OK at the new rate (0: never) */
    uint64_t fell_back_ns;       /* when the host was up again at the start rate after a failure */
    uint64_t noise_frames;       /* chunks that arrived at a receiver set to another rate */
    uint32_t dev_fallbacks, dev_unsupported;
    uint32_t host_switches;      /* the host's port set to a rate other than the start rate */
};

/* ---- random numbers: one stream of tests/target/rng.h, seeded per run from cfg->seed (the
 * regressions below replay recorded seeds of this exact generator) ---- */

static struct rng rng;

/* Number of trials before the next event of probability p (geometric), or "never". */
static double
geom(double p)
{
    if (p <= 0) {
        return 1e300;
    }
    return floor(log(1.0 - rng_unit(&rng)) / log(1.0 - p));
}

/* ---- the line ---- */

#define CHUNK_MAX 1200
#define QMAX      64
#define SENT_RING 256

struct chunk {
    uint64_t t;
    uint32_t rate;               /* the sender's rate */
    uint16_t n;
    uint8_t b[CHUNK_MAX];
    uint8_t bad[CHUNK_MAX];
};

struct dir {
    uint32_t rate;               /* the sender's rate now */
    uint64_t byte_ns;
    uint32_t lost_new;           /* frames lost at a rate other than the start rate */
    struct chunk q[QMAX];
    unsigned head, count;
    uint64_t line_free;
    double bit_gap, drop_gap, ins_gap, burst_gap; /* trials to the next fault */
    unsigned burst_left;
    uint64_t sent[SENT_RING];
    unsigned sent_at;
    uint8_t held[LINK_MAX_WIRE + 8];
    size_t held_n;
    int have_held;
};

static const struct sim_cfg *cfg;
static struct dir to_dev, to_host;
static uint64_t trace_from, trace_to, trace_now; /* SIM_TRACE=from:to seconds (debugging) */
static struct sim_res *res;
static uint64_t byte_ns;         /* at the start rate */
static struct baud_host hbaud;   /* the host's switch */
static uint32_t dev_rates[MSG_RATES_MAX];
static unsigned n_dev_rates;

static void
set_rate(struct dir *d, uint32_t rate)
{
    d->rate = rate;
    d->byte_ns = 10000000000ull / rate;
}

static struct app dev;

static uint64_t
fnv64(const uint8_t *p, size_t n)
{
    uint64_t h = SIM_FNV_INIT;

    for (size_t i = 0; i < n; i++) {
        h ^= p[i];
        h *= 0x100000001B3ull;
    }
    return h;
}

/* Oracle side channel: remember the decoded frame the sender emitted. */
static void
log_sent(struct dir *d, const uint8_t *w, size_t n)
{
    uint8_t dec[LINK_MAX_FRAME];
    size_t i = 0;
    int m;

    while (i < n && w[i] == 0) {
        i++;
    }
    m = cobs_decode(w + i, n - i - 1, dec, sizeof(dec));
    if (m <= 0) {
        res->bad_emit++; /* the sender's own output must always decode */
    }
    if (m > 0) {
        struct link_hdr hh;
        int bad = wire_frame_check(dec, (size_t)m, &hh);

        if (bad != 0) {
            res->bad_emit++;
        }
        d->sent[d->sent_at++ % SENT_RING] = fnv64(dec, (size_t)m);
        if (trace_to > 0 && trace_now >= trace_from && trace_now <= trace_to) {
            fprintf(stderr, "%.6f %s type %02x fl %02x ses %u seq %u ack %u cr %u len %u\n",
                    trace_now / 1e9, d == &to_dev ? "H>D" : "D>H", dec[1], dec[2], dec[3],
                    wire_get16(dec + 4), wire_get16(dec + 6), dec[8], wire_get16(dec + 10));
        }
    }
}

static int
was_sent(const struct dir *d, const uint8_t *f, size_t n)
{
    uint64_t h = fnv64(f, n);

    /* Newest first: an accepted frame is almost always one of the last few emitted. */
    for (unsigned i = 1; i <= SENT_RING; i++) {
        if (d->sent[(d->sent_at - i) % SENT_RING] == h) {
            return 1;
        }
    }
    return 0;
}

static void
hook_dev(void *ctx, const uint8_t *f, size_t n)
{
    (void)ctx;
    res->accepted++;
    if (trace_to > 0 && trace_now >= trace_from && trace_now <= trace_to) {
        fprintf(stderr, "%.6f dev accepts type %02x seq %u (rx_ack %u credit %u dl %u)\n",
                trace_now / 1e9, f[1], wire_get16(f + 4), dev.link.rx_ack,
                dev.link.cfg.rx_slots - dev.link.dl_count, dev.link.dl_count);
    }
    if (!was_sent(&to_dev, f, n)) {
        res->undetected++;
    }
}

static void
hook_host(void *ctx, const uint8_t *f, size_t n)
{
    (void)ctx;
    res->accepted++;
    if (!was_sent(&to_host, f, n)) {
        res->undetected++;
    }
}

/* How many of the next bytes (at most n, and room) pass without any fault: each byte takes
 * one from every per-byte gap and 10 from the bit gap, and a fault fires when one goes below 0
 * (the gaps hold whole numbers). */
static size_t
fault_free(const struct dir *d, size_t n, size_t room)
{
    double k = d->drop_gap;

    if (d->burst_left > 0) {
        return 0;
    }
    k = d->ins_gap < k ? d->ins_gap : k;
    k = d->burst_gap < k ? d->burst_gap : k;
    k = floor(d->bit_gap / 10.0) < k ? floor(d->bit_gap / 10.0) : k;
    n = room < n ? room : n;
    return k <= 0 ? 0 : k >= (double)n ? n : (size_t)k;
}

/* Put one (already frame-faulted) wire frame on the line with byte and bit faults. */
static void
line_put(struct dir *d, uint64_t now, const uint8_t *w, size_t n)
{
    struct chunk *c;
    uint64_t start = now > d->line_free ? now : d->line_free;

    if (d->count == QMAX) {
        res->bad_emit++; /* cannot happen: senders wait for the line */
        return;
    }
    c = &d->q[(d->head + d->count) % QMAX];
    c->n = 0;
    for (size_t i = 0; i < n && c->n + 2 < CHUNK_MAX; i++) {
        uint8_t b = w[i], bad = 0;
        size_t k = fault_free(d, n - i, CHUNK_MAX - 2u - c->n);

        if (k > 0) {
            /* The next k bytes cross no fault: the same result as k turns of the loop below,
             * at memcpy speed (the per-byte loop was an eighth of the simulator's time). */
            memcpy(c->b + c->n, w + i, k);
            memset(c->bad + c->n, 0, k);
            c->n = (uint16_t)(c->n + k);
            d->drop_gap -= (double)k;
            d->ins_gap -= (double)k;
            d->burst_gap -= (double)k;
            d->bit_gap -= 10.0 * (double)k;
            i += k - 1u;
            continue;
        }

        if (--d->drop_gap < 0) {
            d->drop_gap = geom(cfg->p_drop);
            continue;
        }
        if (--d->ins_gap < 0) {
            d->ins_gap = geom(cfg->p_insert);
            c->b[c->n] = (uint8_t)rng_next(&rng);
            c->bad[c->n++] = 0;
        }
        if (--d->burst_gap < 0) {
            d->burst_gap = geom(cfg->p_burst);
            d->burst_left = (uint32_t)rng_range(&rng, 1, 16);
        }
        if (d->burst_left > 0) {
            d->burst_left--;
            b = (uint8_t)rng_next(&rng);
        }
        d->bit_gap -= 10;
        while (d->bit_gap < 0) {
            int pos = (int)(d->bit_gap + 10); /* 0 start, 1..8 data, 9 stop */

            if (pos <= 0 || pos >= 9) {
                bad = 1;
                b = (uint8_t)rng_next(&rng);
            } else {
                b ^= (uint8_t)(1u << (pos - 1));
            }
            d->bit_gap += geom(cfg->ber) + 1;
        }
        c->b[c->n] = b;
        c->bad[c->n++] = bad;
    }
    d->line_free = start + (uint64_t)n * d->byte_ns;
    c->t = d->line_free;
    c->rate = d->rate;
    d->count++;
}

/* A sender emitted wire frame w: log it, then apply the frame-level faults. */
static void
emit(struct dir *d, uint64_t now, const uint8_t *w, size_t n)
{
    log_sent(d, w, n);
    if (d->rate != cfg->baud && d->lost_new < cfg->lose_new) {
        d->lost_new++; /* a line that does not carry the new rate at first */
        return;
    }
    if (rng_unit(&rng) < cfg->p_reorder && !d->have_held) {
        memcpy(d->held, w, n);
        d->held_n = n;
        d->have_held = 1;
        return;
    }
    if (rng_unit(&rng) < cfg->p_trunc && n > 2) {
        line_put(d, now, w, (uint32_t)rng_range(&rng, 1, (uint32_t)n - 1));
    } else {
        line_put(d, now, w, n);
    }
    if (rng_unit(&rng) < cfg->p_dup) {
        line_put(d, now, w, n);
    }
    if (d->have_held) {
        d->have_held = 0;
        line_put(d, now, d->held, d->held_n);
    }
}

/* Feed a byte run to a link, honouring the per-byte line error flags. */
static void
feed(struct link *l, struct app *a, const uint8_t *b, const uint8_t *bad, size_t n, uint32_t us)
{
    size_t run = 0;

    for (size_t i = 0; i <= n; i++) {
        if (i == n || bad[i]) {
            if (i > run) {
                if (a != NULL) {
                    app_rx(a, b + run, i - run, us);
                } else {
                    link_rx(l, b + run, i - run, us);
                }
            }
            if (i < n) {
                link_rx_mark_bad(a != NULL ? &a->link : l);
            }
            run = i;
        }
    }
}

/* ---- the device: firmware app + UART RX ring ---- */

#define RING 1024u

static uint8_t ring_b[RING], ring_bad[RING];
static unsigned ring_n;
static uint8_t ring_flag_next;
static uint64_t stall_until;

static void
dev_boot(uint64_t now)
{
    struct app_config ac;

    memset(&ac, 0, sizeof(ac));
    ac.boot_id = (uint32_t)rng_next(&rng);
    ac.byte_time_ns = (uint32_t)byte_ns;
    ac.baud = cfg->baud;
    ac.rates = dev_rates;
    /* TLV 11 only in the baud cells: it makes HELLO_ACK 34 bytes longer, which shifts the
     * seeded fault sequence of every other cell (their figures are those of
     * firmware/link/PROTOCOL.md 11, which measures S9 with the longer HELLO_ACK too). */
    ac.n_rates = cfg->dev_plain || cfg->switch_to == 0 ? 0 : (uint8_t)n_dev_rates;
    set_rate(&to_host, cfg->baud); /* a device boots at its start rate */
    ac.rx_slots = cfg->window;
    ac.board = 0x51;
    ac.fw_id = "sim";
    ac.on_frame = hook_dev;
    app_init(&dev, &ac, (uint32_t)(now / 1000));
    ring_n = 0;
    ring_flag_next = 0;
}

static void
ring_put(const struct chunk *c)
{
    for (unsigned i = 0; i < c->n; i++) {
        if (ring_n == RING) {
            res->ring_overflow++;
            ring_flag_next = 1; /* the ISR marks the frame bad */
            continue;
        }
        ring_b[ring_n] = c->b[i];
        ring_bad[ring_n++] = c->bad[i] | ring_flag_next;
        ring_flag_next = 0;
    }
}

/* ---- the host: a frame streamer with replay ---- */

enum hphase { H_CONNECT, H_WAITUP, H_STATE, H_BEGIN, H_TRIS, H_END, H_WAIT };

static struct host {
    struct link link;
    enum hphase phase;
    uint32_t frame_id, next_index, crc, expect_fb;
    uint64_t wait_since;
    uint64_t frame_t0;           /* first BEGIN_FRAME of frame_id (replays keep it) */
    int frame_started;
} host;

static int
frame_rgb(uint32_t frame_id)
{
    return cfg->rgb_every != 0 && frame_id % cfg->rgb_every == cfg->rgb_every - 1u;
}

static void
gen_tri(uint32_t frame_id, uint32_t i, struct msg_tri *t)
{
    uint64_t h = sim_fnv(sim_fnv(cfg->seed, frame_id), i);

    memset(t, 0, sizeof(*t));
    t->format = frame_rgb(frame_id) ? MSG_TRI_FMT_RGB : MSG_TRI_FMT_LIT;
    for (int k = 0; k < 3; k++) {
        h = h * 6364136223846793005ull + 1442695040888963407ull;
        t->v[k].x = (int16_t)(h >> 48);
        t->v[k].y = (int16_t)(h >> 32);
        t->v[k].z = (uint32_t)h;
        h = h * 6364136223846793005ull + 1442695040888963407ull;
        t->v[k].n[0] = (int16_t)(h >> 48);
        t->v[k].n[1] = (int16_t)(h >> 32);
        t->v[k].n[2] = (int16_t)(h >> 16);
        t->v[k].rgb[0] = (uint8_t)(h >> 8);
        t->v[k].rgb[1] = (uint8_t)(h >> 16);
        t->v[k].rgb[2] = (uint8_t)(h >> 24);
    }
    t->material = t->format == MSG_TRI_FMT_LIT ? (uint16_t)(h % MSG_MAX_MATERIALS) : 0;
}

/* The fb_crc the simulated rasterizer must report for frame_id. */
static uint32_t
expect_fb(uint32_t frame_id)
{
    uint8_t fb[SIM_FB_W * SIM_FB_H * SIM_FB_BPP] = {0};
    uint64_t h = SIM_FNV_INIT;
    struct msg_tri t;

    for (uint32_t i = 0; i < cfg->tris; i++) {
        gen_tri(frame_id, i, &t);
        h = sim_tri_hash(h, &t);
    }
    wire_put64(fb, h);
    wire_put32(fb + 8, cfg->tris);
    return crc32c(fb, sizeof(fb));
}

static void
host_boot(uint64_t now)
{
    struct link_config lc;

    memset(&lc, 0, sizeof(lc));
    lc.role = LINK_ROLE_HOST;
    lc.rx_slots = 16;
    lc.byte_time_ns = (uint32_t)byte_ns;
    lc.nonce_seed = (uint16_t)rng_next(&rng);
    lc.on_frame = hook_host;
    link_init(&host.link, &lc, (uint32_t)(now / 1000));
    host.phase = H_CONNECT;
    baud_host_init(&hbaud, cfg->baud, cfg->switch_to);
    set_rate(&to_dev, cfg->baud);
}

static void
host_result(const struct link_msg *m, uint64_t now)
{
    struct msg_frame_result r;

    if (msg_frame_result_get(m->payload, m->len, &r) < 0 || host.phase != H_WAIT ||
        r.frame_id != host.frame_id) {
        return; /* stale (an earlier session's frame) */
    }
    if (r.status == MSG_FR_OK) {
        if (r.tri_count != cfg->tris || r.stream_crc != host.crc || r.fb_crc != host.expect_fb) {
            res->bad_result++;
        }
        res->frames_ok++;
        res->tris_ok += cfg->tris;
        if (now - host.frame_t0 > res->max_frame_ns) {
            res->max_frame_ns = now - host.frame_t0;
        }
        host.frame_id++;
        host.frame_started = 0;
    } else if (r.status == MSG_FR_MISMATCH) {
        res->mismatches++;
    } else {
        res->rejected_results++;
    }
    host.phase = H_BEGIN;
}

static uint64_t reset_at; /* time of the last reset not yet recovered (0: none) */

/* The host's port goes to rate (what it wrote so far is on the line at the old rate). */
static void
host_switch(uint32_t rate, uint64_t now)
{
    set_rate(&to_dev, rate);
    res->host_switches += rate != cfg->baud;
    baud_host_switched(&hbaud, &host.link, rate, (uint32_t)(now / 1000));
    host.phase = H_WAITUP;
}

/* The host's switch after the link's events (and a CONFIG_ACK when m is one). */
static void
host_baud(uint32_t ev, const struct link_msg *m, uint64_t now)
{
    enum baud_outcome before = hbaud.outcome;
    uint32_t rate;

    if ((ev & LINK_EV_UP) && cfg->claim_listed && hbaud.st == BH_IDLE) {
        host.link.caps.rates[0] = cfg->switch_to; /* the device's refusal is what is tested */
    }
    rate = baud_host_step(&hbaud, &host.link, ev, m, (uint32_t)(now / 1000));
    if (rate != 0) {
        host_switch(rate, now);
    }
    if (hbaud.outcome != before && hbaud.outcome == BAUD_OK && hbaud.cur != cfg->baud &&
        res->switched_ns == 0) {
        res->switched_ns = now;
    }
    if (hbaud.outcome != before && hbaud.outcome == BAUD_FELL_BACK) {
        res->fell_back_ns = now;
    }
}

static void
host_step(uint64_t now)
{
    uint32_t ev = link_events(&host.link);
    struct link_msg m;
    uint8_t p[LINK_MAX_PAYLOAD];

    host_baud(ev, NULL, now);

    if (ev & LINK_EV_UP) {
        res->hello_hist[host.link.hello_tries >= 5 ? 4 : host.link.hello_tries - 1u]++;
        if (host.link.hello_tries > res->max_hello_tries) {
            res->max_hello_tries = host.link.hello_tries;
        }
        if (reset_at != 0 && now - reset_at > res->max_recovery_ns) {
            res->max_recovery_ns = now - reset_at;
        }
        reset_at = 0;
        host.phase = H_STATE;
    }
    if (host.phase == H_WAIT && now - host.wait_since > 3000000000ull) {
        res->stuck++; /* the watchdog the link should never need */
        if (res->stuck_at_frames == 0) {
            res->stuck_at_frames = res->host_frames;
        }
        if (getenv("SIM_DEBUG") != NULL) {
            fprintf(stderr, "STUCK t=%.3f host: state %d tx_next %u peer_ack %u edge %u rx_ack %u "
                    "dl %u rto %u | dev: state %d tx_next %u peer_ack %u edge %u rx_ack %u dl %u "
                    "rto %u reorder0 %d rb %d open %d\n", now / 1e9,
                    host.link.state, host.link.tx_next, host.link.peer_ack, host.link.peer_edge,
                    host.link.rx_ack, host.link.dl_count, host.link.rto, dev.link.state,
                    dev.link.tx_next, dev.link.peer_ack, dev.link.peer_edge, dev.link.rx_ack,
                    dev.link.dl_count, dev.link.rto, dev.link.reorder[0], dev.rb_active,
                    dev.frame_open);
        }
        host.phase = H_CONNECT;
    }
    if (link_get_state(&host.link) != LINK_S_UP && host.phase != H_WAITUP) {
        host.phase = H_CONNECT;
    }
    if (link_get_state(&host.link) == LINK_S_FAILED) {
        host.phase = H_CONNECT;
    }
    if (host.phase == H_CONNECT) {
        baud_host_rejoin(&hbaud, (uint32_t)(now / 1000));
        link_connect(&host.link, (uint32_t)(now / 1000));
        res->connects++;
        host.phase = H_WAITUP;
        return;
    }
    while (link_recv(&host.link, &m) > 0) {
        if (m.type == LINK_T_FRAME_RESULT) {
            host_result(&m, now);
        } else if (m.type == LINK_T_CONFIG_ACK) {
            host_baud(0, &m, now);
        }
        link_recv_done(&host.link);
    }
    if (baud_host_busy(&hbaud) || host.phase == H_WAITUP) {
        return; /* no new work while the rate changes: the next session replays the frame */
    }
    while (link_send_space(&host.link) > 0) {
        size_t len = 0;
        int n;

        switch (host.phase) {
        case H_STATE: {
            struct msg_state_item it;

            memset(&it, 0, sizeof(it));
            it.type = MSG_ST_VIEWPORT;
            it.u.viewport.w = SIM_FB_W;
            it.u.viewport.h = SIM_FB_H;
            msg_state_append(p, sizeof(p), &len, &it);
            memset(&it, 0, sizeof(it));
            it.type = MSG_ST_LIGHT;
            it.u.light.dir[2] = -16384;
            msg_state_append(p, sizeof(p), &len, &it);
            (void)link_send(&host.link, LINK_T_SET_STATE, p, len);
            host.phase = H_BEGIN;
            break;
        }
        case H_BEGIN: {
            struct msg_begin_frame b = {host.frame_id, MSG_BEGIN_CLEAR_COLOR};

            n = msg_begin_frame_put(p, sizeof(p), &b);
            (void)link_send(&host.link, LINK_T_BEGIN_FRAME, p, (size_t)n);
            host.next_index = 0;
            host.crc = CRC32C_INIT;
            host.expect_fb = expect_fb(host.frame_id);
            if (!host.frame_started) {
                host.frame_started = 1;
                host.frame_t0 = now;
            }
            host.phase = H_TRIS;
            break;
        }
        case H_TRIS: {
            struct msg_tri t;
            uint8_t fmt = frame_rgb(host.frame_id) ? MSG_TRI_FMT_RGB : MSG_TRI_FMT_LIT;
            unsigned rec = (unsigned)msg_tri_size(fmt);
            unsigned kmax = fmt == MSG_TRI_FMT_LIT ? MSG_TRI_BATCH_MAX_LIT : MSG_TRI_BATCH_MAX_RGB;
            unsigned k = link_batch_hint(&host.link, kmax, rec,
                                         LINK_OVERHEAD + MSG_TRI_BATCH_HDR + 2);
            struct msg_tri_batch b;

            if (cfg->batch != 0) {
                k = cfg->batch < kmax ? cfg->batch : kmax;
            }
            if (k > cfg->tris - host.next_index) {
                k = cfg->tris - host.next_index;
            }
            b.frame_id = host.frame_id;
            b.first_index = host.next_index;
            b.count = (uint8_t)k;
            b.format = fmt;
            len = (size_t)msg_tri_batch_hdr_put(p, sizeof(p), &b);
            for (unsigned i = 0; i < k; i++) {
                gen_tri(host.frame_id, host.next_index + i, &t);
                n = msg_tri_put(p + len, sizeof(p) - len, &t);
                host.crc = crc32c_update(host.crc, p + len, (size_t)n);
                len += (size_t)n;
            }
            (void)link_send(&host.link, LINK_T_TRI_BATCH, p, len);
            host.next_index += k;
            if (host.next_index >= cfg->tris) {
                host.phase = H_END;
            }
            break;
        }
        case H_END: {
            struct msg_end_frame e = {host.frame_id, cfg->tris, host.crc ^ CRC32C_XOROUT};

            host.crc ^= CRC32C_XOROUT;
            n = msg_end_frame_put(p, sizeof(p), &e);
            (void)link_send(&host.link, LINK_T_END_FRAME, p, (size_t)n);
            host.phase = H_WAIT;
            host.wait_since = now;
            break;
        }
        default:
            return;
        }
    }
}

/* ---- the event loop ---- */

/* A receiver set to another rate than the sender's samples noise: random bytes, each a
 * framing error (the UART's LSR flags; the link drops the frame they are in). */
static void
noise(struct chunk *c, uint32_t rx_rate)
{
    if (c->rate == rx_rate) {
        return;
    }
    res->noise_frames++;
    for (unsigned i = 0; i < c->n; i++) {
        c->b[i] = (uint8_t)rng_next(&rng);
        c->bad[i] = 1;
    }
}

static void
deliver(uint64_t now)
{
    while (to_dev.count > 0 && to_dev.q[to_dev.head].t <= now) {
        noise(&to_dev.q[to_dev.head], dev.baud.cur);
        ring_put(&to_dev.q[to_dev.head]);
        to_dev.head = (to_dev.head + 1) % QMAX;
        to_dev.count--;
    }
    while (to_host.count > 0 && to_host.q[to_host.head].t <= now) {
        struct chunk *c = &to_host.q[to_host.head];

        noise(c, hbaud.cur);
        feed(&host.link, NULL, c->b, c->bad, c->n, (uint32_t)(now / 1000));
        to_host.head = (to_host.head + 1) % QMAX;
        to_host.count--;
    }
}

static void
run(const struct sim_cfg *c, struct sim_res *r)
{
    uint64_t now = 0, next_stall, next_rdev, next_rhost, emitted = 0, time_limit;
    uint8_t w[LINK_MAX_WIRE + 8];
    int n;

    cfg = c;
    res = r;
    memset(r, 0, sizeof(*r));
    rng_seed(&rng, c->seed);
    byte_ns = 10000000000ull / c->baud;
    n_dev_rates = uart_rates(SIM_UART_CLK, SIM_UART_MAX_BAUD, dev_rates, MSG_RATES_MAX);
    memset(&to_dev, 0, sizeof(to_dev));
    memset(&to_host, 0, sizeof(to_host));
    for (struct dir *d = &to_dev; d != NULL; d = (d == &to_dev) ? &to_host : NULL) {
        d->bit_gap = geom(c->ber);
        d->drop_gap = geom(c->p_drop);
        d->ins_gap = geom(c->p_insert);
        d->burst_gap = geom(c->p_burst);
    }
    stall_until = 0;
    reset_at = 0;
    dev_boot(0);
    host_boot(0);
    host.frame_id = 1;
    host.frame_started = 0;
    next_stall = c->stall_a ? (uint32_t)rng_range(&rng, c->stall_a, c->stall_b) : UINT64_MAX;
    next_rdev = c->rdev_a ? (uint32_t)rng_range(&rng, c->rdev_a, c->rdev_b) : UINT64_MAX;
    next_rhost = c->rhost_a ? (uint32_t)rng_range(&rng, c->rhost_a, c->rhost_b) : UINT64_MAX;

    if (getenv("SIM_TRACE") != NULL) {
        double a, b;

        if (sscanf(getenv("SIM_TRACE"), "%lf:%lf", &a, &b) == 2) {
            trace_from = (uint64_t)(a * 1e9);
            trace_to = (uint64_t)(b * 1e9);
        }
    }
    /* Generous bound on simulated time: 100 maximal frame times per host frame, plus 60 s. */
    time_limit = c->frames * 100u * LINK_MAX_WIRE * byte_ns + 60000000000ull;
    while (r->host_frames < c->frames) {
        uint32_t us = (uint32_t)(now / 1000);

        trace_now = now;
        uint64_t t_next = UINT64_MAX, t;

        deliver(now);
        if (c->period_ms != 0) {
            uint64_t period = c->period_ms * 1000000ull, start = now - now % period;

            if (now - start < c->pause_ms * 1000000ull && stall_until < start + c->pause_ms * 1000000ull) {
                stall_until = start + c->pause_ms * 1000000ull;
            }
        }
        /* device: drain the UART ring and run the firmware unless stalled */
        if (now >= stall_until) {
            if (ring_n > 0) {
                feed(NULL, &dev, ring_b, ring_bad, ring_n, us);
                ring_n = 0;
            }
            while (to_host.line_free <= now &&
                   (n = app_tx(&dev, us, w, sizeof(w))) > 0) {
                emit(&to_host, now, w, (size_t)n);
                r->dev_frames++;
            }
            /* CONFIG_ACK is on the line (its bytes keep the old rate): switch */
            uint32_t rate = baud_dev_due(&dev.baud, &dev.link, us);

            if (rate != 0) {
                set_rate(&to_host, rate);
                baud_dev_switched(&dev.baud, &dev.link, rate, us);
            }
        }
        host_step(now);
        while (to_dev.line_free <= now && (n = link_tx(&host.link, us, w, sizeof(w))) > 0) {
            emit(&to_dev, now, w, (size_t)n);
            r->host_frames++;
            emitted++;
            if (emitted >= next_stall) {
                r->stalls++;
                stall_until = now + (uint64_t)(uint32_t)rng_range(&rng, 1, 100) * 1000000ull;
                next_stall = emitted + (uint32_t)rng_range(&rng, c->stall_a, c->stall_b);
            }
            if (emitted >= next_rdev) {
                r->resets_dev++;
                reset_at = reset_at ? reset_at : now;
                dev_boot(now);
                stall_until = 0;
                /* a tenth of the resets hit the next handshake or the first frames */
                next_rdev = emitted + (uint32_t)(rng_unit(&rng) < 0.1
                                                     ? rng_range(&rng, 1, 3)
                                                     : rng_range(&rng, c->rdev_a, c->rdev_b));
            }
            if (emitted >= next_rhost) {
                r->resets_host++;
                reset_at = reset_at ? reset_at : now;
                host_boot(now);
                next_rhost = emitted + (uint32_t)(rng_unit(&rng) < 0.1
                                                     ? rng_range(&rng, 1, 3)
                                                     : rng_range(&rng, c->rhost_a, c->rhost_b));
                break;
            }
        }
        /* next event */
        if (to_dev.count > 0) {
            t_next = to_dev.q[to_dev.head].t;
        }
        if (to_host.count > 0 && to_host.q[to_host.head].t < t_next) {
            t_next = to_host.q[to_host.head].t;
        }
        t = to_dev.line_free > now ? to_dev.line_free
                                   : now + 1000ull * link_next_timeout(&host.link, us);
        t_next = t < t_next ? t : t_next;
        if (now < stall_until) {
            t = stall_until;
        } else {
            t = to_host.line_free > now ? to_host.line_free
                                        : now + 1000ull * app_next_timeout(&dev, us);
        }
        t_next = t < t_next ? t : t_next;
        /* Nothing due before t_next; if something claims to be due now and did not act, step
         * one byte time so the loop always advances. */
        now = t_next > now ? t_next : now + byte_ns;
        if (now > time_limit) {
            r->stuck++; /* bounded: a run that stops making progress ends here */
            break;
        }
    }
    r->sim_ns = now;
    if (getenv("SIM_DEBUG") != NULL) {
        for (int i = 0; i < LINK_C_COUNT; i++) {
            fprintf(stderr, "ctr %2d host %10u dev %10u\n", i, host.link.stats.c[i],
                    dev.link.stats.c[i]);
        }
        fprintf(stderr, "host rto %u floor %u spurious %u srtt %u rttvar %u fer %u k %u\n", host.link.rto, host.link.rto_floor, host.link.spurious,
                host.link.srtt, host.link.rttvar, host.link.fer, host.link.batch_k);
    }
    r->retx = host.link.stats.c[LINK_C_RETX] + dev.link.stats.c[LINK_C_RETX];
    r->host_retx = host.link.stats.c[LINK_C_RETX];
    r->dev_dup = dev.link.stats.c[LINK_C_DUP];
    r->credit_violation = dev.link.stats.c[LINK_C_CREDIT_VIOLATION];
    r->outcome = hbaud.outcome;
    r->refused_code = hbaud.refused_code;
    r->host_rate = hbaud.cur;
    r->dev_rate = dev.baud.cur;
    r->dev_fallbacks = dev.baud.fallbacks;
    r->dev_unsupported = dev.link.stats.c[LINK_C_UNSUPPORTED];
}

/* ---- reporting ---- */

static double
tris_per_s(const struct sim_res *r)
{
    return r->sim_ns ? (double)r->tris_ok * 1e9 / (double)r->sim_ns : 0;
}

static void
report(const char *name, const struct sim_cfg *c, const struct sim_res *r)
{
    double tps = tris_per_s(r), line = c->baud / 10.0;

    printf("# %-14s baud %7u: %8llu frames, %.3f s simulated, %7.1f tri/s (%.1f%% of line as "
           "44 B records), ok frames %llu, retx %llu (host %llu, duplicates at the device %llu), "
           "undetected %llu/%llu accepted, mismatch "
           "%llu, bad result %llu, resets dev %llu host %llu, connects %llu, max HELLO tries "
           "%llu (max recovery %.1f ms; up after 1/2/3/4/5+ tries %llu/%llu/%llu/%llu/%llu), "
           "stalls %llu, ring overflow %llu, longest frame %.1f ms, stuck %llu (first after %llu "
           "frames)\n",
           name, c->baud, (unsigned long long)r->host_frames, (double)r->sim_ns / 1e9, tps,
           100.0 * tps * MSG_TRI_LIT_SIZE / line, (unsigned long long)r->frames_ok,
           (unsigned long long)r->retx, (unsigned long long)r->host_retx,
           (unsigned long long)r->dev_dup, (unsigned long long)r->undetected,
           (unsigned long long)r->accepted, (unsigned long long)r->mismatches,
           (unsigned long long)r->bad_result, (unsigned long long)r->resets_dev,
           (unsigned long long)r->resets_host, (unsigned long long)r->connects,
           (unsigned long long)r->max_hello_tries, (double)r->max_recovery_ns / 1e6,
           (unsigned long long)r->hello_hist[0], (unsigned long long)r->hello_hist[1],
           (unsigned long long)r->hello_hist[2], (unsigned long long)r->hello_hist[3],
           (unsigned long long)r->hello_hist[4], (unsigned long long)r->stalls,
           (unsigned long long)r->ring_overflow, (double)r->max_frame_ns / 1e6,
           (unsigned long long)r->stuck, (unsigned long long)r->stuck_at_frames);
}

static void
check_zeros(const char *name, const struct sim_res *r)
{
    CHECK(r->undetected == 0, "%s: 0 undetected corrupted frames (%llu of %llu accepted)", name,
          (unsigned long long)r->undetected, (unsigned long long)r->accepted);
    CHECK(r->bad_result == 0 && r->mismatches == 0,
          "%s: delivered triangles = sent, once, in order (%llu frames ok, %llu bad, %llu "
          "mismatch)",
          name, (unsigned long long)r->frames_ok, (unsigned long long)r->bad_result,
          (unsigned long long)r->mismatches);
    CHECK(r->stuck == 0 && r->frames_ok > 0 && r->bad_emit == 0,
          "%s: progress without the watchdog (%llu stuck), every emitted frame well formed (%llu "
          "bad)",
          name, (unsigned long long)r->stuck, (unsigned long long)r->bad_emit);
}

static struct sim_cfg
base(uint64_t frames, uint32_t baud)
{
    struct sim_cfg c;

    memset(&c, 0, sizeof(c));
    c.seed = 1;
    c.baud = baud;
    c.frames = frames;
    c.tris = 500;
    c.rgb_every = 4;
    c.window = 16;
    return c;
}

/* firmware/link/PROTOCOL.md 11's figures (44-byte records, 5 per frame, no batch header). */
static double
protocol_figure(uint32_t baud)
{
    return baud == 115200 ? 242 : baud == 921600 ? 1936 : 6303;
}

/* S9: everything at once at 115200, with resets mid-frame and mid-handshake. */
static struct sim_cfg
all_faults(uint64_t frames)
{
    struct sim_cfg c = base(frames, 115200);

    c.ber = 1e-4;
    c.p_drop = c.p_insert = c.p_burst = 1e-5;
    c.p_dup = c.p_reorder = 0.01;
    c.p_trunc = 0.005;
    c.rdev_a = c.rhost_a = 50;
    c.rdev_b = c.rhost_b = 2000;
    c.stall_a = 50;
    c.stall_b = 2000;
    c.seed = 60;
    return c;
}

/* The two failures the 10^6-frame matrix found, replayed from their seeds (each failed before
 * its fix in firmware/link/link.c; the frame counts stop just after the failure). */
static int
regress(void)
{
    struct sim_cfg c = base(660000, 921600);
    struct sim_res r;

    /* S1 BER 1e-3, seed 13: after 649308 frames a frame waited > 3 s (the watchdog). Every
     * retransmission was damaged and answered with an ERR_HINT ack, yet the RTO doubled to
     * 1 s per try as if the peer were silent. */
    c.rgb_every = 0;
    c.ber = 1e-3;
    c.seed = 13;
    run(&c, &r);
    report("R1 S1 1e-3 #13", &c, &r);
    check_zeros("R1 BER 1e-3 seed 13", &r);
    CHECK(r.max_frame_ns <= 3000000000ull,
          "R1: every frame done within 3 s of its BEGIN_FRAME (longest %.1f ms)",
          (double)r.max_frame_ns / 1e6);
    /* S9 seed 60: after ~74000 frames a reset needed 4 HELLO attempts (two HELLOs damaged,
     * then the HELLO_ACK): one copy of each per 200 ms attempt. */
    c = all_faults(76000);
    run(&c, &r);
    report("R2 S9 #60", &c, &r);
    check_zeros("R2 all faults seed 60", &r);
    CHECK(r.max_hello_tries <= 3 && r.max_recovery_ns <= 1000000000ull &&
              r.resets_dev + r.resets_host >= 100,
          "R2: %llu resets, each recovered within %llu <= 3 HELLO attempts and %.1f <= 1000 ms",
          (unsigned long long)(r.resets_dev + r.resets_host),
          (unsigned long long)r.max_hello_tries, (double)r.max_recovery_ns / 1e6);
    return check_done();
}

static const char *
outcome_name(enum baud_outcome o)
{
    static const char *names[] = {"pending", "ok", "no feature", "not listed", "refused",
                                  "fell back"};

    return names[o];
}

static void
report_baud(const char *name, const struct sim_res *r)
{
    printf("# %-14s baud switch: %s (code %u), host at %u, device at %u, switched at %.1f ms, "
           "fell back at %.1f ms, %llu chunks at a wrong rate, device fallbacks %u\n",
           name, outcome_name(r->outcome), r->refused_code, r->host_rate, r->dev_rate,
           (double)r->switched_ns / 1e6, (double)r->fell_back_ns / 1e6,
           (unsigned long long)r->noise_frames, r->dev_fallbacks);
}

/* One baud cell: run, report, and the checks every cell has. */
static void
baud_run(const char *name, const struct sim_cfg *c, struct sim_res *r)
{
    run(c, r);
    report(name, c, r);
    report_baud(name, r);
    check_zeros(name, r);
}

/* B: the baud switch (firmware/link/baud.h), from 115200 as every board boots. */
static void
baud_cells(uint64_t frames)
{
    static const uint32_t to[] = {921600, 3000000};
    struct sim_cfg c;
    struct sim_res r;
    char name[64];

    /* B0: throughput after the switch, against firmware/link/PROTOCOL.md 11's figures for
     * the line rate (the run includes the handshake at 115200 and the switch). */
    for (unsigned i = 0; i < 2; i++) {
        c = base(frames, 115200);
        c.rgb_every = 0;
        c.switch_to = to[i];
        c.seed = 80 + i;
        snprintf(name, sizeof(name), "B0 to %u", to[i]);
        baud_run(name, &c, &r);
        CHECK(r.outcome == BAUD_OK && r.host_rate == to[i] && r.dev_rate == to[i] &&
                  r.switched_ns > 0 && r.switched_ns < 100000000ull,
              "%s: both ends switched from 115200 (outcome %s, at %.1f ms < 100 ms)", name,
              outcome_name(r.outcome), (double)r.switched_ns / 1e6);
        CHECK(tris_per_s(&r) >= 0.9 * protocol_figure(to[i]),
              "%s: %.1f tri/s >= 90%% of PROTOCOL's %.0f at %u baud", name, tris_per_s(&r),
              protocol_figure(to[i]), to[i]);
    }
    /* B1: the first frames at the new rate are lost (HELLO, HELLO_ACK copies): the switch
     * still completes, a HELLO attempt or two later. */
    c = base(10000, 115200); /* B1-B5: fixed sizes, the same at every scale of the matrix */
    c.switch_to = 921600;
    c.lose_new = 3;
    c.seed = 82;
    baud_run("B1 lose 3", &c, &r);
    CHECK(r.outcome == BAUD_OK && r.host_rate == 921600 && r.dev_rate == 921600,
          "B1: 3 frames lost each way after the switch: switched anyway (%s)",
          outcome_name(r.outcome));
    /* B2: nothing gets through at the new rate: both ends fall back to 115200 within the
     * stated bounds (host BAUD_TRY_US, device BAUD_FALLBACK_US) and the frames complete. */
    c = base(5000, 115200);
    c.switch_to = 3000000;
    c.lose_new = UINT32_MAX;
    c.seed = 83;
    baud_run("B2 lose all", &c, &r);
    CHECK(r.outcome == BAUD_FELL_BACK && r.host_rate == 115200 && r.dev_rate == 115200 &&
              r.dev_fallbacks == 1 &&
              r.fell_back_ns <= (BAUD_FALLBACK_US + 2u * LINK_HELLO_US) * 1000ull + 1000000000ull,
          "B2: the new rate carries nothing: both back at 115200 (outcome %s, device "
          "fallbacks %u), up again %.0f ms after the start (<= fallback %u ms + 2 HELLO "
          "periods + 1 s)",
          outcome_name(r.outcome), r.dev_fallbacks, (double)r.fell_back_ns / 1e6,
          BAUD_FALLBACK_US / 1000u);
    /* B3: a device without the feature (v1.0): no CONFIG is sent, everything at 115200. */
    c = base(5000, 115200);
    c.switch_to = 921600;
    c.dev_plain = 1;
    c.seed = 84;
    baud_run("B3 v1.0 device", &c, &r);
    CHECK(r.outcome == BAUD_NO_FEATURE && r.host_rate == 115200 && r.dev_rate == 115200 &&
              r.dev_unsupported == 0,
          "B3: v1.0 device: outcome %s, both at 115200, %u unsupported frames at the device",
          outcome_name(r.outcome), r.dev_unsupported);
    /* B4: the device refuses a rate it does not list (the host is made to believe it does). */
    c = base(5000, 115200);
    c.switch_to = 2500000;
    c.claim_listed = 1;
    c.seed = 85;
    baud_run("B4 refused", &c, &r);
    CHECK(r.outcome == BAUD_REFUSED && r.refused_code == LINK_E_BAD_RATE &&
              r.host_rate == 115200 && r.dev_rate == 115200,
          "B4: CONFIG(2500000) refused with code %u (BAD_RATE %u), both at 115200",
          r.refused_code, LINK_E_BAD_RATE);
    /* B5: device resets at 3 Mbaud: it reboots at 115200; the host finds it there and
     * switches again. */
    c = base(20000, 115200);
    c.switch_to = 3000000;
    c.rdev_a = 1000;
    c.rdev_b = 4000;
    c.seed = 86;
    baud_run("B5 dev resets", &c, &r);
    CHECK(r.resets_dev > 0 && r.host_switches > r.resets_dev / 2u && r.outcome == BAUD_OK &&
              r.host_rate == 3000000 && r.dev_rate == 3000000,
          "B5: %llu device resets (to 115200), %u switches to 3000000 (> half the resets), "
          "both at 3000000 at the end (host %u, device %u)",
          (unsigned long long)r.resets_dev, r.host_switches, r.host_rate, r.dev_rate);
}

static int
matrix(uint64_t frames)
{
    static const uint32_t bauds[] = {115200, 921600, 3000000};
    static const double bers[] = {1e-6, 1e-5, 1e-4, 1e-3};
    static const double retain_goal[] = {0.99, 0.95, 0.75, 0.35};
    struct sim_cfg c;
    struct sim_res r;
    double clean[3];
    char name[64];
    uint64_t resets;

#if LINK_WEAK_CHECK
    /* Positive control: a weak check must let corrupted frames through, and the oracle must
     * see them. */
    /* Full 5-record frames (as the CRC-16 survey measured): the adaptive batch would
     * shrink frames to one record at this BER and leave a weak check little to miss. */
    c = base(frames, 921600);
    c.ber = 1e-3;
    c.batch = 5;
    c.rgb_every = 0;
    run(&c, &r);
    report("S7 weak check", &c, &r);
    CHECK(r.undetected > 0, "S7 positive control (LINK_WEAK_CHECK=%d): undetected corrupted "
          "frames seen by the oracle: %llu", LINK_WEAK_CHECK, (unsigned long long)r.undetected);
    return check_done();
#endif
    /* S0 and S1: 44-byte lit records only, as the protocol's figures assume. */
    for (int i = 0; i < 3; i++) {
        c = base(frames, bauds[i]);
        c.rgb_every = 0;
        run(&c, &r);
        snprintf(name, sizeof(name), "S0 clean");
        report(name, &c, &r);
        clean[i] = tris_per_s(&r);
        check_zeros(name, &r);
        CHECK(clean[i] >= 0.9 * protocol_figure(bauds[i]),
              "S0 %u baud: %.1f tri/s >= 90%% of PROTOCOL's %.0f", bauds[i], clean[i],
              protocol_figure(bauds[i]));
        CHECK(r.retx == 0, "S0 %u baud: 0 retransmissions on a clean line (%llu)", bauds[i],
              (unsigned long long)r.retx);
    }
    for (int k = 0; k < 4; k++) {
        c = base(frames, 921600);
        c.rgb_every = 0;
        c.ber = bers[k];
        c.seed = 10 + (uint64_t)k;
        run(&c, &r);
        snprintf(name, sizeof(name), "S1 BER %.0e", bers[k]);
        report(name, &c, &r);
        check_zeros(name, &r);
        CHECK(tris_per_s(&r) >= retain_goal[k] * clean[1], "%s: retained %.1f%% >= %.0f%%",
              name, 100 * tris_per_s(&r) / clean[1], 100 * retain_goal[k]);
    }
    for (int k = 0; k < 2; k++) {
        c = base(frames, 921600);
        c.p_drop = c.p_insert = c.p_burst = k == 0 ? 1e-5 : 1e-4;
        c.ber = 1e-5;
        c.seed = 20 + (uint64_t)k;
        run(&c, &r);
        snprintf(name, sizeof(name), "S2 drop/ins %.0e", c.p_drop);
        report(name, &c, &r);
        check_zeros(name, &r);
        CHECK(tris_per_s(&r) >= (k == 0 ? 0.95 : 0.70) * clean[1], "%s: retained %.1f%%", name,
              100 * tris_per_s(&r) / clean[1]);
    }
    c = base(frames, 921600);
    c.p_dup = 0.05;
    c.p_reorder = 0.05;
    c.p_trunc = 0.01;
    c.seed = 30;
    run(&c, &r);
    report("S3 dup/reord", &c, &r);
    check_zeros("S3 dup/reorder/trunc", &r);
    CHECK(tris_per_s(&r) >= 0.85 * clean[1], "S3: retained %.1f%% >= 85%%",
          100 * tris_per_s(&r) / clean[1]);
    c = base(frames, 921600);
    c.rdev_a = 100;
    c.rdev_b = 10000;
    c.rhost_a = 100;
    c.rhost_b = 10000;
    c.seed = 40;
    run(&c, &r);
    report("S4 resets", &c, &r);
    resets = r.resets_dev + r.resets_host;
    check_zeros("S4 resets", &r);
    CHECK(r.max_hello_tries <= 3 && r.resets_dev + r.resets_host > 0 &&
              r.max_recovery_ns <= 100000000ull,
          "S4: %llu resets, each recovered within %llu <= 3 HELLO attempts and %.1f <= 100 ms",
          (unsigned long long)(r.resets_dev + r.resets_host),
          (unsigned long long)r.max_hello_tries, (double)r.max_recovery_ns / 1e6);
    /* Frequent resets of both sides (>= 10^3 of them at the make-test size), small frames. */
    c = base(frames, 921600);
    c.tris = 100;
    c.rdev_a = c.rhost_a = 20;
    c.rdev_b = c.rhost_b = 500;
    c.seed = 45;
    run(&c, &r);
    report("S4b resets", &c, &r);
    resets += r.resets_dev + r.resets_host;
    check_zeros("S4b frequent resets", &r);
    CHECK(r.max_hello_tries <= 3 && r.resets_dev + r.resets_host >= frames / 200,
          "S4b: %llu resets (>= %llu), each recovered within %llu <= 3 HELLO attempts",
          (unsigned long long)(r.resets_dev + r.resets_host), (unsigned long long)(frames / 200),
          (unsigned long long)r.max_hello_tries);
    c = base(frames, 921600);
    c.stall_a = 10;
    c.stall_b = 1000;
    c.seed = 50;
    run(&c, &r);
    report("S5 stalls", &c, &r);
    check_zeros("S5 stalls", &r);
    /* During a stall the firmware's link task does not run, so the 1 KiB UART ring holds only
     * ~4 of the 16 credited frames: the rest overflow, are flagged by the ISR and repaired by
     * the ARQ (counted, not lost). Credits are never violated. */
    CHECK(r.credit_violation == 0,
          "S5: %llu stalls, credit violations %llu, UART ring overflow bytes %llu (repaired)",
          (unsigned long long)r.stalls, (unsigned long long)r.credit_violation,
          (unsigned long long)r.ring_overflow);
    /* A device that stops or crawls (issue 16: a QEMU stopped 150 ms in every 400 ms, or 20
     * in every 30), through tristream's window of 3, on a clean line: every retransmission
     * is spurious (the device's duplicate count says so). A timer that did not adapt (main
     * at a434c26) resent 19 % of the frames in S6 115200, 9 % in S6 921600 and 26 % in S7
     * 921600 (10^5 frames per cell). Throughput against the same line unstopped. */
    {
        static const struct {
            const char *name;
            uint32_t baud, pause, period;
        } cells[] = {
            {"S6 stops 115200", 115200, 150, 400}, {"S6 stops 921600", 921600, 150, 400},
            {"S7 slow 115200", 115200, 20, 30},    {"S7 slow 921600", 921600, 20, 30},
        };
        double clean_tps[2];

        for (unsigned i = 0; i < 2; i++) {
            c = base(frames / 10, i == 0 ? 115200 : 921600);
            c.window = 3;
            run(&c, &r);
            clean_tps[i] = tris_per_s(&r);
        }
        for (unsigned i = 0; i < sizeof(cells) / sizeof(cells[0]); i++) {
            double ratio;

            c = base(frames / 10, cells[i].baud);
            c.window = 3;
            c.pause_ms = cells[i].pause;
            c.period_ms = cells[i].period;
            c.seed = 70 + i;
            run(&c, &r);
            report(cells[i].name, &c, &r);
            check_zeros(cells[i].name, &r);
            ratio = tris_per_s(&r) / clean_tps[cells[i].baud == 115200 ? 0 : 1];
            CHECK(r.host_retx * 20u <= r.host_frames && r.dev_dup * 20u <= r.host_frames,
                  "%s (stopped %u ms in %u): %llu retransmitted, %llu duplicates at the device, "
                  "of %llu frames (<= 5 %%); %.0f %% of the unstopped throughput",
                  cells[i].name, cells[i].pause, cells[i].period,
                  (unsigned long long)r.host_retx, (unsigned long long)r.dev_dup,
                  (unsigned long long)r.host_frames, 100.0 * ratio);
            /* running (period - pause) / period of the time bounds it from below (bytes
             * still land in the UART ring during a stop); half of that is the floor. */
            CHECK(ratio >= 0.5 * (cells[i].period - cells[i].pause) / cells[i].period,
                  "%s: throughput %.0f %% >= half of the device's running share %.0f %%",
                  cells[i].name, 100.0 * ratio,
                  100.0 * (cells[i].period - cells[i].pause) / cells[i].period);
        }
    }
    c = all_faults(frames);
    run(&c, &r);
    resets += r.resets_dev + r.resets_host;
    report("S9 everything", &c, &r);
    check_zeros("S9 all faults", &r);
    CHECK(r.max_hello_tries <= 3 && r.max_recovery_ns <= 1000000000ull,
          "S9 115200, all faults: %llu resets recovered within %llu <= 3 HELLO attempts and "
          "%.1f <= 1000 ms",
          (unsigned long long)(r.resets_dev + r.resets_host),
          (unsigned long long)r.max_hello_tries, (double)r.max_recovery_ns / 1e6);
    CHECK(resets >= frames / 1000, "matrix: %llu resets in all (>= %llu, 10^3 per 10^6 frames)",
          (unsigned long long)resets, (unsigned long long)(frames / 1000));
    baud_cells(frames / 10);
    return check_done();
}

/* The CRC-32C this build uses (the SSE4.2 instruction with -msse4.2, else the table) must
 * equal the bitwise reference: random buffers of every length up to a wire frame, random
 * start states. */
static void
crc_selfcheck(void)
{
    uint8_t b[LINK_MAX_WIRE];
    unsigned bad = 0;

    rng_seed(&rng, 0xC5C);
    for (unsigned i = 0; i < 4000; i++) {
        size_t n = i % sizeof(b);
        uint32_t s0 = (uint32_t)rng_next(&rng);

        for (size_t k = 0; k < n; k++) {
            b[k] = (uint8_t)rng_next(&rng);
        }
        bad += crc32c_update(s0, b, n) != crc32c_update_bitwise(s0, b, n);
    }
    CHECK(bad == 0 && crc32c("123456789", 9) == CRC32C_CHECK,
          "CRC-32C of this build = the bitwise form on 4000 buffers (%u differ)", bad);
}

static void
parse_pair(const char *s, uint32_t *a, uint32_t *b)
{
    if (sscanf(s, "%u:%u", a, b) != 2 || *a == 0 || *b < *a) {
        fprintf(stderr, "sim: expected A:B with 0 < A <= B, got '%s'\n", s);
        exit(2);
    }
}

int
main(int argc, char **argv)
{
    struct sim_cfg c = base(100000, 921600);
    struct sim_res r;
#ifdef SIM_DEFAULT_MATRIX
    int do_matrix = 1; /* the make-test build: no arguments runs the matrix */
    uint64_t mframes = SIM_DEFAULT_MATRIX;
#else
    int do_matrix = 0;
    uint64_t mframes = 1000000;
#endif

    crc_selfcheck();
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;

        if (strcmp(a, "--matrix") == 0) {
            do_matrix = 1;
            continue;
        }
        if (strcmp(a, "--regress") == 0) {
            return regress();
        }
        if (strcmp(a, "--baud-cells") == 0) {
            baud_cells(mframes / 10);
            return check_done();
        }
        if (strcmp(a, "--quick") == 0) {
            mframes = 100000;
            continue;
        }
        if (v == NULL) {
            fprintf(stderr, "sim: %s needs a value (see the comment at the top of sim.c)\n", a);
            return 2;
        }
        i++;
        if (strcmp(a, "--frames") == 0) {
            c.frames = mframes = strtoull(v, NULL, 0);
        } else if (strcmp(a, "--baud") == 0) {
            c.baud = (uint32_t)strtoul(v, NULL, 0);
        } else if (strcmp(a, "--ber") == 0) {
            c.ber = atof(v);
        } else if (strcmp(a, "--drop") == 0) {
            c.p_drop = atof(v);
        } else if (strcmp(a, "--insert") == 0) {
            c.p_insert = atof(v);
        } else if (strcmp(a, "--burst") == 0) {
            c.p_burst = atof(v);
        } else if (strcmp(a, "--dup") == 0) {
            c.p_dup = atof(v);
        } else if (strcmp(a, "--reorder") == 0) {
            c.p_reorder = atof(v);
        } else if (strcmp(a, "--trunc") == 0) {
            c.p_trunc = atof(v);
        } else if (strcmp(a, "--stall") == 0) {
            parse_pair(v, &c.stall_a, &c.stall_b);
        } else if (strcmp(a, "--pause") == 0) {
            parse_pair(v, &c.pause_ms, &c.period_ms);
        } else if (strcmp(a, "--reset-dev") == 0) {
            parse_pair(v, &c.rdev_a, &c.rdev_b);
        } else if (strcmp(a, "--reset-host") == 0) {
            parse_pair(v, &c.rhost_a, &c.rhost_b);
        } else if (strcmp(a, "--tris") == 0) {
            c.tris = (uint32_t)strtoul(v, NULL, 0);
        } else if (strcmp(a, "--batch") == 0) {
            c.batch = (uint32_t)strtoul(v, NULL, 0);
        } else if (strcmp(a, "--rgb-every") == 0) {
            c.rgb_every = (uint32_t)strtoul(v, NULL, 0);
        } else if (strcmp(a, "--window") == 0) {
            c.window = (uint8_t)strtoul(v, NULL, 0);
        } else if (strcmp(a, "--switch") == 0) {
            c.switch_to = (uint32_t)strtoul(v, NULL, 0);
        } else if (strcmp(a, "--lose-new") == 0) {
            c.lose_new = (uint32_t)strtoul(v, NULL, 0);
        } else if (strcmp(a, "--seed") == 0) {
            c.seed = strtoull(v, NULL, 0);
        } else {
            fprintf(stderr, "sim: unknown option %s\n", a);
            return 2;
        }
    }
#ifdef SIM_DEFAULT_REGRESS
    if (argc == 1) {
        return regress(); /* the make-test build of the regression replays */
    }
#endif
    if (c.baud < 1200 || c.tris == 0 || c.window == 0 || c.window > LINK_MAX_SLOTS) {
        fprintf(stderr, "sim: bad --baud, --tris or --window\n");
        return 2;
    }
    if (do_matrix) {
        return matrix(mframes);
    }
    run(&c, &r);
    report("run", &c, &r);
    check_zeros("run", &r);
    return check_done();
}
