/*
 * tests/fuzz/mkseeds.c - writes the seed inputs of the link harnesses (tests/fuzz/corpus/
 * {link_rx,dev_cmds,host_replies}/seed-*) with the real encoders of firmware/link, so the
 * committed seeds are valid protocol traffic that the fuzzer then mutates; and the seeds of the
 * rasterizer model harness (model_ring) with command words written by the real triangle setup
 * and ring driver (firmware/setup, hal/rast), never kicked: the ring is only captured. Run by hand after a
 * wire format change: `make O=... fuzz-seeds` (the output is checked in; it is small).
 *
 * Usage: fuzz_mkseeds OUTDIR   (creates OUTDIR/<harness>/seed-<name>)
 */
#include <errno.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include "firmware/link/link.h"
#include "firmware/link/msg.h"
#include "firmware/link/wire.h"
#include "firmware/setup/setup.h"
#include "hal/rast.h"
#include "hal/rast_cmd.h"
#include "model/rast_model.h"

struct buf {
    uint8_t b[8192];
    size_t n;
};

static const char *outdir;

static void
put(struct buf *o, const void *p, size_t n)
{
    if (o->n + n > sizeof(o->b)) {
        fprintf(stderr, "mkseeds: seed too large\n");
        exit(1);
    }
    memcpy(o->b + o->n, p, n);
    o->n += n;
}

static void
put8(struct buf *o, uint8_t v)
{
    put(o, &v, 1);
}

static void
save(const char *harness, const char *name, const struct buf *o)
{
    char path[512];
    FILE *f;

    snprintf(path, sizeof(path), "%s/%s", outdir, harness);
    mkdir(path, 0777);
    snprintf(path, sizeof(path), "%s/%s/seed-%s", outdir, harness, name);
    f = fopen(path, "wb");
    if (f == NULL || fwrite(o->b, 1, o->n, f) != o->n || fclose(f) != 0) {
        fprintf(stderr, "mkseeds: %s: %s\n", path, strerror(errno));
        exit(1);
    }
}

/* ---- payloads ---- */

static size_t
state_payload(uint8_t *p)
{
    size_t len = 0;
    struct msg_state_item it;

    memset(&it, 0, sizeof(it));
    it.type = MSG_ST_LIGHT;
    it.u.light = (struct msg_light){0, {-6000, -6000, -12000}};
    msg_state_append(p, LINK_MAX_PAYLOAD, &len, &it);
    it.type = MSG_ST_MATERIAL;
    it.u.material = (struct msg_material){1, {200, 150, 90}, 3277, 22938, 16384, 32};
    msg_state_append(p, LINK_MAX_PAYLOAD, &len, &it);
    it.type = MSG_ST_VIEWPORT;
    it.u.viewport.w = 64;
    it.u.viewport.h = 48;
    msg_state_append(p, LINK_MAX_PAYLOAD, &len, &it);
    it.type = MSG_ST_SHADING;
    it.u.shading.method = MSG_SHADE_PHONG;
    it.u.shading.brdf = MSG_BRDF_TABLE;
    msg_state_append(p, LINK_MAX_PAYLOAD, &len, &it);
    it.type = MSG_ST_CLEAR;
    memset(&it.u, 0, sizeof(it.u));
    it.u.clear.depth = 0xFFFFFFFFu;
    msg_state_append(p, LINK_MAX_PAYLOAD, &len, &it);
    return len;
}

static size_t
batch_payload(uint8_t *p, uint8_t format, unsigned count)
{
    struct msg_tri_batch b = {7, 0, (uint8_t)count, format, NULL};
    size_t len = (size_t)msg_tri_batch_hdr_put(p, LINK_MAX_PAYLOAD, &b);

    for (unsigned i = 0; i < count; i++) {
        struct msg_tri t;

        memset(&t, 0, sizeof(t));
        t.format = format;
        for (int k = 0; k < 3; k++) {
            t.v[k].x = (int16_t)(16 * (4 + 20 * k + (int)i));
            t.v[k].y = (int16_t)(16 * (4 + 30 * (k == 2)));
            t.v[k].z = 0x40000000u;
            t.v[k].n[2] = -16384;
            t.v[k].rgb[0] = (uint8_t)(80 * k);
        }
        len += (size_t)msg_tri_put(p + len, LINK_MAX_PAYLOAD - len, &t);
    }
    return len;
}

