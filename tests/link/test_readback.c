/*
 * tests/link/test_readback.c - READBACK_RLE end to end without a wire: the device's command
 * handler (firmware/app, rendering with firmware/app/frame.c on the rasterizer model) and a
 * host endpoint (firmware/link) joined in memory, the host's answers applied by
 * host-tools/tristream/rlerx.c. Every readback must equal the device's framebuffer byte for
 * byte and its CRC-32C:
 *   - a cleared frame: the rectangle its triangles touched (smaller than the framebuffer) and
 *     the fill; the CRC asked for (BEGIN_FRAME without NO_FB_CRC) equals the readback's, and
 *     without it FRAME_RESULT carries 0;
 *   - a frame drawn over it without a clear: relative to the base the host holds, and the
 *     whole framebuffer when the host names no base or a wrong one;
 *   - the host re-handshaking in the middle of a readback (a new session: the device stops,
 *     the host asks again), the device rebooting in the middle (ERROR(NO_SUCH_FRAME), the host
 *     renders again), 10 % of the frames lost both ways;
 *   - bad requests (short, a frame not held) refused with their codes, and bad answers
 *     (rectangle past the framebuffer, another frame, an unknown base, data before the region,
 *     a gap, a code past the rectangle, a wrong END) refused by rlerx with a message.
 */
#include <stdio.h>
#include <string.h>

#include "firmware/app/app.h"
#include "firmware/app/frame.h"
#include "firmware/link/crc32c.h"
#include "host-tools/tristream/rlerx.h"
#include "tests/target/check.h"
#include "tests/target/rng.h"

#define FB_W 64
#define FB_H 48
#define STEPS 20000 /* turns of the loop any exchange may take: bounds every wait */

static struct app dev;
static struct link host;
static uint32_t now_us = 1000;
static struct rng g;
static unsigned drop_pct; /* frames lost in each direction, percent */
static _Alignas(4) uint8_t copy[FB_W * FB_H * 4];
static struct msg_frame_result result;
static int have_result;
static uint16_t last_error;

static void
dev_boot(uint32_t boot_id)
{
    struct app_config c = {0};

    c.boot_id = boot_id;
    c.byte_time_ns = 1085; /* 9.2 Mbaud: the timers are short, the test quick */
    c.rx_slots = 16;
    c.board = 1;
    app_init(&dev, &c, now_us);
}

/* One turn: host frames to the device and back, each lost with drop_pct %. */
static void
turn(void)
{
    uint8_t w[LINK_MAX_WIRE + 4];
    int n;

    while ((n = link_tx(&host, now_us, w, sizeof(w))) > 0) {
        if (rng_below(&g, 100) >= drop_pct) {
            app_rx(&dev, w, (size_t)n, now_us);
        }
    }
    while ((n = app_tx(&dev, now_us, w, sizeof(w))) > 0) {
        if (rng_below(&g, 100) >= drop_pct) {
            link_rx(&host, w, (size_t)n, now_us);
        }
    }
    if (link_events(&host) & LINK_EV_ERROR) {
        last_error = link_last_error(&host)->code;
    }
    now_us += 300;
}

static int
handshake(void)
{
    link_connect(&host, now_us);
    for (int i = 0; i < STEPS; i++) {
        turn();
        if (link_get_state(&host) == LINK_S_UP) {
            return 1;
        }
    }
    return 0;
}

static int
send(uint8_t type, const uint8_t *p, size_t len)
{
    for (int i = 0; i < STEPS; i++) {
        if (link_send(&host, type, p, len) == 0) {
            return 1;
        }
        turn();
    }
    return 0;
}

