/*
 * tests/faultproxy/faultproxy.c - a fault-injecting TCP proxy for the TRILINK byte stream:
 * listens on a loopback port, and for each client connects to the target (QEMU's UART TCP
 * server) and relays both directions through the seeded fault model of faults.h (bit flips at
 * a BER, drops, insertions, bursts, stalls). TCP's own checksums make `tc netem corrupt`
 * useless here: faults must be applied to the byte stream itself.
 *
 *   faultproxy --listen PORT --connect HOST:PORT [--seed N] [--faults SPEC]
 *              [--up SPEC] [--down SPEC] [--once] [--port-file FILE]
 *
 * SPEC is "ber=1e-4,drop=1e-5,insert=1e-5,burst=1e-5,burst_max=16,stall=0.01,stall_ms=50"
 * (faults.h); --faults applies to both directions, --up (client to target) and --down (target
 * to client) to one. --listen 0 picks a free port; the port is written to --port-file. --once
 * exits after the first client leaves. On each disconnect, one line of statistics per direction
 * goes to stderr. Every wait is bounded by poll(); nothing blocks.
 */
#include <errno.h>
#include <fcntl.h>
#include <netdb.h>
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

#include "tests/faultproxy/faults.h"

#define QCAP (1u << 20) /* bytes held per direction (stalls); beyond it, reading pauses */

struct dir {
    const char *name;
    int from, to;
    struct fault_chan ch;
    uint8_t q[QCAP];
    size_t qhead, qlen;
    uint64_t hold_until_ms;
};

static uint64_t
now_ms(void)
{
    struct timespec ts;

    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (uint64_t)ts.tv_sec * 1000u + (uint64_t)ts.tv_nsec / 1000000u;
}

static void
die(const char *fmt, const char *arg)
{
    fprintf(stderr, "faultproxy: ");
    fprintf(stderr, fmt, arg);
    fputc('\n', stderr);
    exit(2);
}

static int
listen_on(int port, int *bound)
{
    struct sockaddr_in a;
    socklen_t al = sizeof(a);
    int fd = socket(AF_INET, SOCK_STREAM, 0), one = 1;

    if (fd < 0) {
        die("socket: %s", strerror(errno));
    }
    setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof(one));
    memset(&a, 0, sizeof(a));
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = htons((uint16_t)port);
    if (bind(fd, (struct sockaddr *)&a, sizeof(a)) != 0 || listen(fd, 4) != 0 ||
        getsockname(fd, (struct sockaddr *)&a, &al) != 0) {
        die("cannot listen on 127.0.0.1: %s", strerror(errno));
    }
    *bound = ntohs(a.sin_port);
    return fd;
}

static int
connect_to(const char *hostport)
{
    char host[256];
    const char *colon = strrchr(hostport, ':');
    struct addrinfo hints, *res = NULL;
    int fd = -1, one = 1;

    if (colon == NULL || (size_t)(colon - hostport) >= sizeof(host)) {
        die("--connect wants HOST:PORT, not '%s'", hostport);
    }
    memcpy(host, hostport, (size_t)(colon - hostport));
    host[colon - hostport] = '\0';
    memset(&hints, 0, sizeof(hints));
    hints.ai_family = AF_INET;
    hints.ai_socktype = SOCK_STREAM;
    if (getaddrinfo(host, colon + 1, &hints, &res) != 0 || res == NULL) {
        fprintf(stderr, "faultproxy: cannot resolve %s\n", hostport);
        return -1;
    }
    fd = socket(res->ai_family, res->ai_socktype, 0);
    if (fd >= 0 && connect(fd, res->ai_addr, res->ai_addrlen) != 0) {
        fprintf(stderr, "faultproxy: cannot connect to %s: %s\n", hostport, strerror(errno));
        close(fd);
        fd = -1;
    }
    freeaddrinfo(res);
    if (fd >= 0) {
        setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
    }
    return fd;
}