static size_t
hello_ack_payload(uint8_t *p)
{
    struct msg_hello_ack a;

    memset(&a, 0, sizeof(a));
    a.nonce = 0; /* the script patches in the host's nonce */
    a.major = LINK_PROTO_MAJOR;
    a.session = 9;
    a.boot_id = 0xB007;
    a.board_vendor = 0x1209;
    a.board_id = 1;
    strcpy(a.fw_id, "v1.0-seed");
    a.max_frame = LINK_MAX_FRAME;
    a.rx_slots = 8;
    a.features = MSG_FEAT_READBACK | MSG_FEAT_STATUS;
    a.max_tris = 65536;
    a.n_materials = 16;
    a.n_lights = 4;
    a.fb_w = 64;
    a.fb_h = 48;
    a.fb_bpp = 4;
    return (size_t)msg_hello_ack_put(p, LINK_MAX_PAYLOAD, &a);
}

static size_t
frame_result_payload(uint8_t *p)
{
    struct msg_frame_result r;

    memset(&r, 0, sizeof(r));
    r.frame_id = 7;
    r.tri_count = 2;
    r.fb_w = 4;
    r.fb_h = 2;
    r.fb_crc = 0x12345678u;
    return (size_t)msg_frame_result_put(p, LINK_MAX_PAYLOAD, &r);
}

/* ---- script ops (lib_script.c) ---- */

static void
op_frame(struct buf *o, uint8_t idx, const uint8_t *p, size_t len)
{
    put8(o, 0);
    put8(o, idx);
    put8(o, (uint8_t)len);
    put(o, p, len);
}

static void
op_ctl_frame(struct buf *o, uint8_t nonce_patch, uint8_t idx, const uint8_t *p, size_t len)
{
    put8(o, (uint8_t)(2u | (nonce_patch ? 0x80u : 0u)));
    put8(o, idx);
    put8(o, (uint8_t)len);
    put(o, p, len);
}

static void
op_time(struct buf *o, uint16_t dt16)
{
    put8(o, 4);
    put8(o, (uint8_t)dt16);
    put8(o, (uint8_t)(dt16 >> 8));
}

static void
op_consume(struct buf *o, uint8_t n)
{
    put8(o, 5);
    put8(o, n);
}

static void
seeds_dev_cmds(void)
{
    uint8_t p[LINK_MAX_PAYLOAD];
    struct buf o = {.n = 0};
    struct msg_begin_frame bf = {7, MSG_BEGIN_CLEAR_COLOR | MSG_BEGIN_CLEAR_DEPTH};
    struct msg_end_frame ef = {7, 3, 0};
    struct msg_readback_req rq = {7, 0, 64 * 48 * 4};
    size_t n;

    op_frame(&o, 0, p, state_payload(p));
    op_frame(&o, 1, p, (size_t)msg_begin_frame_put(p, sizeof(p), &bf));
    op_frame(&o, 2, p, batch_payload(p, MSG_TRI_FMT_LIT, 2));
    op_frame(&o, 2, p, batch_payload(p, MSG_TRI_FMT_RGB, 1));
    op_frame(&o, 3, p, (size_t)msg_end_frame_put(p, sizeof(p), &ef));
    op_consume(&o, 9);
    op_time(&o, 200);
    op_frame(&o, 4, p, (size_t)msg_readback_req_put(p, sizeof(p), &rq));
    op_frame(&o, 5, p, 0);
    op_consume(&o, 9);
    put8(&o, 6); /* the device answers FRAME_RESULT */
    put8(&o, 0);
    n = frame_result_payload(p);
    put8(&o, (uint8_t)n);
    put(&o, p, n);
    op_time(&o, 2000);
    save("dev_cmds", "frame", &o);

    /* Window and control traffic: out of order, duplicates, ACK/PING/ERROR/RESET/HELLO. */
    o.n = 0;
    put8(&o, 1);    /* frame with modifiers: seq + 2 (out of order) */
    put8(&o, 4);
    put8(&o, 2);
    put8(&o, 1);
    put8(&o, (uint8_t)msg_begin_frame_put(p, sizeof(p), &bf));
    put(&o, p, MSG_BEGIN_FRAME_SIZE);
    op_frame(&o, 1, p, (size_t)msg_begin_frame_put(p, sizeof(p), &bf));
    put8(&o, 1);    /* duplicate: seq - 1 */
    put8(&o, 4);
    put8(&o, 0xFF);
    put8(&o, 5);
    put8(&o, 0);
    {
        struct msg_ack a = {1, 0x5u, 2};
        struct msg_ping pg = {42, 0, 0, 8};
        struct msg_error e = {LINK_E_BAD_SESSION, LINK_T_TRI_BATCH, 3, 0x5eed};
        struct msg_hello h = {77, 1, 1, 16};

        op_ctl_frame(&o, 0, 0, p, (size_t)msg_ack_put(p, sizeof(p), &a));
        op_ctl_frame(&o, 0, 1, p, (size_t)msg_ping_put(p, sizeof(p), &pg));
        op_ctl_frame(&o, 0, 4, p, (size_t)msg_error_put(p, sizeof(p), &e));
        op_time(&o, 60000);
        op_ctl_frame(&o, 0, 5, p, (size_t)msg_hello_put(p, sizeof(p), &h));
        op_time(&o, 100);
        p[0] = LINK_RESET_HOST_CLOSE;
        op_ctl_frame(&o, 0, 3, p, 1);
    }
    for (uint8_t c = 0; c < 5; c++) {
        put8(&o, 7);
        put8(&o, c);
    }
    op_time(&o, 65535);
    save("dev_cmds", "window", &o);
}

