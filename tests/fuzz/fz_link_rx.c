/*
 * tests/fuzz/fz_link_rx.c - harness F1 "link_rx": arbitrary wire bytes, fed in seeded random
 * chunk sizes to the real TRILINK receive path (COBS decoder, header and CRC validation,
 * session and window checks) of a device or host endpoint, idle or in a session.
 *
 * Input: byte 0 = options (bit 0: host role, bit 1: bring a session up first), byte 1 = chunk
 * seed, the rest = the wire bytes. Time advances 1 us per byte, so no timer fires and every
 * byte is accounted for exactly (timers are fuzzed by fz_dev_cmds).
 *
 * Oracles, besides ASan/UBSan:
 *   - every delimiter is accounted for exactly once: a shadow COBS decoder run on the same
 *     bytes predicts the EMPTY, COBS_ERR and OVERSIZE counters, and every frame it closes
 *     lands in exactly one of RUNT, LEN_ERR, CRC_ERR, BAD_MAGIC, BAD_FLAGS, BAD_SESSION or
 *     FRAMES_RX_OK;
 *   - every frame the endpoint accepts (on_frame hook) is one the shadow decoder produced, has
 *     a correct CRC-32C by the bitwise reference, and a consistent header;
 *   - the one-shot cobs_decode() agrees with the incremental decoder on every closed frame,
 *     and re-encoding a decoded frame decodes back to the same bytes;
 *   - slot, window and delivery-FIFO invariants (fz_link_check) after every chunk;
 *   - whatever the endpoint sends in reply is well formed (ends with the delimiter and decodes).
 */
#include <string.h>

#include "firmware/link/cobs.h"
#include "firmware/link/crc32c.h"
#include "tests/fuzz/fuzz.h"

struct shadow {
    struct cobs_dec dec;
    uint8_t buf[LINK_MAX_FRAME];
    uint8_t block[LINK_MAX_WIRE * 2]; /* encoded bytes of the frame being received */
    size_t block_len;
    unsigned empty, bad, oversize, frames;
    uint8_t last[LINK_MAX_FRAME]; /* the last closed frame, for the on_frame check */
    size_t last_len;
    unsigned accepted;
};

static struct link host, dev;

static void
shadow_byte(struct shadow *s, uint8_t b)
{
    enum cobs_rx r = cobs_dec_byte(&s->dec, b);

    if (b != 0 && s->block_len < sizeof(s->block)) {
        s->block[s->block_len++] = b;
    }
    switch (r) {
    case COBS_MORE:
        break;
    case COBS_EMPTY:
        s->empty++;
        break;
    case COBS_BAD:
        s->bad++;
        break;
    case COBS_OVERSIZE:
        s->oversize++;
        break;
    case COBS_FRAME: {
        uint8_t one[LINK_MAX_FRAME], enc[COBS_MAX_ENCODED(LINK_MAX_FRAME)], back[LINK_MAX_FRAME];
        int n1, ne, nb;

        s->frames++;
        memcpy(s->last, s->buf, s->dec.len);
        s->last_len = s->dec.len;
        n1 = cobs_decode(s->block, s->block_len, one, sizeof(one));
        FZ_CHECK(n1 == (int)s->dec.len && memcmp(one, s->buf, s->dec.len) == 0,
                 "one-shot decode gives %d bytes, incremental %u", n1, s->dec.len);
        ne = cobs_encode(s->buf, s->dec.len, enc, sizeof(enc));
        FZ_CHECK(ne > 0 && memchr(enc, 0, (size_t)ne) == NULL, "re-encode failed (%d)", ne);
        nb = cobs_decode(enc, (size_t)ne, back, sizeof(back));
        FZ_CHECK(nb == (int)s->dec.len && memcmp(back, s->buf, s->dec.len) == 0,
                 "decode(encode(x)) != x for %u bytes", s->dec.len);
        break;
    }
    }
    if (b == 0) {
        s->block_len = 0;
    }
}

/* Called by the endpoint for every frame that passed the CRC and header checks. */
static void
on_frame(void *ctx, const uint8_t *f, size_t n)
{
    struct shadow *s = ctx;
    struct link_hdr h;

    s->accepted++;
    FZ_CHECK(n == s->last_len && memcmp(f, s->last, n) == 0,
             "accepted a frame of %zu bytes the shadow decoder did not close", n);
    FZ_CHECK(n >= LINK_OVERHEAD && n <= LINK_MAX_FRAME, "accepted frame of %zu bytes", n);
    wire_hdr_get(f, &h);
    FZ_CHECK(h.magic_ver == LINK_MAGIC_VER && h.rsvd == 0 && h.len == n - LINK_OVERHEAD,
             "accepted header magic %02x rsvd %u len %u for %zu bytes", h.magic_ver, h.rsvd,
             h.len, n);
    FZ_CHECK((crc32c_update_bitwise(CRC32C_INIT, f, n - LINK_CRC_SIZE) ^ CRC32C_XOROUT) ==
                 wire_get32(f + n - LINK_CRC_SIZE),
             "accepted a frame whose CRC-32C is wrong");
}

