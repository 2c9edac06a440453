/*
 * tests/link/fw_talk.c - talks TRILINK to the real firmware in QEMU over its UART (a TCP
 * chardev) and checks the device end: ANNOUNCE at boot, the handshake and the rasterizer
 * ID/VERSION the firmware read at boot, STATUS, a rendered frame whose FRAME_RESULT(ok) and
 * read-back framebuffer hash to the CRC that the same frame code (firmware/app/frame.c)
 * computes on the host with the rasterizer model, and a repeated END_FRAME answered alike;
 * then the framebuffer limit: a 640x480 frame (what every board holds) renders with the
 * model's CRC, and a viewport one pixel wider is refused (ERROR BAD_STATE) with the frame
 * REJECTED rather than rendered at the old size.
 *
 * Usage: fw_talk PORT     (QEMU started with -serial tcp:127.0.0.1:PORT,server=on,wait=on)
 * Every wait is bounded (FW_TALK_TIMEOUT_S, default 60 s in all).
 */
#include <arpa/inet.h>
#include <errno.h>
#include <netinet/in.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "firmware/app/frame.h"
#include "firmware/app/scene.h"
#include "firmware/link/crc32c.h"
#include "firmware/link/link.h"
#include "hal/dma.h"
#include "tests/target/check.h"

#define FB_W 32
#define FB_H 24

static struct link lk;
static int fd = -1;
static uint8_t fb[FB_W * FB_H * 4];
static unsigned fb_got;
static struct msg_frame_result result;
static int have_result, have_status;
static uint64_t deadline_ms;

static uint64_t
ms_now(void)
{
    struct timespec t;

    clock_gettime(CLOCK_MONOTONIC, &t);
    return (uint64_t)t.tv_sec * 1000u + (uint64_t)t.tv_nsec / 1000000u;
}

/* One turn of the event loop: read, deliver, write. Returns 0, or -1 on a dead socket. */
static int
turn(int wait_ms)
{
    uint8_t buf[4096], w[LINK_MAX_WIRE + 4];
    struct pollfd p = {fd, POLLIN, 0};
    uint32_t us = (uint32_t)(ms_now() * 1000u);
    struct link_msg m;
    ssize_t n;
    int k;

    if (poll(&p, 1, wait_ms) > 0) {
        n = read(fd, buf, sizeof(buf));
        if (n <= 0) {
            return -1;
        }
        link_rx(&lk, buf, (size_t)n, us);
    }
    while (link_recv(&lk, &m) > 0) {
        if (m.type == LINK_T_FRAME_RESULT && msg_frame_result_get(m.payload, m.len, &result) == 0) {
            have_result++;
        } else if (m.type == LINK_T_READBACK_DATA) {
            struct msg_readback_data d;

            if (msg_readback_data_get(m.payload, m.len, &d) == 0 && d.offset <= sizeof(fb) &&
                d.n <= sizeof(fb) - d.offset) {
                memcpy(fb + d.offset, d.data, d.n);
                fb_got += d.n;
            }
        } else if (m.type == LINK_T_STATUS) {
            have_status++;
        }
        link_recv_done(&lk);
    }
    while ((k = link_tx(&lk, us, w, sizeof(w))) > 0) {
        if (write(fd, w, (size_t)k) != k) {
            return -1;
        }
    }
    return 0;
}

/* Turn until cond() or the deadline. */
static int
until(int (*cond)(void))
{
    while (!cond()) {
        if (ms_now() > deadline_ms || turn(5) < 0) {
            return 0;
        }
    }
    return 1;
}

static uint32_t ev_seen;
static int
announced(void)
{
    ev_seen |= link_events(&lk);
    return (ev_seen & LINK_EV_ANNOUNCE) != 0;
}
static int
is_up(void)
{
    ev_seen |= link_events(&lk);
    return link_get_state(&lk) == LINK_S_UP || link_get_state(&lk) == LINK_S_FAILED;
}
static int
got_status(void)
{
    return have_status > 0;
}
static int
got_result(void)
{
    return have_result > 0;
}
static int
got_result2(void)
{
    return have_result > 1;
}
static int
got_result3(void)
{
    return have_result > 2;
}
static int
got_result4(void)
{
    return have_result > 3;
}
static int
got_fb(void)
{
    return fb_got >= sizeof(fb);
}