static void
seeds_host_replies(void)
{
    uint8_t p[LINK_MAX_PAYLOAD], px[8] = {1, 2, 3, 4, 5, 6, 7, 8};
    struct buf o = {.n = 0};
    size_t len = 0;

    put8(&o, 6); /* the host sends a frame's messages */
    put8(&o, 1);
    put8(&o, 8);
    put(&o, p, 8);
    op_time(&o, 100);
    op_frame(&o, 0, p, frame_result_payload(p));
    op_consume(&o, 9);
    for (unsigned c = 0; c < 4; c++) {
        size_t n = (size_t)msg_readback_data_put(p, sizeof(p), c * 8u, px, 8);

        op_frame(&o, 1, p, n);
    }
    op_consume(&o, 9);
    msg_status_append(p, sizeof(p), &len, LINK_C_CRC_ERR, 3);
    msg_status_append(p, sizeof(p), &len, MSG_STATUS_UPTIME_MS, 123456);
    op_frame(&o, 2, p, len);
    op_consume(&o, 9);
    op_time(&o, 3000);
    save("host_replies", "frame", &o);

    /* The device reboots: ANNOUNCE, the host reconnects, HELLO_ACK with TLVs. */
    o.n = 0;
    {
        struct msg_announce a = {1, 1, 1, 0xB007};

        op_ctl_frame(&o, 0, 7, p, (size_t)msg_announce_put(p, sizeof(p), &a));
    }
    op_time(&o, 10);
    op_ctl_frame(&o, 1, 6, p, hello_ack_payload(p));
    op_time(&o, 100);
    op_frame(&o, 0, p, frame_result_payload(p));
    op_consume(&o, 9);
    {
        struct msg_error e = {LINK_E_BAD_SESSION, LINK_T_TRI_BATCH, 3, 0xB008};

        op_ctl_frame(&o, 0, 4, p, (size_t)msg_error_put(p, sizeof(p), &e));
    }
    op_ctl_frame(&o, 1, 6, p, hello_ack_payload(p));
    op_time(&o, 65535);
    save("host_replies", "reboot", &o);
}

/* ---- link_rx: raw wire streams ---- */

static void
wire(struct buf *o, uint8_t type, uint8_t session, uint16_t seq, const uint8_t *p, size_t len)
{
    uint8_t w[LINK_MAX_WIRE + 1];
    struct link_hdr h = {LINK_MAGIC_VER, type, 0, session, seq, 0, 8, 0, 0};
    int n = wire_frame_encode(w, sizeof(w), &h, p, len);

    if (n < 0) {
        fprintf(stderr, "mkseeds: encode failed\n");
        exit(1);
    }
    put(o, w, (size_t)n);
}