static void
check_reply(void *ctx, const uint8_t *b, size_t n)
{
    uint8_t frame[LINK_MAX_FRAME];
    struct link_hdr h;
    size_t i = 0;
    int len;

    (void)ctx;
    while (i < n && b[i] == 0) {
        i++; /* leading sync delimiter */
    }
    FZ_CHECK(i < n, "the endpoint sent %zu delimiters and no frame", n);
    len = cobs_decode(b + i, n - i - 1, frame, sizeof(frame));
    FZ_CHECK(len > 0 && wire_frame_check(frame, (size_t)len, &h) == 0,
             "the endpoint sent a malformed frame (%d)", len);
}

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static struct shadow s;
    struct fz_in in = {data, size};
    uint8_t opt = fz_u8(&in), seed = fz_u8(&in);
    struct link *l = (opt & 1u) ? &host : &dev;
    const struct link_stats *st = &l->stats;
    struct link_stats before;
    uint32_t now = 1000, rng = 0x9E3779B9u ^ seed;
    struct link_msg m;
    size_t fed = 0;

    memset(&s, 0, sizeof(s));
    cobs_dec_init(&s.dec, s.buf, LINK_MAX_FRAME);
    if (opt & 2u) {
        fz_link_pair_up(&host, &dev, now);
    } else {
        struct link_config c = {.role = (opt & 1u) ? LINK_ROLE_HOST : LINK_ROLE_DEVICE};

        link_init(l, &c, now);
        if (opt & 4u) {
            link_connect(l, now); /* host: waiting for HELLO_ACK */
        }
    }
    l->cfg.on_frame = on_frame;
    l->cfg.hook_ctx = &s;
    before = *st;
    while (in.n > 0) {
        const uint8_t *chunk;
        size_t k;

        /* Not tests/target/rng.h: this LCG is part of how an input decodes (byte 1 picks the
         * chunk sizes), so changing it would change what every saved corpus input and
         * recorded crash means. */
        rng = rng * 1103515245u + 12345u;
        k = fz_bytes(&in, 1u + (rng >> 16) % 300u, &chunk);
        for (size_t i = 0; i < k; i++) {
            shadow_byte(&s, chunk[i]);
            link_rx(l, chunk + i, 1, now + (uint32_t)i);
        }
        now += (uint32_t)k;
        fed += k;
        fz_link_check(l);
        while (link_recv(l, &m) > 0) {
            FZ_CHECK(m.len <= LINK_MAX_PAYLOAD && LINK_TYPE_IS_RELIABLE(m.type),
                     "delivered type %02x len %u", m.type, m.len);
            link_recv_done(l);
        }
        fz_link_drain(l, now, check_reply, NULL);
        fz_link_check(l);
    }
#define D(id) (st->c[id] - before.c[id])
    FZ_CHECK(D(LINK_C_EMPTY) == s.empty, "EMPTY %u, shadow %u", D(LINK_C_EMPTY), s.empty);
    FZ_CHECK(D(LINK_C_COBS_ERR) == s.bad, "COBS_ERR %u, shadow %u", D(LINK_C_COBS_ERR), s.bad);
    FZ_CHECK(D(LINK_C_OVERSIZE) == s.oversize, "OVERSIZE %u, shadow %u", D(LINK_C_OVERSIZE),
             s.oversize);
    FZ_CHECK(D(LINK_C_RUNT) + D(LINK_C_LEN_ERR) + D(LINK_C_CRC_ERR) + D(LINK_C_BAD_MAGIC) +
                     D(LINK_C_BAD_FLAGS) + D(LINK_C_BAD_SESSION) + D(LINK_C_FRAMES_RX_OK) ==
                 s.frames,
             "%u frames closed, but runt %u len %u crc %u magic %u flags %u session %u ok %u",
             s.frames, D(LINK_C_RUNT), D(LINK_C_LEN_ERR), D(LINK_C_CRC_ERR),
             D(LINK_C_BAD_MAGIC), D(LINK_C_BAD_FLAGS), D(LINK_C_BAD_SESSION),
             D(LINK_C_FRAMES_RX_OK));
    FZ_CHECK(s.accepted <= s.frames, "%u accepted of %u frames", s.accepted, s.frames);
    FZ_CHECK(D(LINK_C_BYTES_RX) == fed, "BYTES_RX %u", D(LINK_C_BYTES_RX));
#undef D
    return 0;
}
