/*
 * tests/tristream/fakedev.c - misbehaving "devices" and a noisy line for tristream's bad-input
 * tests (tests/tristream/run.sh).
 *
 *   fakedev tcp silent|garbage|close    listen on 127.0.0.1, print the port, accept once:
 *                                       silent: read and never answer; garbage: answer with
 *                                       random bytes (zeros included); close: hang up at once
 *   fakedev tcp ackall|idleack          a TRILINK device (the real endpoint) that talks but
 *                                       makes no progress, with a valid ACK every 0.5 s:
 *                                       ackall acks every message and never answers one (no
 *                                       FRAME_RESULT); idleack's ACKs acknowledge nothing (it
 *                                       reads nothing after the handshake)
 *   fakedev pty silent|garbage|device   open a pty, print its name (for serial:NAME); device:
 *                                       as `tcp device` (it offers no baud switch: a v1.0
 *                                       device for tests/link/baud.sh)
 *   fakedev proxy PORT EVERY            listen, print the port, forward to 127.0.0.1:PORT and
 *                                       inject a burst of 1-16 random bytes after every EVERY
 *                                       bytes, in both directions
 *   fakedev tcp device                  listen, print the port, accept once and answer as a
 *                                       well-behaved device: the firmware's command handler
 *                                       (firmware/app/app.c) over tests/link/frame_sim.c (a
 *                                       4x1 framebuffer), with the firmware id taken from
 *                                       $FAKEDEV_FW_ID as raw bytes (e.g. escape sequences,
 *                                       bytes 0x7F-0xFF that are not UTF-8)
 * Every mode exits after FAKEDEV_SECONDS (default 60) at the latest; never hangs a test.
 */
#define _GNU_SOURCE
#include <errno.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include "firmware/app/app.h"
#include "firmware/link/link.h"
#include "tests/target/rng.h"

/* The random bytes: a fixed seed (TEST_SEED adds to it), printed on stderr, so a run repeats. */
static struct rng rng;

static int
listen_any(void)
{
    struct sockaddr_in a;
    socklen_t len = sizeof(a);
    int fd = socket(AF_INET, SOCK_STREAM, 0), one = 1;

    memset(&a, 0, sizeof(a));
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
    if (fd < 0 || bind(fd, (struct sockaddr *)&a, sizeof(a)) || listen(fd, 1) ||
        getsockname(fd, (struct sockaddr *)&a, &len)) {
        perror("fakedev: listen");
        exit(1);
    }
    printf("%d\n", ntohs(a.sin_port));
    fflush(stdout);
    return fd;
}

static int
connect_port(int port)
{
    struct sockaddr_in a;
    int fd = socket(AF_INET, SOCK_STREAM, 0), one = 1;

    memset(&a, 0, sizeof(a));
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = htons((uint16_t)port);
    if (fd < 0 || connect(fd, (struct sockaddr *)&a, sizeof(a))) {
        perror("fakedev: connect");
        exit(1);
    }
    setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
    return fd;
}

/* silent / garbage on fd until the peer goes away. */
static void
misbehave(int fd, int garbage)
{
    uint8_t buf[512];

    for (;;) {
        struct pollfd p = {fd, POLLIN, 0};
        int rc = poll(&p, 1, 10);

        if (rc > 0 && read(fd, buf, sizeof(buf)) <= 0) {
            return;
        }
        if (garbage) {
            size_t i, n = 1 + rng_u32(&rng) % sizeof(buf);

            for (i = 0; i < n; i++) {
                buf[i] = (uint8_t)rng_u32(&rng);
            }
            if (write(fd, buf, n) < 0 && errno != EAGAIN) {
                return;
            }
        }
    }
}

static uint32_t
now_us(void)
{
    struct timespec ts;

    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint32_t)((uint64_t)ts.tv_sec * 1000000u + (uint64_t)ts.tv_nsec / 1000u);
}

/* ackall / idleack on fd until the peer goes away. */
static void
stuck_device(int fd, int idleack)
{
    static struct link l;
    static const struct msg_hello_ack caps = {
        .fw_id = "fakedev", .max_frame = LINK_MAX_FRAME, .max_tris = 100000, .n_materials = 16,
        .n_lights = 4, .fb_w = 320, .fb_h = 240, .fb_bpp = 4};
    struct link_config c = {.role = LINK_ROLE_DEVICE, .rx_slots = 8, .byte_time_ns = 86806,
                            .boot_id = 0xFA4E, .board = 1, .caps = &caps};
    uint8_t buf[4096], w[LINK_MAX_WIRE + 1];
    uint32_t next_ack = 0;
    struct link_msg m;
    int n;

    link_init(&l, &c, now_us());
    next_ack = now_us(); /* the clock wraps every 71 minutes: compare differences only */
    for (;;) {
        struct pollfd p = {fd, POLLIN, 0};
        int up = link_get_state(&l) == LINK_S_UP;

        if (poll(&p, 1, 10) > 0) {
            ssize_t got = read(fd, buf, sizeof(buf));

            if (got <= 0) {
                return;
            }
            /* idleack hears nothing once the session is up: its acks never move. */
            if (!(idleack && up)) {
                link_rx(&l, buf, (size_t)got, now_us());
            }
        }
        while (link_recv(&l, &m) > 0) {
            link_recv_done(&l); /* acked by the link, never answered */
        }
        while ((n = link_tx(&l, now_us(), w, sizeof(w))) > 0) {
            if (write(fd, w, (size_t)n) != n) {
                return;
            }
        }
        /* Both keep talking: a live device, so only a progress bound can end the wait. */
        if (up && (int32_t)(now_us() - next_ack) >= 0) {
            struct link_hdr h = {LINK_MAGIC_VER, LINK_T_ACK, 0, l.session, 0, l.rx_ack,
                                 c.rx_slots, 0, 0};

            w[0] = 0;
            n = wire_frame_encode(w + 1, sizeof(w) - 1, &h, NULL, 0);
            if (n < 0 || write(fd, w, (size_t)n + 1) != n + 1) {
                return;
            }
            next_ack = now_us() + 500000u;
        }
    }
}

