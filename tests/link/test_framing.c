/*
 * tests/link/test_framing.c - unit tests of the TRILINK framing layer: CRC-32C vectors and
 * table-vs-bitwise agreement, COBS vectors, boundaries, properties and every decoder rule,
 * header encode/decode and the frame validator, and the payload codecs' bounds checks.
 * Host program (also builds for the target: nothing here needs more than libc).
 */
#include <errno.h>
#include <limits.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "firmware/link/cobs.h"
#include "firmware/link/crc32c.h"
#include "firmware/link/msg.h"
#include "firmware/link/wire.h"
#include "tests/target/check.h"
#include "tests/target/rng.h"

/* The random buffers and packets (seeded in main). */
static struct rng rng;

/* ---- CRC-32C ---- */

static void
test_crc(void)
{
    static const char check[] = "123456789";
    uint8_t buf[300];
    uint32_t c, st;
    int agree = 1, resid = 1;

    CHECK(crc32c(check, 9) == CRC32C_CHECK, "crc32c(\"123456789\") = 0x%08X", crc32c(check, 9));
    c = crc32c(check, 9);
    memcpy(buf, check, 9);
    wire_put32(buf + 9, c);
    st = crc32c_update(CRC32C_INIT, buf, 13);
    CHECK(st == CRC32C_RESIDUE, "residue 0x%08X", st);
    CHECK(crc32c("", 0) == 0, "crc32c of nothing is 0");
    /* Incremental equals one-shot, byte-wise equals table. */
    st = CRC32C_INIT;
    for (int i = 0; i < 9; i++) {
        st = crc32c_update_byte(st, (uint8_t)check[i]);
    }
    CHECK((st ^ CRC32C_XOROUT) == CRC32C_CHECK, "byte-at-a-time check value");
    for (int k = 0; k < 1000000; k++) {
        size_t n = rng_u32(&rng) % 48;

        for (size_t i = 0; i < n; i++) {
            buf[i] = (uint8_t)rng_u32(&rng);
        }
        if (crc32c_update(CRC32C_INIT, buf, n) != crc32c_update_bitwise(CRC32C_INIT, buf, n)) {
            agree = 0;
        }
        if (k % 1000 == 0) {
            wire_put32(buf + n, crc32c(buf, n));
            if (crc32c_update(CRC32C_INIT, buf, n + 4) != CRC32C_RESIDUE) {
                resid = 0;
            }
        }
    }
    CHECK(agree, "table and bitwise CRC agree on 10^6 random buffers");
    CHECK(resid, "residue holds on 1000 random buffers");
}

/* ---- COBS ---- */

static int
enc_eq(const uint8_t *in, size_t n, const uint8_t *want, size_t wn)
{
    uint8_t out[600];
    int m = cobs_encode(in, n, out, sizeof(out));

    return m == (int)wn && memcmp(out, want, wn) == 0;
}

/* Stream bytes through the incremental decoder; return the last non-MORE result. */
static enum cobs_rx
stream(struct cobs_dec *d, const uint8_t *b, size_t n)
{
    enum cobs_rx last = COBS_MORE;

    for (size_t i = 0; i < n; i++) {
        enum cobs_rx r = cobs_dec_byte(d, b[i]);

        if (r != COBS_MORE) {
            last = r;
        }
    }
    return last;
}