static void
seeds_link_rx(void)
{
    uint8_t p[LINK_MAX_PAYLOAD];
    struct buf o = {.n = 0};
    struct msg_hello h = {77, 1, 1, 16};
    struct msg_begin_frame bf = {7, 3};
    static const uint8_t bad[] = {0x02, 0x00, 0x00, 0x05, 0x11, 0x00, 0x00, 0x01, 0x01, 0x00};

    put8(&o, 0); /* device, no session */
    put8(&o, 1);
    put8(&o, 0);
    wire(&o, LINK_T_HELLO, 0, 0, p, (size_t)msg_hello_put(p, sizeof(p), &h));
    put(&o, "boot log text\r\n", 15);
    put(&o, bad, sizeof(bad));
    save("link_rx", "hello", &o);

    o.n = 0;
    put8(&o, 2); /* device in session 1 */
    put8(&o, 2);
    wire(&o, LINK_T_SET_STATE, 1, 0, p, state_payload(p));
    wire(&o, LINK_T_BEGIN_FRAME, 1, 1, p, (size_t)msg_begin_frame_put(p, sizeof(p), &bf));
    wire(&o, LINK_T_TRI_BATCH, 1, 3, p, batch_payload(p, MSG_TRI_FMT_LIT, 5));
    wire(&o, LINK_T_TRI_BATCH, 1, 2, p, batch_payload(p, MSG_TRI_FMT_RGB, 6));
    wire(&o, LINK_T_TRI_BATCH, 1, 2, p, batch_payload(p, MSG_TRI_FMT_RGB, 6));
    save("link_rx", "session", &o);

    o.n = 0;
    put8(&o, 3); /* host in session 1 */
    put8(&o, 3);
    wire(&o, LINK_T_FRAME_RESULT, 1, 0, p, frame_result_payload(p));
    memset(p, 0xAB, sizeof(p));
    wire(&o, LINK_T_READBACK_DATA, 1, 1, p, LINK_MAX_PAYLOAD);
    memset(p, 0x11, sizeof(p));
    put(&o, p, 200); /* an oversize run */
    put(&o, p, 200);
    put8(&o, 0);
    save("link_rx", "host", &o);

    o.n = 0;
    put8(&o, 5); /* host waiting for HELLO_ACK (nonce differs: stale) */
    put8(&o, 4);
    wire(&o, LINK_T_HELLO_ACK, 0, 0, p, hello_ack_payload(p));
    {
        struct msg_announce a = {1, 1, 1, 0xB007};

        wire(&o, LINK_T_ANNOUNCE, 0, 0, p, (size_t)msg_announce_put(p, sizeof(p), &a));
    }
    save("link_rx", "handshake", &o);
}

/* ---- model_ring: config + ring words + operations (fz_model_ring.c) ---- */

static void
put32(struct buf *o, uint32_t v)
{
    uint8_t b[4];

    wire_put32(b, v);
    put(o, b, 4);
}

static void
tri(struct rast_dev *dev, uint32_t mode, uint32_t zflags, int x0, int y0, int x1, int y1,
    int x2, int y2, uint32_t z)
{
    struct setup_vertex v[3] = {{16 * x0, 16 * y0, z, 255, 0, 0},
                                {16 * x1, 16 * y1, z / 2, 0, 255, 0},
                                {16 * x2, 16 * y2, z, 0, 0, 255}};
    struct setup_cfg cfg = {{0, 0, 64, 48}, SETUP_CULL_NONE, mode, zflags};
    struct setup_tri t;

    if (setup_triangle(&t, v, &cfg) != 0 || setup_emit_tri(dev, &t) != 0) {
        fprintf(stderr, "mkseeds: triangle setup failed\n");
        exit(1);
    }
}

static void
emit(struct rast_dev *dev, const uint32_t *w, uint32_t n)
{
    uint32_t *out;

    if (rast_reserve(dev, n, &out) != 0) {
        fprintf(stderr, "mkseeds: ring full\n");
        exit(1);
    }
    memcpy(out, w, n * 4u);
    rast_commit(dev, n);
}

