/*
 * tests/fuzz/lib_util.c - the shared harness helpers of fuzz.h: input cursor, failure report,
 * and the link helpers (handshake between two real endpoints, CRC-correct frame injection,
 * endpoint invariants).
 */
#include "tests/fuzz/fuzz.h"

#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "firmware/link/cobs.h"
#include "firmware/link/wire.h"

void
fz_fail(const char *file, int line, const char *cond, const char *fmt, ...)
{
    va_list ap;

    fprintf(stderr, "FAIL %s:%d: invariant `%s` broken: ", file, line, cond);
    va_start(ap, fmt);
    vfprintf(stderr, fmt, ap);
    va_end(ap);
    fputc('\n', stderr);
    abort();
}

uint8_t
fz_u8(struct fz_in *in)
{
    uint8_t v = 0;

    if (in->n > 0) {
        v = in->p[0];
        in->p++;
        in->n--;
    }
    return v;
}

uint16_t
fz_u16(struct fz_in *in)
{
    uint16_t lo = fz_u8(in);

    return (uint16_t)(lo | (fz_u8(in) << 8));
}

uint32_t
fz_u32(struct fz_in *in)
{
    uint32_t lo = fz_u16(in);

    return lo | ((uint32_t)fz_u16(in) << 16);
}

size_t
fz_bytes(struct fz_in *in, size_t want, const uint8_t **out)
{
    size_t n = want < in->n ? want : in->n;

    *out = in->p;
    in->p += n;
    in->n -= n;
    return n;
}

size_t
fz_link_drain(struct link *l, uint32_t now, void (*sink)(void *ctx, const uint8_t *b, size_t n),
              void *ctx)
{
    uint8_t wire[LINK_MAX_WIRE + 1];
    size_t total = 0;
    int n;

    for (int i = 0; i < 64 && (n = link_tx(l, now, wire, sizeof(wire))) > 0; i++) {
        FZ_CHECK((size_t)n <= sizeof(wire), "link_tx returned %d for a %zu-byte buffer", n,
                 sizeof(wire));
        FZ_CHECK(wire[n - 1] == 0, "wire frame of %d bytes does not end with the delimiter", n);
        if (sink != NULL) {
            sink(ctx, wire, (size_t)n);
        }
        total += (size_t)n;
    }
    return total;
}

static void
to_link(void *ctx, const uint8_t *b, size_t n)
{
    link_rx((struct link *)ctx, b, n, 0);
}

void
fz_link_pair_up(struct link *host, struct link *dev, uint32_t now)
{
    static const struct msg_hello_ack caps = {
        .board_vendor = 0x1209, .board_id = 1, .fw_id = "fuzz", .max_frame = LINK_MAX_FRAME,
        .rx_slots = 8, .features = MSG_FEAT_READBACK | MSG_FEAT_STATUS, .max_tris = 100000,
        .n_materials = MSG_MAX_MATERIALS, .n_lights = MSG_MAX_LIGHTS, .fb_w = 64, .fb_h = 48,
        .fb_bpp = 4,
    };
    struct link_config hc = {.role = LINK_ROLE_HOST, .rx_slots = 16, .nonce_seed = 7};
    struct link_config dc = {.role = LINK_ROLE_DEVICE, .rx_slots = 8, .boot_id = 0x5eed,
                             .board = 1, .caps = &caps};

    link_init(host, &hc, now);
    link_init(dev, &dc, now);
    link_connect(host, now);
    for (int round = 0; round < 4 && link_get_state(host) != LINK_S_UP; round++) {
        fz_link_drain(host, now, to_link, dev);
        fz_link_drain(dev, now, to_link, host);
    }
    FZ_CHECK(link_get_state(host) == LINK_S_UP && link_get_state(dev) == LINK_S_UP,
             "clean handshake failed (host state %d, device state %d)", link_get_state(host),
             link_get_state(dev));
    FZ_CHECK(host->session == dev->session, "sessions differ: %u vs %u", host->session,
             dev->session);
    (void)link_events(host);
    (void)link_events(dev);
}