static void
test_cobs_vectors(void)
{
    /* Wikipedia's examples (without the trailing delimiter). */
    static const uint8_t a_in[] = {0x00}, a_out[] = {0x01, 0x01};
    static const uint8_t b_in[] = {0x00, 0x00}, b_out[] = {0x01, 0x01, 0x01};
    static const uint8_t c_in[] = {0x00, 0x11, 0x00}, c_out[] = {0x01, 0x02, 0x11, 0x01};
    static const uint8_t d_in[] = {0x11, 0x22, 0x00, 0x33}, d_out[] = {0x03, 0x11, 0x22, 0x02,
                                                                     0x33};
    static const uint8_t e_in[] = {0x11, 0x22, 0x33, 0x44}, e_out[] = {0x05, 0x11, 0x22, 0x33,
                                                                     0x44};
    static const uint8_t f_in[] = {0x11, 0x00, 0x00, 0x00}, f_out[] = {0x02, 0x11, 0x01, 0x01,
                                                                     0x01};
    uint8_t in[600], out[600], dec[600];
    int ok;

    CHECK(enc_eq(a_in, 1, a_out, 2), "COBS {00} -> {01 01}");
    CHECK(enc_eq(b_in, 2, b_out, 3), "COBS {00 00} -> {01 01 01}");
    CHECK(enc_eq(c_in, 3, c_out, 4), "COBS {00 11 00} -> {01 02 11 01}");
    CHECK(enc_eq(d_in, 4, d_out, 5), "COBS {11 22 00 33} -> {03 11 22 02 33}");
    CHECK(enc_eq(e_in, 4, e_out, 5), "COBS {11 22 33 44} -> {05 11 22 33 44}");
    CHECK(enc_eq(f_in, 4, f_out, 5), "COBS {11 00 00 00} -> {02 11 01 01 01}");
    CHECK(enc_eq(NULL, 0, (const uint8_t[]){0x01}, 1), "COBS {} -> {01}");
    /* 254 non-zero bytes: FF + 254 bytes, nothing more (one block). */
    for (int i = 0; i < 254; i++) {
        in[i] = (uint8_t)(i + 1);
    }
    ok = cobs_encode(in, 254, out, sizeof(out)) == 255 && out[0] == 0xFF;
    CHECK(ok, "COBS 01..FE (254 B) -> FF + 254 B");
    /* 255 non-zero bytes: FF + 254, then 02 + 1. */
    for (int i = 0; i < 255; i++) {
        in[i] = (uint8_t)(i % 255 + 1);
    }
    ok = cobs_encode(in, 255, out, sizeof(out)) == 257 && out[0] == 0xFF && out[255] == 0x02;
    CHECK(ok, "COBS 255 non-zero B -> FF..., 02 x");
    CHECK(cobs_encode(in, 255, out, 256) == -ENOSPC, "encoder refuses a too small buffer");
    /* Boundary lengths, all-zero and all-non-zero, round trip and size bound. */
    static const size_t lens[] = {0, 1, 253, 254, 255, 508, 509, 512};
    for (unsigned k = 0; k < sizeof(lens) / sizeof(lens[0]); k++) {
        for (int pattern = 0; pattern < 3; pattern++) {
            size_t n = lens[k];
            int m, d;

            for (size_t i = 0; i < n; i++) {
                in[i] = pattern == 0   ? 0
                        : pattern == 1 ? (uint8_t)(i % 255 + 1)
                                       : (uint8_t)rng_u32(&rng);
            }
            m = cobs_encode(in, n, out, sizeof(out));
            d = m > 0 ? cobs_decode(out, (size_t)m, dec, sizeof(dec)) : -1;
            CHECK(m > 0 && (size_t)m <= COBS_MAX_ENCODED(n) && memchr(out, 0, (size_t)m) == NULL &&
                      d == (int)n && memcmp(in, dec, n) == 0,
                  "COBS round trip, %zu bytes, pattern %d (enc %d, bound %zu)", n, pattern, m,
                  (size_t)COBS_MAX_ENCODED(n));
        }
    }
}

