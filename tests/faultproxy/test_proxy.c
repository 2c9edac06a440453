/*
 * tests/faultproxy/test_proxy.c - loopback tests of the faultproxy program itself: a target
 * server and a client in this process, the real $HOSTBUILD/faultproxy between them.
 *   - no faults: 256 KiB up and 64 KiB down arrive byte for byte;
 *   - drop=1e-2 up only: the upstream length loses 1% +-0.1% (5 sd), downstream intact;
 *   - ber=1e-3 both ways: lengths kept, the differing bits are 1e-3 of all +-10% (4.5 sd);
 *   - stall=1,stall_ms=20: everything still arrives intact (held, not lost), within 10 s.
 * Every wait is bounded (poll with deadlines); a hung proxy fails the test, it does not hang it.
 */
#include <errno.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include "tests/target/check.h"
#include "tests/target/rng.h"


#define UP_N   (256u * 1024u)
#define DOWN_N (64u * 1024u)

static uint8_t up_tx[UP_N], up_rx[2 * UP_N], down_tx[DOWN_N], down_rx[2 * DOWN_N];

static double
now_s(void)
{
    struct timespec ts;

    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + ts.tv_nsec * 1e-9;
}

static int
listener(int *port)
{
    struct sockaddr_in a;
    socklen_t al = sizeof(a);
    int fd = socket(AF_INET, SOCK_STREAM, 0);

    memset(&a, 0, sizeof(a));
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (fd < 0 || bind(fd, (struct sockaddr *)&a, sizeof(a)) != 0 || listen(fd, 1) != 0 ||
        getsockname(fd, (struct sockaddr *)&a, &al) != 0) {
        perror("test_proxy: listen");
        exit(1);
    }
    *port = ntohs(a.sin_port);
    return fd;
}

static int
dial(int port)
{
    struct sockaddr_in a;
    int fd = socket(AF_INET, SOCK_STREAM, 0);

    memset(&a, 0, sizeof(a));
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    a.sin_port = htons((uint16_t)port);
    if (fd >= 0 && connect(fd, (struct sockaddr *)&a, sizeof(a)) == 0) {
        return fd;
    }
    if (fd >= 0) {
        close(fd);
    }
    return -1;
}

/* Starts the proxy; returns its pid and sets *pport once it listens (bounded wait). */
static pid_t
start_proxy(int target, const char *up, const char *down, int *pport)
{
    char portfile[64], tgt[32], bin[512];
    const char *hb = getenv("HOSTBUILD");
    double end = now_s() + 5.0;
    pid_t pid;

    snprintf(bin, sizeof(bin), "%s/faultproxy", hb != NULL ? hb : "build/host");
    snprintf(portfile, sizeof(portfile), "/tmp/test_proxy.%d.port", (int)getpid());
    snprintf(tgt, sizeof(tgt), "127.0.0.1:%d", target);
    unlink(portfile);
    pid = fork();
    if (pid == 0) {
        execl(bin, bin, "--listen", "0", "--connect", tgt, "--seed", "3", "--once",
              "--port-file", portfile, "--up", up, "--down", down, (char *)NULL);
        perror("test_proxy: exec faultproxy");
        _exit(127);
    }
    *pport = -1;
    while (now_s() < end && *pport < 0) {
        FILE *f = fopen(portfile, "r");

        if (f == NULL || fscanf(f, "%d", pport) != 1) {
            *pport = -1;
        }
        if (f != NULL) {
            fclose(f);
        }
        usleep(10000);
    }
    unlink(portfile);
    return pid;
}

/* Sends both streams, half-closes, and collects what arrives at each end. */
static void
exchange(int client, int server, size_t *up_got, size_t *down_got, double limit_s)
{
    size_t up_sent = 0, down_sent = 0;
    int up_open = 1, down_open = 1, c_wr = 1, s_wr = 1;
    double end = now_s() + limit_s;

    *up_got = *down_got = 0;
    while ((up_open || down_open) && now_s() < end) {
        struct pollfd p[2] = {{client, POLLIN, 0}, {server, POLLIN, 0}};
        ssize_t r;

        if (c_wr) {
            p[0].events |= POLLOUT;
        }
        if (s_wr) {
            p[1].events |= POLLOUT;
        }
        if (poll(p, 2, 100) < 0) {
            break;
        }
        if (c_wr && (p[0].revents & POLLOUT)) {
            r = write(client, up_tx + up_sent, UP_N - up_sent < 8192 ? UP_N - up_sent : 8192);
            up_sent += r > 0 ? (size_t)r : 0;
            if (up_sent == UP_N) {
                c_wr = 0;
            }
        }
        if (s_wr && (p[1].revents & POLLOUT)) {
            r = write(server, down_tx + down_sent,
                      DOWN_N - down_sent < 8192 ? DOWN_N - down_sent : 8192);
            down_sent += r > 0 ? (size_t)r : 0;
            if (down_sent == DOWN_N) {
                s_wr = 0;
            }
        }
        if (p[1].revents & (POLLIN | POLLHUP)) {
            r = read(server, up_rx + *up_got, sizeof(up_rx) - *up_got);
            if (r <= 0) {
                up_open = 0;
            } else {
                *up_got += (size_t)r;
            }
        }
        if (p[0].revents & (POLLIN | POLLHUP)) {
            r = read(client, down_rx + *down_got, sizeof(down_rx) - *down_got);
            if (r <= 0) {
                down_open = 0;
            } else {
                *down_got += (size_t)r;
            }
        }
        /* Everything sent and (nearly) everything in: wait a little for stragglers, then end. */
        if (!c_wr && !s_wr && *up_got >= UP_N * 98 / 100 && *down_got >= DOWN_N * 98 / 100 &&
            end > now_s() + 0.3) {
            end = now_s() + 0.3;
        }
    }
}