/* Triangles of the test frame: k of them, a fan in the framebuffer's middle part. */
static int
frame(uint32_t id, uint8_t flags, int k)
{
    uint8_t p[LINK_MAX_PAYLOAD];
    struct msg_state_item st[2];
    size_t len = 0;
    uint32_t crc = CRC32C_INIT;
    struct link_msg m;

    memset(st, 0, sizeof(st));
    st[0].type = MSG_ST_VIEWPORT;
    st[0].u.viewport.w = FB_W;
    st[0].u.viewport.h = FB_H;
    st[1].type = MSG_ST_CLEAR;
    st[1].u.clear.rgb[0] = 10;
    st[1].u.clear.rgb[2] = 40;
    st[1].u.clear.depth = 0xFFFFFF00u;
    for (int i = 0; i < 2; i++) {
        (void)msg_state_append(p, sizeof(p), &len, &st[i]);
    }
    if (!send(LINK_T_SET_STATE, p, len)) {
        return 0;
    }
    struct msg_begin_frame b = {id, flags};
    if (!send(LINK_T_BEGIN_FRAME, p, (size_t)msg_begin_frame_put(p, sizeof(p), &b))) {
        return 0;
    }
    for (int i = 0; i < k; i++) {
        struct msg_tri t;
        struct msg_tri_batch hb = {id, (uint32_t)i, 1, MSG_TRI_FMT_RGB, NULL};
        int h = msg_tri_batch_hdr_put(p, sizeof(p), &hb);

        memset(&t, 0, sizeof(t));
        t.format = MSG_TRI_FMT_RGB;
        for (int v = 0; v < 3; v++) {
            /* a vertical right edge 9/16 px past the centres of its column: the region must
             * hold that column (frame.c grow_region) */
            t.v[v].x = (int16_t)(16 * (12 + 4 * i + 20 * (v >= 1)) + 9);
            t.v[v].y = (int16_t)(16 * (10 + 3 * i + 22 * (v == 2)) + 9);
            t.v[v].z = 0x20000000u * (uint32_t)(v + 1);
            t.v[v].rgb[v] = (uint8_t)(250 - 30 * i);
            t.v[v].rgb[(v + 1) % 3] = (uint8_t)(40 * i);
        }
        h += msg_tri_put(p + h, sizeof(p) - (size_t)h, &t);
        crc = crc32c_update(crc, p + MSG_TRI_BATCH_HDR, (size_t)h - MSG_TRI_BATCH_HDR);
        if (!send(LINK_T_TRI_BATCH, p, (size_t)h)) {
            return 0;
        }
    }
    struct msg_end_frame e = {id, (uint32_t)k, crc ^ CRC32C_XOROUT};
    if (!send(LINK_T_END_FRAME, p, (size_t)msg_end_frame_put(p, sizeof(p), &e))) {
        return 0;
    }
    have_result = 0;
    for (int i = 0; i < STEPS && !have_result; i++) {
        turn();
        while (link_recv(&host, &m) > 0) {
            if (m.type == LINK_T_FRAME_RESULT && msg_frame_result_get(m.payload, m.len, &result) == 0 &&
                result.frame_id == id) {
                have_result = 1;
            }
            link_recv_done(&host);
        }
    }
    return have_result && result.status == MSG_FR_OK;
}

/* Reads frame id back into copy (holding base's picture when base != 0). interrupt(k) is
 * called after the k-th answer message; it returns 1 to abandon this request (the caller
 * then asks again). Returns 1 done, 0 abandoned or timed out, -1 refused (x->err). */
static int
readback(struct rle_rx *x, uint32_t id, uint32_t base, int (*interrupt)(int))
{
    uint8_t p[LINK_MAX_PAYLOAD];
    struct msg_rle_req q = {id, base};
    struct link_msg m;
    int msgs = 0, rc = 0;

    rle_rx_start(x, copy, FB_W, FB_H, id, base);
    last_error = 0;
    if (!send(LINK_T_READBACK_RLE_REQ, p, (size_t)msg_rle_req_put(p, sizeof(p), &q))) {
        return 0;
    }
    for (int i = 0; i < STEPS && rc == 0 && last_error == 0; i++) {
        turn();
        while (rc == 0 && link_recv(&host, &m) > 0) {
            int r = rle_rx_msg(x, &m);

            link_recv_done(&host);
            if (r == 1 || r < 0) {
                rc = r;
            } else if (r == 0 && interrupt != NULL && interrupt(++msgs)) {
                return 0;
            }
        }
    }
    return rc;
}