static void
test_cobs_properties(void)
{
    uint8_t in[600], out[620], dec[600];
    int bad = 0;

    for (int k = 0; k < 100000; k++) {
        size_t n = rng_u32(&rng) % 520;
        int m, d;
        unsigned density = rng_u32(&rng) % 4; /* vary the share of zeros */

        for (size_t i = 0; i < n; i++) {
            in[i] = (rng_u32(&rng) % 4 < density) ? 0 : (uint8_t)rng_u32(&rng);
        }
        m = cobs_encode(in, n, out, sizeof(out));
        size_t bound = n + (n == 0 ? 1 : (n + 253) / 254);
        d = cobs_decode(out, (size_t)m, dec, sizeof(dec));
        if (m < 0 || (size_t)m > bound || memchr(out, 0, (size_t)m) != NULL || d != (int)n ||
            memcmp(in, dec, n) != 0) {
            bad++;
        }
    }
    CHECK(bad == 0, "10^5 random inputs: decode(encode(x)) = x, no 0x00, |enc| <= n + "
                    "max(1, ceil(n/254)) (%d bad)", bad);
}

static void
test_cobs_rules(void)
{
    uint8_t buf[300], canary[8];
    struct cobs_dec d;
    enum cobs_rx r;
    uint8_t dec[16];

    /* nanocobs #43: {02 00 00} - the run of 02 is cut by a zero. */
    cobs_dec_init(&d, dec, sizeof(dec));
    r = stream(&d, (const uint8_t[]){0x02, 0x00}, 2);
    CHECK(r == COBS_BAD, "{02 00}: zero inside a run is rejected (%d)", r);
    r = cobs_dec_byte(&d, 0x00);
    CHECK(r == COBS_EMPTY, "then {00} is an empty frame (resync)");
    CHECK(cobs_decode((const uint8_t[]){0x02, 0x00, 0x00}, 3, dec, sizeof(dec)) == -EBADMSG,
          "one-shot {02 00 00} rejected");
    /* Code past the end (nanocobs #25). */
    cobs_dec_init(&d, dec, sizeof(dec));
    r = stream(&d, (const uint8_t[]){0x05, 0x11, 0x22, 0x00}, 4);
    CHECK(r == COBS_BAD, "{05 11 22} then delimiter: code past the end rejected");
    CHECK(cobs_decode((const uint8_t[]){0x05, 0x11, 0x22}, 3, dec, sizeof(dec)) == -EBADMSG,
          "one-shot code past the end rejected");
    /* A zero code byte in a one-shot block. */
    CHECK(cobs_decode((const uint8_t[]){0x00, 0x11}, 2, dec, sizeof(dec)) == -EBADMSG,
          "one-shot zero code rejected");
    CHECK(cobs_decode((const uint8_t[]){0x03, 0x11, 0x00, 0x01}, 4, dec, sizeof(dec)) ==
              -EBADMSG,
          "one-shot zero inside a run rejected");
    /* Empty frames are reported as such. */
    cobs_dec_init(&d, dec, sizeof(dec));
    CHECK(cobs_dec_byte(&d, 0) == COBS_EMPTY, "lone delimiter is an empty frame");
    /* Final FF block accepted; non-canonical trailing 01 accepted with the same bytes. */
    {
        uint8_t big[260], w[300];
        struct cobs_dec d2;
        size_t n = 0;

        w[n++] = 0xFF;
        for (int i = 0; i < 254; i++) {
            w[n++] = (uint8_t)(i + 1);
        }
        w[n++] = 0x00;
        cobs_dec_init(&d2, big, sizeof(big));
        r = stream(&d2, w, n);
        CHECK(r == COBS_FRAME && d2.len == 254 && big[253] == 254,
              "final FF block (254 B at the end of the frame) accepted");
        w[n - 1] = 0x01;
        w[n++] = 0x00;
        cobs_dec_init(&d2, big, sizeof(big));
        r = stream(&d2, w, n);
        CHECK(r == COBS_FRAME && d2.len == 254,
              "non-canonical trailing 01 after an FF block accepted, same 254 bytes (pinned)");
    }
    /* Oversize: never write past the buffer, discard until delimiter, resync afterwards. */
    memset(buf, 0xA5, sizeof(buf));
    memset(canary, 0, sizeof(canary));
    cobs_dec_init(&d, buf, 16);
    {
        int oversize = 0, frames = 0;

        for (int i = 0; i < 200; i++) {
            r = cobs_dec_byte(&d, (uint8_t)(i % 250 + 1));
            oversize += r == COBS_OVERSIZE;
            frames += r == COBS_FRAME;
        }
        CHECK(oversize == 1 && frames == 0, "200 B of garbage into 16 B: one OVERSIZE (%d)",
              oversize);
        int untouched = 1;
        for (int i = 16; i < 300; i++) {
            untouched &= buf[i] == 0xA5;
        }
        CHECK(untouched, "nothing written past the 16-byte slot");
        r = cobs_dec_byte(&d, 0);
        CHECK(r == COBS_MORE, "the delimiter ends the discarded frame silently");
        r = stream(&d, (const uint8_t[]){0x03, 0x41, 0x42, 0x00}, 4);
        CHECK(r == COBS_FRAME && d.len == 2 && buf[0] == 0x41 && buf[1] == 0x42,
              "resynchronised: the next frame decodes");
    }
    /* Frame of exactly the capacity is accepted, one more byte is oversize. */
    {
        uint8_t in[16], w[20];
        int m;

        memset(in, 0x7E, sizeof(in));
        m = cobs_encode(in, 16, w, sizeof(w));
        cobs_dec_init(&d, buf, 16);
        r = stream(&d, w, (size_t)m);
        r = cobs_dec_byte(&d, 0);
        CHECK(r == COBS_FRAME && d.len == 16, "frame of exactly the slot size accepted");
        m = cobs_encode(in, 16, w, sizeof(w));
        cobs_dec_init(&d, buf, 15);
        CHECK(stream(&d, w, (size_t)m) == COBS_OVERSIZE, "one byte more is oversize");
    }
}