static uint64_t
bitdiff(const uint8_t *a, const uint8_t *b, size_t n)
{
    uint64_t d = 0;

    for (size_t i = 0; i < n; i++) {
        d += (uint64_t)__builtin_popcount(a[i] ^ b[i]);
    }
    return d;
}

struct result {
    size_t up, down;
    int proxy_status;
    int ok;
};

static struct result
run(const char *up, const char *down, double limit_s)
{
    struct result res = {0, 0, -1, 0};
    int tport, pport, lfd = listener(&tport), client, server;
    pid_t pid = start_proxy(tport, up, down, &pport);
    struct pollfd p = {lfd, POLLIN, 0};

    if (pport < 0 || (client = dial(pport)) < 0 || poll(&p, 1, 5000) != 1 ||
        (server = accept(lfd, NULL, NULL)) < 0) {
        printf("     the proxy did not start or connect (%s / %s)\n", up, down);
        kill(pid, SIGKILL);
        waitpid(pid, NULL, 0);
        close(lfd);
        return res;
    }
    exchange(client, server, &res.up, &res.down, limit_s);
    close(client);
    close(server);
    close(lfd);
    for (int i = 0; i < 300 && waitpid(pid, &res.proxy_status, WNOHANG) == 0; i++) {
        usleep(10000);
    }
    if (waitpid(pid, NULL, WNOHANG) == 0) {
        kill(pid, SIGKILL);
        waitpid(pid, NULL, 0);
        res.proxy_status = -1;
    }
    res.ok = 1;
    return res;
}

int
main(void)
{
    struct result r;
    struct rng rnd;
    uint64_t d;

    rng_seed(&rnd, 99);
    for (size_t i = 0; i < UP_N; i++) {
        uint64_t x = rng_next(&rnd);

        up_tx[i] = (uint8_t)(x >> 56);
        if (i < DOWN_N) {
            down_tx[i] = (uint8_t)(x >> 48);
        }
    }
    signal(SIGPIPE, SIG_IGN);

    r = run("ber=0", "ber=0", 10.0);
    CHECK(r.ok && r.up == UP_N && memcmp(up_rx, up_tx, UP_N) == 0 && r.down == DOWN_N &&
              memcmp(down_rx, down_tx, DOWN_N) == 0,
          "no faults: %zu/%u bytes up and %zu/%u down arrive unchanged", r.up, UP_N, r.down,
          DOWN_N);
    CHECK(r.ok && WIFEXITED(r.proxy_status) && WEXITSTATUS(r.proxy_status) == 0,
          "--once: the proxy exits 0 when the client leaves");

    r = run("drop=1e-2", "ber=0", 10.0);
    CHECK(r.ok && r.up >= UP_N * 989 / 1000 && r.up <= UP_N * 991 / 1000,
          "drop 1e-2 up: %zu of %u bytes arrive (expected 99%% +-0.1%%)", r.up, UP_N);
    CHECK(r.ok && r.down == DOWN_N && memcmp(down_rx, down_tx, DOWN_N) == 0,
          "drop 1e-2 up only: the downstream is untouched");

    r = run("ber=1e-3", "ber=1e-3", 10.0);
    d = r.ok && r.up == UP_N && r.down == DOWN_N
            ? bitdiff(up_rx, up_tx, UP_N) + bitdiff(down_rx, down_tx, DOWN_N)
            : 0;
    CHECK(r.ok && r.up == UP_N && r.down == DOWN_N &&
              d >= 0.9e-3 * 8 * (UP_N + DOWN_N) && d <= 1.1e-3 * 8 * (UP_N + DOWN_N),
          "BER 1e-3 both ways: lengths kept, %llu bits differ (expected %.0f +-10%%)",
          (unsigned long long)d, 1e-3 * 8 * (UP_N + DOWN_N));

    r = run("stall=1,stall_ms=20", "stall=1,stall_ms=20", 10.0);
    CHECK(r.ok && r.up == UP_N && memcmp(up_rx, up_tx, UP_N) == 0 && r.down == DOWN_N &&
              memcmp(down_rx, down_tx, DOWN_N) == 0,
          "a stall on every chunk: everything arrives unchanged (%zu up, %zu down)", r.up,
          r.down);

    return check_done();
}