/* Reads what is there, applies the faults, queues the result. Returns -1 at end of stream. */
static int
pull(struct dir *d)
{
    uint8_t in[4096], out[FAULT_OUT_MAX(4096)];
    size_t room = QCAP - d->qlen, n, m;
    ssize_t r;
    unsigned stall;

    if (room < sizeof(out)) {
        return 0; /* backpressure: the peer's TCP window fills */
    }
    r = read(d->from, in, sizeof(in));
    if (r == 0 || (r < 0 && errno != EINTR && errno != EAGAIN)) {
        return -1;
    }
    if (r < 0) {
        return 0;
    }
    n = (size_t)r;
    m = fault_apply(&d->ch, in, n, out);
    for (size_t i = 0; i < m; i++) {
        d->q[(d->qhead + d->qlen + i) % QCAP] = out[i];
    }
    d->qlen += m;
    stall = fault_stall(&d->ch);
    if (stall > 0) {
        d->hold_until_ms = now_ms() + stall;
    }
    return 0;
}

/* Writes queued bytes unless stalled. Returns -1 when the receiver is gone. */
static int
push(struct dir *d)
{
    size_t n = d->qlen, first = QCAP - d->qhead;
    ssize_t w;

    if (n == 0 || now_ms() < d->hold_until_ms) {
        return 0;
    }
    if (n > first) {
        n = first;
    }
    w = write(d->to, d->q + d->qhead, n);
    if (w < 0) {
        return (errno == EINTR || errno == EAGAIN) ? 0 : -1;
    }
    d->qhead = (d->qhead + (size_t)w) % QCAP;
    d->qlen -= (size_t)w;
    return 0;
}

static void
report(const struct dir *d)
{
    const struct fault_stats *s = &d->ch.st;

    fprintf(stderr,
            "faultproxy: %s: %llu bytes in, %llu out, %llu bit flips, %llu drops, %llu inserts, "
            "%llu bursts (%llu bytes), %llu stalls\n",
            d->name, (unsigned long long)s->bytes_in, (unsigned long long)s->bytes_out,
            (unsigned long long)s->bit_flips, (unsigned long long)s->drops,
            (unsigned long long)s->inserts, (unsigned long long)s->bursts,
            (unsigned long long)s->burst_bytes, (unsigned long long)s->stalls);
}

/* 1 when the peer closed its side (end of stream waiting), without consuming any data. */
static int
peer_gone(int fd)
{
    uint8_t b;

    return recv(fd, &b, 1, MSG_PEEK | MSG_DONTWAIT) == 0;
}

/* Relays one client until either side closes (queued bytes toward a live side are flushed). */
static void
relay(struct dir *up, struct dir *down)
{
    int open_up = 1, open_down = 1;

    while (open_up && open_down) {
        struct pollfd p[2];
        /* Short waits while bytes are held by a stall; reading pauses when a queue is full. */
        int timeout = (up->qlen || down->qlen) ? 2 : 50;
        short in_up = QCAP - up->qlen >= FAULT_OUT_MAX(4096) ? POLLIN : 0;
        short in_down = QCAP - down->qlen >= FAULT_OUT_MAX(4096) ? POLLIN : 0;

        p[0].fd = up->from;
        p[0].events = (short)(in_up | (down->qlen ? POLLOUT : 0));
        p[1].fd = down->from;
        p[1].events = (short)(in_down | (up->qlen ? POLLOUT : 0));
        if (poll(p, 2, timeout) < 0 && errno != EINTR) {
            break;
        }
        /* A full queue stops reading, which must not hide the end of the stream: a peer that
         * left while its receiver was stalled would keep the relay alive for ever. */
        if (!in_up && peer_gone(up->from)) {
            open_up = 0;
        }
        if (!in_down && peer_gone(down->from)) {
            open_down = 0;
        }
        if ((p[0].revents & (POLLIN | POLLHUP | POLLERR)) && pull(up) < 0) {
            open_up = 0;
        }
        if ((p[1].revents & (POLLIN | POLLHUP | POLLERR)) && pull(down) < 0) {
            open_down = 0;
        }
        if (push(up) < 0) {
            open_down = 0;
        }
        if (push(down) < 0) {
            open_up = 0;
        }
    }
    /* Bounded flush of what the surviving side still has queued (1 s). */
    for (uint64_t end = now_ms() + 1000; now_ms() < end && (up->qlen || down->qlen);) {
        if ((open_down && push(up) < 0) || (open_up && push(down) < 0)) {
            break;
        }
        if (!open_down) {
            up->qlen = 0;
        }
        if (!open_up) {
            down->qlen = 0;
        }
        usleep(1000);
    }
}