/* ---- header and frame validation ---- */

static int
build(uint8_t *f, uint8_t type, uint8_t flags, const uint8_t *payload, size_t len)
{
    struct link_hdr h = {LINK_MAGIC_VER, type, flags, 7, 0x1234, 0xBEEF, 5, 0, 0};

    return wire_frame_build(f, LINK_MAX_FRAME, &h, payload, len);
}

static void
test_header(void)
{
    uint8_t f[LINK_MAX_FRAME], p[LINK_MAX_PAYLOAD], w[LINK_MAX_WIRE + 4], dec[LINK_MAX_FRAME];
    struct link_hdr h;
    int n, m;

    memset(p, 0x5A, sizeof(p));
    n = build(f, LINK_T_TRI_BATCH, 0, p, 10);
    CHECK(n == 26, "frame of a 10-byte payload is 26 bytes");
    CHECK(f[0] == 0xB1 && f[1] == 0x21 && f[3] == 7 && f[4] == 0x34 && f[5] == 0x12 &&
              f[6] == 0xEF && f[7] == 0xBE && f[8] == 5 && f[9] == 0 && f[10] == 10 && f[11] == 0,
          "header bytes little-endian at the documented offsets");
    CHECK(wire_frame_check(f, (size_t)n, &h) == 0 && h.seq == 0x1234 && h.ack == 0xBEEF &&
              h.len == 10,
          "valid frame passes and decodes");
    CHECK(wire_get32(f + 22) == crc32c(f, 22), "trailer is CRC-32C of header+payload, LE");
    CHECK(wire_frame_check(f, 15, &h) == LINK_C_RUNT, "15 bytes: runt");
    CHECK(wire_frame_check(f, (size_t)n - 1, &h) == LINK_C_LEN_ERR, "len != decoded - 16");
    f[12] ^= 0x01;
    CHECK(wire_frame_check(f, (size_t)n, &h) == LINK_C_CRC_ERR, "payload bit flip: CRC");
    f[12] ^= 0x01;
    n = build(f, LINK_T_TRI_BATCH, 0, p, 10);
    f[0] = 0xB2;
    wire_put32(f + 22, crc32c(f, 22));
    CHECK(wire_frame_check(f, (size_t)n, &h) == LINK_C_BAD_MAGIC, "magic 0xB2 (v2): bad magic");
    n = build(f, LINK_T_TRI_BATCH, 0x02, p, 10);
    CHECK(wire_frame_check(f, (size_t)n, &h) == LINK_C_BAD_FLAGS,
          "unknown incompatible flag 0x02 rejected");
    n = build(f, LINK_T_TRI_BATCH, 0x80, p, 10);
    CHECK(wire_frame_check(f, (size_t)n, &h) == 0, "unknown compatible flag 0x80 ignored");
    n = build(f, LINK_T_TRI_BATCH, LINK_F_SACK, p, 10);
    CHECK(wire_frame_check(f, (size_t)n, &h) == LINK_C_BAD_FLAGS,
          "SACK flag (not supported by v1.0) rejected as incompatible");
    n = build(f, LINK_T_TRI_BATCH, 0, p, 10);
    f[9] = 1;
    wire_put32(f + 22, crc32c(f, 22));
    CHECK(wire_frame_check(f, (size_t)n, &h) == LINK_C_BAD_FLAGS, "rsvd != 0 rejected");
    /* Largest frame: 238-byte payload, 254 decoded, 256 on the wire with the delimiter. */
    struct link_hdr hh = {LINK_MAGIC_VER, LINK_T_TRI_BATCH, 0, 1, 0, 0, 4, 0, 0};
    memset(p, 0x33, sizeof(p));
    m = wire_frame_encode(w, sizeof(w), &hh, p, LINK_MAX_PAYLOAD);
    CHECK(m == (int)LINK_MAX_WIRE && w[m - 1] == 0, "238-byte payload: %d wire bytes (256)", m);
    CHECK(cobs_decode(w, (size_t)m - 1, dec, sizeof(dec)) == (int)LINK_MAX_FRAME,
          "decodes to 254 bytes");
    CHECK(wire_frame_encode(w, sizeof(w), &hh, p, LINK_MAX_PAYLOAD + 1) == -EMSGSIZE,
          "239-byte payload refused");
    CHECK(wire_seq_diff(2, 65534) == 4 && wire_seq_diff(65534, 2) == -4,
          "serial-number arithmetic across the wrap");
}