static void
seeds_model_ring(void)
{
    static uint32_t ring[256];
    struct rast_dev dev;
    struct buf o = {.n = 0};
    const uint32_t clear[] = {RAST_CMD_HDR(RAST_OP_CLEAR, RAST_CLEAR_WORDS), 0x202020u, RAST_Z_MAX,
                              RAST_CLEAR_COLOR_BIT | RAST_CLEAR_DEPTH_BIT};
    const uint32_t span[] = {RAST_CMD_HDR(RAST_OP_SPAN, RAST_SPAN_WORDS), RAST_PACK16(2, 40),
                             20u | RAST_SPAN_FLAGS(RAST_DRAW_ZTEST | RAST_DRAW_ZWRITE),
                             200u << 16, 1u << 16, 0, 0, 0, 0, 100u << 7, 0};
    const uint32_t pixels[] = {RAST_CMD_HDR(RAST_OP_PIXELS, RAST_PIXELS_HDR_WORDS + 3),
                               RAST_PACK16(60, 47), 3, 0xff0000u, 0x00ff00u, 0x0000ffu};
    const uint32_t fence[] = {RAST_CMD_HDR(RAST_OP_FENCE, RAST_FENCE_WORDS), 42};
    const uint8_t cfgs[2][2] = {{0, 0}, {1, 1}}; /* (format, stride pad) */

    for (int c = 0; c < 2; c++) {
        memset(&dev, 0, sizeof(dev));
        memset(ring, 0, sizeof(ring));
        dev.base = RAST_MODEL_HOST_BASE;
        dev.ring = ring;
        dev.ring_words = 256;
        dev.timeout_instr = 1000;
        emit(&dev, clear, RAST_CLEAR_WORDS);
        tri(&dev, RAST_MODE_SERIAL, RAST_DRAW_ZTEST | RAST_DRAW_ZWRITE, 2, 2, 60, 8, 20, 44,
            0x400000u);
        tri(&dev, RAST_MODE_EVENODD, 0, -10, 30, 70, 20, 30, 60, 0x100000u);
        tri(&dev, RAST_MODE_SIERP, RAST_DRAW_ZTEST, 5, 40, 30, 1, 63, 47, 0x200000u);
        emit(&dev, span, RAST_SPAN_WORDS);
        emit(&dev, pixels, RAST_PIXELS_HDR_WORDS + 3);
        emit(&dev, fence, RAST_FENCE_WORDS);
        o.n = 0;
        put8(&o, 63);              /* width 64 */
        put8(&o, 47);              /* height 48 */
        put8(&o, cfgs[c][0]);      /* format */
        put8(&o, cfgs[c][1]);      /* stride padding words */
        put32(&o, 64u << 16);      /* scissor x [0, 64) */
        put32(&o, 48u << 16);      /* scissor y [0, 48) */
        put8(&o, (uint8_t)dev.tail);
        put8(&o, 0);
        put8(&o, 0x0F);            /* every base valid, ring size = words */
        for (uint32_t i = 0; i < dev.tail; i++) {
            put32(&o, ring[i]);
        }
        put8(&o, 0);               /* doorbell at the half, then at the end */
        put8(&o, (uint8_t)(RAST_CLEAR_WORDS + RAST_TRI_WORDS));
        put8(&o, 0);
        put8(&o, 1);               /* time */
        put8(&o, 0);
        put8(&o, 16);
        put8(&o, 0);
        put8(&o, (uint8_t)(dev.tail - 1)); /* not the end: the last word stays unexecuted */
        put8(&o, 0);
        save("model_ring", c == 0 ? "draw-xrgb" : "draw-rgb565", &o);
    }
}

int
main(int argc, char **argv)
{
    if (argc != 2) {
        fprintf(stderr, "usage: fuzz_mkseeds OUTDIR\n");
        return 2;
    }
    outdir = argv[1];
    mkdir(outdir, 0777);
    seeds_link_rx();
    seeds_dev_cmds();
    seeds_host_replies();
    seeds_model_ring();
    return 0;
}