static int
equals_device(void)
{
    size_t len;
    const uint8_t *fb = frame_fb(&len);

    return len == sizeof(copy) && memcmp(fb, copy, len) == 0;
}

static int
host_restart(int k)
{
    if (k == 2) { /* REGION and one DATA in: the host starts a new session */
        (void)handshake();
        return 1;
    }
    return 0;
}

static int
dev_reboot(int k)
{
    if (k == 2) {
        dev_boot(0x2222u);
        return 1;
    }
    return 0;
}

static void
test_clean(void)
{
    struct rle_rx x;
    int rc;

    CHECK(handshake(), "handshake with the device");
    if (!CHECK(frame(100, MSG_BEGIN_CLEAR_COLOR | MSG_BEGIN_CLEAR_DEPTH, 3),
               "frame 100 (cleared, CRC asked): FRAME_RESULT(ok)")) {
        return;
    }
    rc = readback(&x, 100, 0, NULL);
    CHECK(rc == 1 && equals_device() && crc32c(copy, sizeof(copy)) == result.fb_crc,
          "its readback equals the framebuffer and FRAME_RESULT's CRC %08lx (%s)",
          (unsigned long)result.fb_crc, rc < 0 ? x.err : "ok");
    CHECK(x.reg.base_id == 0 && x.reg.w > 0 && x.reg.w < FB_W && x.reg.h < FB_H &&
              rle_rx_bytes(&x) < sizeof(copy) / 4,
          "it is the drawn rectangle (%ux%u at %u,%u of %dx%d) and the fill: %zu bytes of %zu",
          x.reg.w, x.reg.h, x.reg.x0, x.reg.y0, FB_W, FB_H, rle_rx_bytes(&x), sizeof(copy));
    CHECK(frame(101, MSG_BEGIN_CLEAR_COLOR | MSG_BEGIN_CLEAR_DEPTH | MSG_BEGIN_NO_FB_CRC, 3) &&
              result.fb_crc == 0 && readback(&x, 101, 0, NULL) == 1 && equals_device(),
          "frame 101 with NO_FB_CRC: fb_crc 0, the readback still equals the framebuffer");
}

static void
test_base(void)
{
    static uint8_t held[sizeof(copy)];
    struct rle_rx x;
    int rc;

    memcpy(held, copy, sizeof(copy)); /* frame 101's picture */
    if (!CHECK(frame(102, MSG_BEGIN_CLEAR_DEPTH, 5), "frame 102 drawn over 101 without a colour "
               "clear: FRAME_RESULT(ok)")) {
        return;
    }
    rc = readback(&x, 102, 101, NULL);
    CHECK(rc == 1 && x.reg.base_id == 101 && x.reg.w < FB_W && equals_device() &&
              crc32c(copy, sizeof(copy)) == result.fb_crc,
          "relative to base 101 the host holds: a %ux%u rectangle applied on it equals the "
          "framebuffer (%s)", x.reg.w, x.reg.h, rc < 0 ? x.err : "ok");
    memcpy(copy, held, sizeof(copy));
    memset(copy, 0x5A, sizeof(copy)); /* a host holding nothing */
    rc = readback(&x, 102, 0, NULL);
    CHECK(rc == 1 && x.reg.base_id == 0 && x.reg.w == FB_W && x.reg.h == FB_H && equals_device(),
          "with no base: the whole %ux%u framebuffer, equal", x.reg.w, x.reg.h);
    memset(copy, 0x5A, sizeof(copy));
    rc = readback(&x, 102, 77, NULL);
    CHECK(rc == 1 && x.reg.base_id == 0 && x.reg.w == FB_W && equals_device(),
          "with a base it was not drawn on (77): the whole framebuffer, equal");
}