/* ---- payload codecs ---- */

static void
test_msgs(void)
{
    uint8_t p[LINK_MAX_PAYLOAD];
    int n;

    /* TRI_BATCH, both formats, five lit or six RGB records fit one frame. */
    {
        struct msg_tri_batch b = {0x1234, 0x10064, MSG_TRI_BATCH_MAX_LIT, MSG_TRI_FMT_LIT, NULL}, g;
        struct msg_tri t = {0}, u;
        size_t len = MSG_TRI_BATCH_HDR;

        CHECK(MSG_TRI_BATCH_MAX_LIT == 5 && MSG_TRI_BATCH_MAX_RGB == 6,
              "5 lit or 6 RGB records per frame");
        msg_tri_batch_hdr_put(p, sizeof(p), &b);
        for (int i = 0; i < 5; i++) {
            t.format = MSG_TRI_FMT_LIT;
            for (int k = 0; k < 3; k++) {
                t.v[k].x = (int16_t)(-100 * i + k);
                t.v[k].y = (int16_t)(7 * k - 32768);
                t.v[k].z = 0xFEDCBA98u - (uint32_t)k;
                t.v[k].n[0] = -16384;
                t.v[k].n[1] = (int16_t)(k * 1000);
                t.v[k].n[2] = 16384;
            }
            t.material = (uint16_t)i;
            len += (size_t)msg_tri_put(p + len, sizeof(p) - len, &t);
        }
        CHECK(len == 224 && msg_tri_batch_get(p, len, &g) == 0 && g.count == 5 &&
                  g.frame_id == 0x34 && g.first_index == 0x0064,
              "lit batch of 5: 224 bytes, decodes (low 8 bits of the id, 16 of the index)");
        msg_tri_get(&g, 4, &u);
        CHECK(u.v[2].x == -398 && u.v[1].y == -32761 && u.v[2].z == 0xFEDCBA96u &&
                  u.v[2].n[1] == 2000 && u.v[0].n[0] == -16384 && u.material == 4,
              "lit record fields round trip");
        CHECK(msg_tri_batch_get(p, len - 1, &g) == -EBADMSG, "count x 44 != len - 4 rejected");
        p[3] = 0x75;
        CHECK(msg_tri_batch_get(p, len, &g) == -EBADMSG, "unknown record format rejected");
        p[3] = (uint8_t)(6 | (MSG_TRI_FMT_RGB << 4));
        t.format = MSG_TRI_FMT_RGB;
        t.v[1].rgb[0] = 255;
        t.v[1].rgb[2] = 17;
        len = MSG_TRI_BATCH_HDR;
        for (int i = 0; i < 6; i++) {
            len += (size_t)msg_tri_put(p + len, sizeof(p) - len, &t);
        }
        CHECK(len == 220 && msg_tri_batch_get(p, len, &g) == 0 && g.format == MSG_TRI_FMT_RGB,
              "RGB batch of 6: 220 bytes, decodes");
        msg_tri_get(&g, 5, &u);
        CHECK(u.v[1].rgb[0] == 255 && u.v[1].rgb[2] == 17 && u.v[2].z == 0xFEDCBA96u,
              "RGB record fields round trip");
        p[3] = MSG_TRI_FMT_RGB << 4;
        CHECK(msg_tri_batch_get(p, MSG_TRI_BATCH_HDR, &g) == -EBADMSG, "empty batch rejected");
        b.count = 16;
        CHECK(msg_tri_batch_hdr_put(p, sizeof(p), &b) == -EINVAL, "count > 15 refused");
    }
    /* SET_STATE TLVs. */
    {
        struct msg_state_item it = {0}, o;
        size_t len = 0, off = 0;
        int r, count = 0;

        it.type = MSG_ST_LIGHT;
        it.u.light.index = 0;
        it.u.light.dir[2] = -16384;
        msg_state_append(p, sizeof(p), &len, &it);
        it.type = MSG_ST_MATERIAL;
        it.u.material.index = 3;
        it.u.material.ks = 32768;
        it.u.material.shininess = 1000;
        msg_state_append(p, sizeof(p), &len, &it);
        p[len++] = 99; /* unknown TLV: skipped */
        p[len++] = 1;
        p[len++] = 0;
        while ((r = msg_state_next(p, len, &off, &o)) > 0) {
            count++;
            if (o.type == MSG_ST_MATERIAL) {
                CHECK(o.u.material.index == 3 && o.u.material.ks == 32768 &&
                          o.u.material.shininess == 1000,
                      "material TLV round trip");
            }
        }
        CHECK(r == 0 && count == 3, "three TLVs iterated, unknown one returned for skipping");
        p[len - 2] = 5; /* unknown TLV now overruns the payload */
        off = 0;
        while ((r = msg_state_next(p, len, &off, &o)) > 0) {
        }
        CHECK(r == -EBADMSG, "TLV overrunning its container rejected");
        p[1] = 6; /* light TLV with the wrong length */
        off = 0;
        CHECK(msg_state_next(p, len, &off, &o) == -EBADMSG, "known TLV with wrong length rejected");
    }
    /* HELLO_ACK capabilities. */
    {
        struct msg_hello_ack a = {0}, b;

        a.nonce = 0xABCD;
        a.major = 1;
        a.session = 9;
        a.boot_id = 0xDEADBEEF;
        strcpy(a.fw_id, "v0.1-abcdef012345678"); /* longer than 16: truncated */
        a.fb_w = 320;
        a.fb_h = 240;
        a.fb_bpp = 4;
        a.features = MSG_FEAT_READBACK | MSG_FEAT_TRI_RGB;
        a.rast_id = 0x52415354;
        n = msg_hello_ack_put(p, sizeof(p), &a);
        CHECK(n > 0 && msg_hello_ack_get(p, (size_t)n, &b) == 0 && b.nonce == 0xABCD &&
                  b.session == 9 && b.boot_id == 0xDEADBEEF && b.fb_w == 320 && b.fb_h == 240 &&
                  b.fb_bpp == 4 && b.features == a.features && b.rast_id == 0x52415354 &&
                  strlen(b.fw_id) == 16,
              "HELLO_ACK capabilities round trip (%d bytes)", n);
        CHECK(msg_hello_ack_get(p, (size_t)n - 1, &b) == -EBADMSG, "truncated TLV rejected");
        CHECK(msg_hello_ack_get(p, 9, &b) == -EBADMSG, "HELLO_ACK shorter than 10 rejected");
    }
    /* FRAME_RESULT, END_FRAME, READBACK. */
    {
        struct msg_frame_result r, s;
        struct msg_readback_data d;

        memset(&s, 0xEE, sizeof(s));
        r = (struct msg_frame_result){7, MSG_FR_MISMATCH, 3, 10, 9, 0x11223344, 0x55667788,
                                      0x123456789ull, 42, 0xFFFFFFFFFull, 1000, 320, 240, 2};

        n = msg_frame_result_put(p, sizeof(p), &r);
        CHECK(n == (int)MSG_FRAME_RESULT_SIZE && msg_frame_result_get(p, (size_t)n, &s) == 0 &&
                  s.frame_id == 7 && s.status == MSG_FR_MISMATCH && s.rast_status == 3 &&
                  s.tri_count == 10 && s.tris_drawn == 9 && s.stream_crc == 0x11223344 &&
                  s.fb_crc == 0x55667788 && s.cpu_instr == 0x123456789ull &&
                  s.link_instr == 42 && s.rast_cycles == 0xFFFFFFFFFull &&
                  s.rast_pixels == 1000 && s.fb_w == 320 && s.fb_h == 240 && s.rejected == 2,
              "FRAME_RESULT round trip (%d bytes)", n);
        CHECK(msg_frame_result_get(p, (size_t)n - 1, &s) == -EBADMSG, "short FRAME_RESULT");
        CHECK(msg_readback_data_put(p, sizeof(p), 0, p, MSG_READBACK_CHUNK + 1) == -EMSGSIZE,
              "READBACK_DATA larger than a frame refused");
        n = msg_readback_data_put(p, sizeof(p), 1000, (const uint8_t *)"abc", 3);
        CHECK(n == 7 && msg_readback_data_get(p, 7, &d) == 0 && d.offset == 1000 && d.n == 3 &&
                  memcmp(d.data, "abc", 3) == 0,
              "READBACK_DATA round trip");
        CHECK(msg_end_frame_get(p, 11, &(struct msg_end_frame){0}) == -EBADMSG,
              "END_FRAME of 11 bytes rejected");
    }
}