/* Queue a message, turning the loop while the window is full. */
static int
send_msg(uint8_t type, const void *p, size_t len)
{
    int err;

    while ((err = link_send(&lk, type, p, len)) == -EAGAIN) {
        if (ms_now() > deadline_ms || turn(5) < 0) {
            return -ETIMEDOUT;
        }
    }
    return err;
}

/* The test scene: two RGB (vertex-colour) triangles and one lit one. */
static void
scene_tris(struct msg_tri t[3])
{
    static const int16_t xy[3][6] = {{16, 16, 480, 32, 64, 360},
                                     {500, 20, 500, 370, 200, 370},
                                     {100, 100, 400, 120, 250, 380}};

    memset(t, 0, 3 * sizeof(*t));
    for (int i = 0; i < 3; i++) {
        t[i].format = i < 2 ? MSG_TRI_FMT_RGB : MSG_TRI_FMT_LIT;
        for (int k = 0; k < 3; k++) {
            t[i].v[k].x = xy[i][2 * k];
            t[i].v[k].y = xy[i][2 * k + 1];
            t[i].v[k].z = 0x40000000u * (uint32_t)(i + 1);
            t[i].v[k].rgb[k] = 255;
            t[i].v[k].rgb[(k + 1) % 3] = (uint8_t)(60 * i);
            t[i].v[k].n[0] = (int16_t)(-3000 + 3000 * k);
            t[i].v[k].n[1] = -2000;
            t[i].v[k].n[2] = -15000;
        }
        t[i].material = 1;
    }
}

static void
scene_state(struct scene *s)
{
    scene_init(s);
    s->width = FB_W;
    s->height = FB_H;
    s->method = MSG_SHADE_GOURAUD;
}

/* The same frame on the host: firmware/app/frame.c over the rasterizer model. */
static uint32_t
model_crc(void)
{
    struct scene s;
    struct msg_tri t[3];
    struct msg_frame_result r;
    uint32_t id, ver;

    memset(&r, 0, sizeof(r));
    scene_state(&s);
    scene_tris(t);
    dma_reset();
    if (frame_init(&id, &ver) < 0 || frame_begin(&s, MSG_BEGIN_CLEAR_COLOR | MSG_BEGIN_CLEAR_DEPTH) < 0) {
        return 0;
    }
    for (int i = 0; i < 3; i++) {
        (void)frame_draw(&s, &t[i]);
    }
    (void)frame_end(&r);
    return r.fb_crc;
}

/* A cleared w x h frame with no triangles on the host. */
static uint32_t
model_clear_crc(uint16_t w, uint16_t h)
{
    struct scene s;
    struct msg_frame_result r;
    uint32_t id, ver;

    memset(&r, 0, sizeof(r));
    scene_state(&s);
    s.width = w;
    s.height = h;
    dma_reset();
    if (frame_init(&id, &ver) < 0 ||
        frame_begin(&s, MSG_BEGIN_CLEAR_COLOR | MSG_BEGIN_CLEAR_DEPTH) < 0) {
        return 0;
    }
    (void)frame_end(&r);
    return r.fb_crc;
}

/* SET_STATE(viewport w x h), then an empty frame `id`; returns 1 once arrived() (its
 * FRAME_RESULT came) and sets *refused if an ERROR(BAD_STATE) came meanwhile. */
static int
empty_frame(uint32_t id, uint16_t w, uint16_t h, int (*arrived)(void), int *refused)
{
    uint8_t p[LINK_MAX_PAYLOAD];
    struct msg_state_item it;
    struct msg_begin_frame b = {id, MSG_BEGIN_CLEAR_COLOR | MSG_BEGIN_CLEAR_DEPTH};
    struct msg_end_frame e = {id, 0, CRC32C_INIT ^ CRC32C_XOROUT};
    size_t len = 0;
    int n, ok;

    memset(&it, 0, sizeof(it));
    it.type = MSG_ST_VIEWPORT;
    it.u.viewport.w = w;
    it.u.viewport.h = h;
    msg_state_append(p, sizeof(p), &len, &it);
    (void)link_events(&lk);
    (void)send_msg(LINK_T_SET_STATE, p, len);
    n = msg_begin_frame_put(p, sizeof(p), &b);
    (void)send_msg(LINK_T_BEGIN_FRAME, p, (size_t)n);
    n = msg_end_frame_put(p, sizeof(p), &e);
    (void)send_msg(LINK_T_END_FRAME, p, (size_t)n);
    *refused = 0;
    ok = 0;
    while (!ok && ms_now() <= deadline_ms && turn(5) == 0) {
        /* SET_STATE's ERROR or BEGIN_FRAME's (the later one may hide the first) */
        if ((link_events(&lk) & LINK_EV_ERROR) && link_last_error(&lk)->code == LINK_E_BAD_STATE) {
            *refused = 1;
        }
        ok = arrived();
    }
    return ok;
}