static void
test_resets(void)
{
    struct rle_rx x;
    int rc;

    CHECK(frame(103, MSG_BEGIN_CLEAR_COLOR | MSG_BEGIN_CLEAR_DEPTH, 4), "frame 103 rendered");
    memset(copy, 0x5A, sizeof(copy));
    CHECK(readback(&x, 103, 0, host_restart) == 0 && x.have_region && !x.done,
          "the host starts a new session two messages into the readback");
    rc = readback(&x, 103, 0, NULL);
    CHECK(rc == 1 && equals_device(), "asked again in the new session: equal (%s)",
          rc < 0 ? x.err : "ok");
    memset(copy, 0x5A, sizeof(copy));
    CHECK(readback(&x, 103, 0, dev_reboot) == 0, "the device reboots two messages in");
    CHECK(handshake(), "the host shakes hands with the rebooted device");
    rc = readback(&x, 103, 0, NULL);
    CHECK(rc == 0 && last_error == LINK_E_NO_SUCH_FRAME, "asked again: ERROR(NO_SUCH_FRAME) "
          "(%u), it holds no frame", last_error);
    rc = frame(104, MSG_BEGIN_CLEAR_COLOR | MSG_BEGIN_CLEAR_DEPTH, 4) ? readback(&x, 104, 0, NULL)
                                                                     : 0;
    CHECK(rc == 1 && equals_device() && crc32c(copy, sizeof(copy)) == result.fb_crc,
          "rendered again (104): the readback equals the framebuffer and its CRC");
    drop_pct = 10;
    rc = frame(105, MSG_BEGIN_CLEAR_COLOR | MSG_BEGIN_CLEAR_DEPTH, 6) ? readback(&x, 105, 0, NULL)
                                                                     : 0;
    CHECK(rc == 1 && equals_device() && crc32c(copy, sizeof(copy)) == result.fb_crc,
          "10 %% of the frames lost both ways: frame 105 and its readback still equal (%s)",
          rc < 0 ? x.err : "ok");
    drop_pct = 0;
}

static void
test_bad_requests(void)
{
    uint8_t p[4] = {1, 2, 3, 4};
    struct rle_rx x;

    last_error = 0;
    send(LINK_T_READBACK_RLE_REQ, p, sizeof(p));
    for (int i = 0; i < 200 && last_error == 0; i++) {
        turn();
    }
    CHECK(last_error == LINK_E_BAD_PAYLOAD, "a 4-byte READBACK_RLE_REQ: ERROR(BAD_PAYLOAD) (%u)",
          last_error);
    CHECK(readback(&x, 999, 0, NULL) == 0 && last_error == LINK_E_NO_SUCH_FRAME &&
              link_last_error(&host)->detail == 105,
          "a request for frame 999: ERROR(NO_SUCH_FRAME, detail = 105, the frame it holds)");
}

/* One crafted message of type t to a fresh rle_rx (after a region when region != NULL). */
static int
feed(struct rle_rx *x, const struct msg_rle_region *region, uint8_t t, const uint8_t *p,
     size_t n)
{
    uint8_t q[LINK_MAX_PAYLOAD];
    struct link_msg m = {LINK_T_READBACK_REGION, 0, 0, q};

    rle_rx_start(x, copy, FB_W, FB_H, 7, 5);
    if (region != NULL) {
        m.len = (uint16_t)msg_rle_region_put(q, sizeof(q), region);
        if (rle_rx_msg(x, &m) != 0) {
            return -2;
        }
    }
    m.type = t;
    m.payload = p;
    m.len = (uint16_t)n;
    return rle_rx_msg(x, &m);
}