/* Encoder i of the table below into (p, cap) with a fixed sample input; *err is the error it
 * must give for a buffer too small. Returns the encoder's result, or INT_MIN past the end. */
static int
encode_nth(int i, uint8_t *p, size_t cap, int *err)
{
    static const uint8_t data[10] = {1, 0, 2, 0, 0, 3, 4, 5, 0, 6};
    struct msg_hello_ack ha = {0};
    struct msg_state_item st = {0};
    struct msg_tri t = {0};
    struct link_hdr h = {LINK_MAGIC_VER, LINK_T_SET_STATE, 0, 1, 2, 3, 4, 0, 0};
    size_t len = 0;

    *err = -EMSGSIZE;
    ha.major = LINK_PROTO_MAJOR;
    strcpy(ha.fw_id, "fw-id");
    st.type = MSG_ST_MATERIAL;
    switch (i) {
    case 0:
        return msg_announce_put(p, cap, &(struct msg_announce){1, 1, 0x51, 7});
    case 1:
        return msg_hello_put(p, cap, &(struct msg_hello){9, 1, 1, 16});
    case 2:
        return msg_hello_ack_put(p, cap, &ha);
    case 3:
        return msg_ping_put(p, cap, &(struct msg_ping){1, 2, 3, 4});
    case 4:
        return msg_ack_put(p, cap, &(struct msg_ack){1, 0x5, 2});
    case 5:
        return msg_error_put(p, cap, &(struct msg_error){LINK_E_BAD_SESSION, 0x21, 5, 6});
    case 6:
        return msg_begin_frame_put(p, cap, &(struct msg_begin_frame){7, 1});
    case 7:
        return msg_end_frame_put(p, cap, &(struct msg_end_frame){7, 1, 2});
    case 8:
        return msg_frame_result_put(p, cap, &(struct msg_frame_result){7, 0, 0, 0, 0, 0, 0, 0,
                                                                       0, 0, 0, 0, 0, 0});
    case 9:
        return msg_readback_req_put(p, cap, &(struct msg_readback_req){7, 0, 16});
    case 10:
        return msg_readback_data_put(p, cap, 16, data, sizeof(data));
    case 11:
        return msg_state_append(p, cap, &len, &st);
    case 12:
        return msg_status_append(p, cap, &len, 3, 0x12345678u);
    case 13:
        return msg_tri_batch_hdr_put(p, cap, &(struct msg_tri_batch){7, 0, 1, MSG_TRI_FMT_LIT,
                                                                     NULL});
    case 14:
    case 15:
        *err = -EINVAL;
        t.format = i == 14 ? MSG_TRI_FMT_LIT : MSG_TRI_FMT_RGB;
        return msg_tri_put(p, cap, &t);
    case 16:
        return wire_frame_build(p, cap, &h, data, sizeof(data));
    case 17:
        *err = -ENOSPC;
        return wire_frame_encode(p, cap, &h, data, sizeof(data));
    case 18:
        *err = -ENOSPC;
        return cobs_encode(data, sizeof(data), p, cap);
    default:
        return INT_MIN;
    }
}