int
main(int argc, char **argv)
{
    struct sockaddr_in a;
    struct link_config lc;
    uint8_t p[LINK_MAX_PAYLOAD];
    struct msg_tri t[3];
    uint32_t crc = CRC32C_INIT, want;
    size_t len = 0;
    int n, ok = 0;
    const char *to = getenv("FW_TALK_TIMEOUT_S");

    if (argc != 2) {
        fprintf(stderr, "usage: fw_talk PORT\n");
        return 2;
    }
    deadline_ms = ms_now() + 1000u * (to != NULL ? (unsigned)atoi(to) : 60u);
    want = model_crc();
    memset(&a, 0, sizeof(a));
    a.sin_family = AF_INET;
    a.sin_port = htons((uint16_t)atoi(argv[1]));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    for (int i = 0; i < 100 && !ok; i++) {
        fd = socket(AF_INET, SOCK_STREAM, 0);
        ok = connect(fd, (struct sockaddr *)&a, sizeof(a)) == 0;
        if (!ok) {
            close(fd);
            usleep(100000);
        }
    }
    CHECK(ok, "connected to the firmware's UART on 127.0.0.1:%s", argv[1]);
    if (!ok) {
        return check_done();
    }
    memset(&lc, 0, sizeof(lc));
    lc.role = LINK_ROLE_HOST;
    lc.rx_slots = 16;
    lc.byte_time_ns = 1000; /* TCP: no line rate; short timers */
    lc.nonce_seed = (uint16_t)ms_now();
    link_init(&lk, &lc, (uint32_t)(ms_now() * 1000u));
    ok = until(announced);
    CHECK(ok, "ANNOUNCE received at boot (boot_id 0x%08x)", link_peer_boot_id(&lk));
    link_connect(&lk, (uint32_t)(ms_now() * 1000u));
    ok = until(is_up) && link_get_state(&lk) == LINK_S_UP;
    CHECK(ok, "handshake: session %u, proto %u.%u", lk.session, link_peer_caps(&lk)->major,
          link_peer_caps(&lk)->minor);
    CHECK(link_peer_caps(&lk)->rast_id == 0x52415354u &&
              (link_peer_caps(&lk)->rast_version >> 16) == 1u,
          "the firmware found the rasterizer at boot: ID 0x%08x VERSION 0x%08x",
          link_peer_caps(&lk)->rast_id, link_peer_caps(&lk)->rast_version);
    CHECK(link_peer_caps(&lk)->fb_bpp == 4 && link_peer_caps(&lk)->fb_w >= FB_W &&
              (link_peer_caps(&lk)->features & MSG_FEAT_READBACK),
          "capabilities: framebuffer %ux%u x %u B, features 0x%x", link_peer_caps(&lk)->fb_w,
          link_peer_caps(&lk)->fb_h, link_peer_caps(&lk)->fb_bpp, link_peer_caps(&lk)->features);
    (void)send_msg(LINK_T_STATUS_REQ, "", 0);
    CHECK(until(got_status), "STATUS_REQ answered");
    /* the frame */
    {
        struct msg_state_item it;
        struct msg_begin_frame b = {0x1234, MSG_BEGIN_CLEAR_COLOR | MSG_BEGIN_CLEAR_DEPTH};
        struct msg_tri_batch tb;
        struct msg_end_frame e;

        memset(&it, 0, sizeof(it));
        it.type = MSG_ST_VIEWPORT;
        it.u.viewport.w = FB_W;
        it.u.viewport.h = FB_H;
        msg_state_append(p, sizeof(p), &len, &it);
        memset(&it, 0, sizeof(it));
        it.type = MSG_ST_SHADING;
        it.u.shading.method = MSG_SHADE_GOURAUD;
        it.u.shading.brdf = MSG_BRDF_TABLE;
        msg_state_append(p, sizeof(p), &len, &it);
        (void)send_msg(LINK_T_SET_STATE, p, len);
        n = msg_begin_frame_put(p, sizeof(p), &b);
        (void)send_msg(LINK_T_BEGIN_FRAME, p, (size_t)n);
        scene_tris(t);
        for (unsigned i = 0; i < 3; i++) {
            tb = (struct msg_tri_batch){0x1234, i, 1, t[i].format, NULL};
            len = (size_t)msg_tri_batch_hdr_put(p, sizeof(p), &tb);
            n = msg_tri_put(p + len, sizeof(p) - len, &t[i]);
            crc = crc32c_update(crc, p + len, (size_t)n);
            (void)send_msg(LINK_T_TRI_BATCH, p, len + (size_t)n);
        }
        e = (struct msg_end_frame){0x1234, 3, crc ^ CRC32C_XOROUT};
        n = msg_end_frame_put(p, sizeof(p), &e);
        (void)send_msg(LINK_T_END_FRAME, p, (size_t)n);
        ok = until(got_result);
        CHECK(ok && result.frame_id == 0x1234 && result.status == MSG_FR_OK &&
                  result.tri_count == 3 && result.stream_crc == (crc ^ CRC32C_XOROUT),
              "FRAME_RESULT(ok): 3 triangles (%u drawn), stream CRC matches, %llu CPU "
              "instructions (+%llu link), %llu rasterizer cycles, %u pixels",
              result.tris_drawn, (unsigned long long)result.cpu_instr,
              (unsigned long long)result.link_instr, (unsigned long long)result.rast_cycles,
              result.rast_pixels);
        CHECK(result.fb_crc == want && want != 0,
              "framebuffer CRC 0x%08x equals the host model's 0x%08x (same frame.c)",
              result.fb_crc, want);
        struct msg_readback_req rq = {0x1234, 0, sizeof(fb)};
        n = msg_readback_req_put(p, sizeof(p), &rq);
        (void)send_msg(LINK_T_READBACK_REQ, p, (size_t)n);
        ok = until(got_fb);
        CHECK(ok && crc32c(fb, sizeof(fb)) == result.fb_crc,
              "READBACK of %u bytes hashes to fb_crc", fb_got);
        n = msg_end_frame_put(p, sizeof(p), &e);
        (void)send_msg(LINK_T_END_FRAME, p, (size_t)n);
        ok = until(got_result2);
        CHECK(ok && result.status == MSG_FR_OK && result.fb_crc == want,
              "a repeated END_FRAME gets the same FRAME_RESULT");
    }
    /* the framebuffer limit */
    {
        const struct msg_hello_ack *c = link_peer_caps(&lk);
        uint32_t big = model_clear_crc(640, 480);
        int refused;

        CHECK(c->fb_w >= 640 && c->fb_h >= 480, "the firmware holds at least 640x480 "
              "(HELLO_ACK LIMITS %ux%u)", c->fb_w, c->fb_h);
        ok = empty_frame(0x1235, 640, 480, got_result3, &refused);
        CHECK(ok && !refused && result.status == MSG_FR_OK && result.fb_w == 640 &&
                  result.fb_h == 480 && result.fb_crc == big && big != 0,
              "a 640x480 frame renders: %ux%u, fb CRC 0x%08x (model 0x%08x)", result.fb_w,
              result.fb_h, result.fb_crc, big);
        ok = empty_frame(0x1236, (uint16_t)(c->fb_w + 1u), c->fb_h, got_result4, &refused);
        CHECK(ok && refused && result.frame_id == 0x1236 && result.status == MSG_FR_REJECTED,
              "a viewport of %ux%u: ERROR(BAD_STATE) and FRAME_RESULT(REJECTED) (status %u), "
              "not a frame at the old size", c->fb_w + 1u, c->fb_h, result.status);
    }
    close(fd);
    return check_done();
}