int
fz_link_feed_frame(struct link *l, struct link_hdr *h, const uint8_t *payload, size_t len,
                   size_t chunk, uint32_t now)
{
    uint8_t wire[LINK_MAX_WIRE + 1];
    int n = wire_frame_encode(wire, sizeof(wire), h, payload, len);

    if (n < 0) {
        return n;
    }
    if (chunk == 0) {
        chunk = (size_t)n;
    }
    for (size_t off = 0; off < (size_t)n; off += chunk) {
        size_t k = (size_t)n - off < chunk ? (size_t)n - off : chunk;

        link_rx(l, wire + off, k, now);
    }
    return n;
}

/* Slot owners, as documented on struct link::owner in firmware/link/link.h. */
enum { OWNER_FREE = 0, OWNER_LANDING = 1, OWNER_REORDER = 2, OWNER_DELIVERED = 3 };

void
fz_link_check(const struct link *l)
{
    unsigned n_owner[4] = {0, 0, 0, 0}, n_reorder = 0;
    uint8_t seen[LINK_MAX_SLOTS + 1u];

    memset(seen, 0, sizeof(seen));
    for (unsigned b = 0; b < LINK_MAX_SLOTS + 1u; b++) {
        FZ_CHECK(l->owner[b] <= OWNER_DELIVERED, "buffer %u has owner %u", b, l->owner[b]);
        n_owner[l->owner[b]]++;
        if (l->owner[b] == OWNER_REORDER || l->owner[b] == OWNER_DELIVERED) {
            FZ_CHECK(l->rxlen[b] >= LINK_OVERHEAD && l->rxlen[b] <= LINK_MAX_FRAME,
                     "held buffer %u has length %u", b, l->rxlen[b]);
        }
    }
    FZ_CHECK(l->landing <= LINK_MAX_SLOTS && l->owner[l->landing] == OWNER_LANDING,
             "landing buffer %u has owner %u", l->landing, l->owner[l->landing]);
    FZ_CHECK(n_owner[OWNER_LANDING] == 1, "%u landing buffers", n_owner[OWNER_LANDING]);
    FZ_CHECK(l->dec.buf == l->rxbuf[l->landing], "decoder writes outside the landing buffer");
    FZ_CHECK(l->dec.cap <= LINK_MAX_FRAME && l->dec.len <= l->dec.cap,
             "decoder length %u, capacity %u", l->dec.len, l->dec.cap);
    for (unsigned i = 0; i < LINK_MAX_SLOTS; i++) {
        int8_t b = l->reorder[i];

        if (b >= 0) {
            FZ_CHECK((unsigned)b <= LINK_MAX_SLOTS && l->owner[b] == OWNER_REORDER && !seen[b],
                     "reorder[%u] = %d (owner %u, seen %u)", i, b, l->owner[b], seen[b]);
            FZ_CHECK(i < l->cfg.rx_slots, "reorder slot %u beyond the window %u", i,
                     l->cfg.rx_slots);
            seen[b] = 1;
            n_reorder++;
        }
    }
    FZ_CHECK(n_reorder == n_owner[OWNER_REORDER], "%u reorder entries, %u reorder buffers",
             n_reorder, n_owner[OWNER_REORDER]);
    FZ_CHECK(l->dl_count == n_owner[OWNER_DELIVERED] && l->dl_count <= l->cfg.rx_slots &&
                 l->dl_head < LINK_MAX_SLOTS,
             "delivery FIFO head %u count %u, %u delivered buffers, window %u", l->dl_head,
             l->dl_count, n_owner[OWNER_DELIVERED], l->cfg.rx_slots);
    for (unsigned i = 0; i < l->dl_count; i++) {
        int8_t b = l->deliver[(l->dl_head + i) % LINK_MAX_SLOTS];

        FZ_CHECK(b >= 0 && (unsigned)b <= LINK_MAX_SLOTS && l->owner[b] == OWNER_DELIVERED &&
                     !seen[b],
                 "deliver FIFO entry %u = %d", i, b);
        seen[b] = 1;
    }
    FZ_CHECK(n_owner[OWNER_REORDER] + n_owner[OWNER_DELIVERED] <= l->cfg.rx_slots,
             "%u buffers held for a window of %u", n_owner[OWNER_REORDER] +
             n_owner[OWNER_DELIVERED], l->cfg.rx_slots);
    FZ_CHECK(l->err_n <= 2, "%u queued errors", l->err_n);
}