/* Every encoder, given any buffer shorter than its output, fails with its error and writes
 * nothing at or past the end of the buffer (a canary fills the rest). */
static void
test_short_buffers(void)
{
    uint8_t p[LINK_MAX_WIRE + 8];
    int i, n, err, r, bad = 0, encoders = 0;

    for (i = 0; (n = encode_nth(i, p, sizeof(p), &err)) != INT_MIN; i++) {
        encoders++;
        if (n <= 0) {
            printf("     encoder %d fails with a full buffer (%d)\n", i, n);
            bad++;
            continue;
        }
        for (size_t cap = 0; cap < (size_t)n; cap++) {
            memset(p, 0xA5, sizeof(p));
            r = encode_nth(i, p, cap, &err);
            for (size_t k = cap; k < sizeof(p) && r == err; k++) {
                r = p[k] == 0xA5 ? r : INT_MIN;
            }
            if (r != err) {
                printf("     encoder %d, cap %zu of %d: %d (want %d, canary kept)\n", i, cap,
                       n, r, err);
                bad++;
                break;
            }
        }
    }
    CHECK(bad == 0 && encoders == 19,
          "%d encoders: every buffer shorter than the output refused with the encoder's error, "
          "nothing written past it (%d failures)", encoders, bad);
    /* Inputs no encoder may emit. */
    {
        struct msg_state_item st = {0};
        struct msg_tri t = {0};
        size_t len = 0;

        st.type = 0x77;
        t.format = 9;
        CHECK(msg_state_append(p, sizeof(p), &len, &st) == -EINVAL && len == 0 &&
                  msg_tri_put(p, sizeof(p), &t) == -EINVAL,
              "unknown SET_STATE item type and unknown record format refused");
    }
}

int
main(void)
{
    rng_init(&rng, "test_link_framing", 0x243F6A8885A308D3ull);
    test_crc();
    test_cobs_vectors();
    test_cobs_properties();
    test_cobs_rules();
    test_header();
    test_msgs();
    test_short_buffers();
    return check_done();
}