/* Copies what is readable on from to to, with a burst after every `every` bytes. */
static int
relay(int from, int to, unsigned every, unsigned *count)
{
    uint8_t buf[4096], junk[16];
    ssize_t n = read(from, buf, sizeof(buf)), i;

    if (n <= 0) {
        return -1;
    }
    for (i = 0; i < n; i++) {
        if (write(to, &buf[i], 1) != 1) {
            return -1;
        }
        if (++*count % every == 0) {
            unsigned k, m = 1 + rng_u32(&rng) % sizeof(junk);

            for (k = 0; k < m; k++) {
                junk[k] = (uint8_t)rng_u32(&rng);
            }
            if (write(to, junk, m) != (ssize_t)m) {
                return -1;
            }
        }
    }
    return 0;
}

static void
proxy(int lfd, int port, unsigned every)
{
    int a = accept(lfd, NULL, NULL), b = connect_port(port), one = 1;
    unsigned up = 0, down = 0;

    setsockopt(a, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
    for (;;) {
        struct pollfd p[2] = {{a, POLLIN, 0}, {b, POLLIN, 0}};

        if (poll(p, 2, 1000) < 0) {
            return;
        }
        if ((p[0].revents & (POLLIN | POLLHUP)) && relay(a, b, every, &up)) {
            return;
        }
        if ((p[1].revents & (POLLIN | POLLHUP)) && relay(b, a, every, &down)) {
            return;
        }
    }
}

/* The device end of the link on fd until the peer goes away. */
static void
device(int fd)
{
    static struct app a;
    struct app_config cfg;
    uint8_t buf[512], out[LINK_MAX_WIRE + 4];

    memset(&cfg, 0, sizeof(cfg));
    cfg.boot_id = (uint32_t)time(NULL);
    cfg.rx_slots = 16;
    cfg.board = 1;
    cfg.fw_id = getenv("FAKEDEV_FW_ID");
    app_init(&a, &cfg, now_us());
    for (;;) {
        uint32_t wait = app_next_timeout(&a, now_us()) / 1000u;
        struct pollfd p = {fd, POLLIN, 0};
        int n;

        if (poll(&p, 1, wait > 50 ? 50 : (int)wait) > 0) {
            ssize_t got = read(fd, buf, sizeof(buf));

            if (got <= 0) {
                return;
            }
            app_rx(&a, buf, (size_t)got, now_us());
        }
        while ((n = app_tx(&a, now_us(), out, sizeof(out))) > 0) {
            if (write(fd, out, (size_t)n) != n) {
                return;
            }
        }
    }
}

int
main(int argc, char **argv)
{
    const char *secs = getenv("FAKEDEV_SECONDS");
    int fd;

    signal(SIGPIPE, SIG_IGN);
    alarm(secs ? (unsigned)atoi(secs) : 60u);
    {
        uint64_t seed = rng_test_seed(12345);

        rng_seed(&rng, seed);
        fprintf(stderr, "fakedev: random bytes from seed %llu\n", (unsigned long long)seed);
    }
    if (argc == 3 && strcmp(argv[1], "tcp") == 0) {
        int lfd = listen_any();

        fd = accept(lfd, NULL, NULL);
        if (strcmp(argv[2], "close") == 0) {
            close(fd);
            sleep(1);
            return 0;
        }
        if (strcmp(argv[2], "device") == 0) {
            device(fd);
            return 0;
        }
        if (strcmp(argv[2], "ackall") == 0 || strcmp(argv[2], "idleack") == 0) {
            stuck_device(fd, strcmp(argv[2], "idleack") == 0);
            return 0;
        }
        misbehave(fd, strcmp(argv[2], "garbage") == 0);
        return 0;
    }
    if (argc == 3 && strcmp(argv[1], "pty") == 0) {
        fd = posix_openpt(O_RDWR | O_NOCTTY);
        if (fd < 0 || grantpt(fd) || unlockpt(fd)) {
            perror("fakedev: pty");
            return 1;
        }
        /* Hold the slave open ourselves, so the master never reads EIO (no slave) before
         * tristream opens it. */
        if (open(ptsname(fd), O_RDWR | O_NOCTTY) < 0) {
            perror("fakedev: pty slave");
            return 1;
        }
        printf("%s\n", ptsname(fd));
        fflush(stdout);
        if (strcmp(argv[2], "device") == 0) {
            device(fd); /* a device without the baud switch behind a serial port */
            return 0;
        }
        misbehave(fd, strcmp(argv[2], "garbage") == 0);
        return 0;
    }
    if (argc == 4 && strcmp(argv[1], "proxy") == 0) {
        int lfd = listen_any();

        proxy(lfd, atoi(argv[2]), (unsigned)atoi(argv[3]) ? (unsigned)atoi(argv[3]) : 1000u);
        return 0;
    }
    fprintf(stderr, "usage: fakedev tcp silent|garbage|close|device|ackall|idleack | "
                    "pty silent|garbage|device | proxy PORT EVERY\n");
    return 2;
}