static void
test_bad_answers(void)
{
    struct msg_rle_region ok = {7, 0, 0, 10, 10, 4, 2, FB_W, FB_H}, r;
    uint8_t p[LINK_MAX_PAYLOAD];
    struct rle_rx x;
    struct msg_rle_end e = {7, 0, 0};
    int n;

    for (int i = 0; i < 4; i++) {
        static const char *what[4] = {"a rectangle past the framebuffer's edge",
                                      "a region of another frame",
                                      "a region relative to a frame the host does not hold",
                                      "a region of another framebuffer size"};

        r = ok;
        r.x0 = i == 0 ? 62 : r.x0;
        r.frame_id = i == 1 ? 8 : r.frame_id;
        r.base_id = i == 2 ? 6 : r.base_id;
        r.fb_w = i == 3 ? FB_W + 1 : r.fb_w;
        n = msg_rle_region_put(p, sizeof(p), &r);
        CHECK(feed(&x, NULL, LINK_T_READBACK_REGION, p, (size_t)n) < 0 && x.err[0],
              "%s: refused (%s)", what[i], x.err);
    }
    CHECK(feed(&x, NULL, LINK_T_READBACK_REGION, p, 10) < 0 && x.err[0],
          "a 10-byte region: refused (%s)", x.err);
    n = msg_rle_data_put(p, sizeof(p), 0, 1);
    p[MSG_RLE_HDR] = 0xC0 | 3;
    CHECK(feed(&x, NULL, LINK_T_READBACK_RLE_DATA, p, (size_t)n) < 0 && x.err[0],
          "code before its region: refused (%s)", x.err);
    n = msg_rle_data_put(p, sizeof(p), 5, 1);
    CHECK(feed(&x, &ok, LINK_T_READBACK_RLE_DATA, p, (size_t)n) < 0 && x.err[0],
          "code at offset 5 when none was received: refused (%s)", x.err);
    n = msg_rle_data_put(p, sizeof(p), 0, 1);
    p[MSG_RLE_HDR] = 0xC0 | 8; /* a run of 9 in a 4x2 rectangle */
    CHECK(feed(&x, &ok, LINK_T_READBACK_RLE_DATA, p, (size_t)n) < 0 && x.err[0],
          "a run past the rectangle: refused (%s)", x.err);
    n = msg_rle_end_put(p, sizeof(p), &e);
    CHECK(feed(&x, &ok, LINK_T_READBACK_RLE_END, p, (size_t)n) < 0 && x.err[0],
          "an END before the rectangle's last pixel: refused (%s)", x.err);
    e.code_len = 3;
    n = msg_rle_end_put(p, sizeof(p), &e);
    CHECK(feed(&x, &ok, LINK_T_READBACK_RLE_END, p, (size_t)n) < 0 && x.err[0],
          "an END claiming 3 code bytes when none came: refused (%s)", x.err);
    {
        uint8_t d[LINK_MAX_PAYLOAD];
        struct link_msg m = {LINK_T_READBACK_RLE_DATA, 0, 0, d};

        m.len = (uint16_t)msg_rle_data_put(d, sizeof(d), 0, 1);
        d[MSG_RLE_HDR] = 0xC0 | 7; /* the 8 pixels: a complete code */
        feed(&x, &ok, LINK_T_READBACK_RLE_DATA, d, m.len);
        e.code_len = 1;
        e.code_crc = crc32c(d + MSG_RLE_HDR, 1) ^ 1u;
        n = msg_rle_end_put(p, sizeof(p), &e);
        m.type = LINK_T_READBACK_RLE_END;
        m.payload = p;
        m.len = (uint16_t)n;
        CHECK(rle_rx_msg(&x, &m) < 0 && x.err[0], "an END whose CRC disagrees: refused (%s)",
              x.err);
    }
}

int
main(void)
{
    uint32_t id, version;

    rng_init(&g, "test_readback", 40);
    if (!CHECK(frame_init(&id, &version) == 0, "the rasterizer model probes")) {
        return check_done();
    }
    dev_boot(0x1111u);
    {
        struct link_config c = {0};

        c.role = LINK_ROLE_HOST;
        c.rx_slots = 16;
        c.byte_time_ns = 1085;
        c.nonce_seed = 7;
        link_init(&host, &c, now_us);
    }
    test_clean();
    test_base();
    test_resets();
    test_bad_requests();
    test_bad_answers();
    return check_done();
}