static void
usage(void)
{
    fprintf(stderr,
            "usage: faultproxy --listen PORT --connect HOST:PORT [--seed N] [--faults SPEC]\n"
            "                  [--up SPEC] [--down SPEC] [--once] [--port-file FILE]\n"
            "SPEC: ber=P,drop=P,insert=P,burst=P,burst_max=N,stall=P,stall_ms=N\n");
    exit(2);
}

int
main(int argc, char **argv)
{
    static struct dir up, down;
    struct fault_cfg cu, cd;
    const char *target = NULL, *port_file = NULL;
    int port = -1, once = 0, bound, lfd;
    unsigned long long seed = 1;
    char err[256];

    memset(&cu, 0, sizeof(cu));
    memset(&cd, 0, sizeof(cd));
    for (int i = 1; i < argc; i++) {
        const char *a = argv[i], *v = i + 1 < argc ? argv[i + 1] : NULL;

        if (strcmp(a, "--once") == 0) {
            once = 1;
            continue;
        }
        if (v == NULL) {
            usage();
        }
        i++;
        if (strcmp(a, "--listen") == 0) {
            port = atoi(v);
        } else if (strcmp(a, "--connect") == 0) {
            target = v;
        } else if (strcmp(a, "--seed") == 0) {
            seed = strtoull(v, NULL, 0);
        } else if (strcmp(a, "--port-file") == 0) {
            port_file = v;
        } else if (strcmp(a, "--faults") == 0 || strcmp(a, "--up") == 0 ||
                   strcmp(a, "--down") == 0) {
            if ((strcmp(a, "--down") != 0 && fault_parse(&cu, v, err, sizeof(err)) != 0) ||
                (strcmp(a, "--up") != 0 && fault_parse(&cd, v, err, sizeof(err)) != 0)) {
                die("%s", err);
            }
        } else {
            usage();
        }
    }
    if (port < 0 || port > 65535 || target == NULL) {
        usage();
    }
    signal(SIGPIPE, SIG_IGN);
    lfd = listen_on(port, &bound);
    if (port_file != NULL) {
        FILE *f = fopen(port_file, "w");

        if (f == NULL || fprintf(f, "%d\n", bound) < 0 || fclose(f) != 0) {
            die("cannot write %s", port_file);
        }
    }
    fprintf(stderr, "faultproxy: listening on 127.0.0.1:%d, target %s, seed %llu\n", bound,
            target, seed);
    for (unsigned conn = 0;; conn++) {
        int c = accept(lfd, NULL, NULL), t, one = 1;

        if (c < 0) {
            if (errno == EINTR) {
                continue;
            }
            die("accept: %s", strerror(errno));
        }
        setsockopt(c, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
        t = connect_to(target);
        if (t < 0) {
            close(c);
            if (once) {
                return 1;
            }
            continue;
        }
        /* Non-blocking: a receiver that stops reading must never block the relay. */
        fcntl(c, F_SETFL, fcntl(c, F_GETFL) | O_NONBLOCK);
        fcntl(t, F_SETFL, fcntl(t, F_GETFL) | O_NONBLOCK);
        memset(&up, 0, sizeof(up));
        memset(&down, 0, sizeof(down));
        up.name = "up (client to target)";
        up.from = c;
        up.to = t;
        down.name = "down (target to client)";
        down.from = t;
        down.to = c;
        /* Each connection gets its own streams, reproducible from the seed. */
        fault_init(&up.ch, &cu, seed + 2ull * conn, 0);
        fault_init(&down.ch, &cd, seed + 2ull * conn, 1);
        relay(&up, &down);
        report(&up);
        report(&down);
        close(c);
        close(t);
        if (once) {
            return 0;
        }
    }
}
