/*
 * tests/jtag/jtag_model.c: a remote_bitbang server (OpenOCD's `adapter driver remote_bitbang`)
 * that is a board's FPGA TAP (tap.h) with a RISC-V Debug Module 0.13 (dm.h) over a RAM image.
 *
 * It serves one OpenOCD session on a UNIX socket, then writes what a test checks: the RAM
 * image (--dump) and a key=value summary (--stats: the pc the hart was started at, resume and
 * reset counts, bus accesses). Protocol (OpenOCD doc/manual/jtag/drivers/remote_bitbang.txt):
 * '0'..'7' set TCK/TMS/TDI (bit 2/1/0), 'R' reads TDO (answer '0'/'1'), 'r'..'u' set TRST/SRST,
 * 'B'/'b' blink, 'Q' quit. Every wait is bounded by --timeout seconds.
 *
 * --tap none models a cable with nothing behind it (TDO pulled high), for the "no target" test.
 *
 * --xvc PORTFILE serves the same TAP as a Xilinx Virtual Cable (XVC 1.0: "getinfo:",
 * "settck:<u32>", "shift:<u32 bits><tms bytes><tdi bytes>" answered with the tdo bytes) on a
 * TCP port of 127.0.0.1 that it writes to PORTFILE: openFPGALoader's `-c xvc-client` drives it,
 * and --cfg-dump writes the configuration stream the XC7 TAP received (tap.h).
 */
#include <arpa/inet.h>
#include <errno.h>
#include <netinet/in.h>
#include <poll.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include "tests/jtag/dm.h"
#include "tests/jtag/tap.h"

#define MISA_RV32IM 0x40001100u /* MXL 1 (32-bit), I, M */

struct options {
    const char *socket_path, *dump_path, *stats_path, *xvc_portfile, *cfg_dump_path;
    struct tap_config tap;
    bool no_tap;
    struct dm_config dm;
    int timeout_s;
};

static void
usage(void)
{
    fprintf(stderr,
            "usage: jtag_model (--socket PATH | --xvc PORTFILE) --tap xc7|ecp5|none [--idcode X]\n"
            "                  [--no-dm] --ram BASE:SIZE [--reset-vector X] [--misa X]\n"
            "                  [--corrupt ADDR] [--dump FILE] [--stats FILE] [--cfg-dump FILE]\n"
            "                  [--timeout SECONDS]\n");
}

/* A number up to 2^32 - 1 ending at the string's end or at stop (e.g. ':'). 0 or -1. */
static int
parse_u32_until(const char *s, char stop, uint32_t *v)
{
    char *end;
    unsigned long long x;

    if (*s == '-') {
        return -1;
    }
    errno = 0;
    x = strtoull(s, &end, 0);
    if (errno || end == s || (*end != '\0' && *end != stop) || x > 0xffffffffull) {
        return -1;
    }
    *v = (uint32_t)x;
    return 0;
}

static int
parse_u32(const char *s, uint32_t *v)
{
    return parse_u32_until(s, '\0', v);
}

static int
parse_args(int argc, char **argv, struct options *o)
{
    memset(o, 0, sizeof(*o));
    o->tap.kind = TAP_XC7;
    o->tap.idcode = 0x0362d093u; /* XC7A35T */
    o->dm.misa = MISA_RV32IM;
    o->timeout_s = 60;
    bool have_tap = false, have_ram = false, have_rv = false;

    for (int i = 1; i < argc; i++) {
        const char *a = argv[i];
        const char *v = i + 1 < argc ? argv[i + 1] : NULL;
        int bad = 0;

        if (!strcmp(a, "--no-dm")) {
            o->tap.no_dm = true;
            continue;
        }
        if (!v) {
            fprintf(stderr, "jtag_model: %s needs a value\n", a);
            return -1;
        }
        i++;
        if (!strcmp(a, "--socket")) {
            o->socket_path = v;
        } else if (!strcmp(a, "--xvc")) {
            o->xvc_portfile = v;
        } else if (!strcmp(a, "--cfg-dump")) {
            o->cfg_dump_path = v;
        } else if (!strcmp(a, "--dump")) {
            o->dump_path = v;
        } else if (!strcmp(a, "--stats")) {
            o->stats_path = v;
        } else if (!strcmp(a, "--tap")) {
            have_tap = true;
            if (!strcmp(v, "xc7")) {
                o->tap.kind = TAP_XC7;
            } else if (!strcmp(v, "ecp5")) {
                o->tap.kind = TAP_ECP5;
                o->tap.idcode = 0x41113043u; /* LFE5U-85F */
            } else if (!strcmp(v, "none")) {
                o->no_tap = true;
            } else {
                bad = 1;
            }
        } else if (!strcmp(a, "--idcode")) {
            bad = parse_u32(v, &o->tap.idcode);
        } else if (!strcmp(a, "--ram")) {
            const char *colon = strchr(v, ':');
            have_ram = true;
            bad = !colon || parse_u32_until(v, ':', &o->dm.ram_base) ||
                  parse_u32(colon + 1, &o->dm.ram_size) ||
                  o->dm.ram_size == 0 || o->dm.ram_size % 4 || o->dm.ram_size > (256u << 20) ||
                  o->dm.ram_base > 0xffffffffu - (o->dm.ram_size - 1u);
        } else if (!strcmp(a, "--reset-vector")) {
            have_rv = true;
            bad = parse_u32(v, &o->dm.reset_vector);
        } else if (!strcmp(a, "--misa")) {
            bad = parse_u32(v, &o->dm.misa);
        } else if (!strcmp(a, "--corrupt")) {
            o->dm.corrupt = true;
            bad = parse_u32(v, &o->dm.corrupt_addr) || o->dm.corrupt_addr % 4;
        } else if (!strcmp(a, "--timeout")) {
            uint32_t t;
            bad = parse_u32(v, &t) || t == 0 || t > 3600;
            o->timeout_s = (int)t;
        } else {
            fprintf(stderr, "jtag_model: unknown option %s\n", a);
            return -1;
        }
        if (bad) {
            fprintf(stderr, "jtag_model: bad value for %s: %s\n", a, v);
            return -1;
        }
    }
    if (!o->socket_path == !o->xvc_portfile || !have_tap || !have_ram) {
        fprintf(stderr, "jtag_model: one of --socket and --xvc, and --tap and --ram, are required\n");
        return -1;
    }
    if (!have_rv) {
        o->dm.reset_vector = o->dm.ram_base;
    }
    return 0;
}

/* Listens on a temporary name and renames it into place, so the path appears only once a
 * connect() can succeed: the test waits for the path, never for a fixed time. */
static int
listen_unix(const char *path)
{
    struct sockaddr_un sa;
    char tmp[sizeof(sa.sun_path)];
    int fd;

    if (strlen(path) + 5 > sizeof(sa.sun_path)) {
        fprintf(stderr, "jtag_model: socket path too long: %s\n", path);
        return -1;
    }
    snprintf(tmp, sizeof(tmp), "%s.tmp", path);
    unlink(tmp);
    fd = socket(AF_UNIX, SOCK_STREAM, 0);
    if (fd < 0) {
        perror("jtag_model: socket");
        return -1;
    }
    memset(&sa, 0, sizeof(sa));
    sa.sun_family = AF_UNIX;
    memcpy(sa.sun_path, tmp, strlen(tmp) + 1);
    if (bind(fd, (struct sockaddr *)&sa, sizeof(sa)) < 0 || listen(fd, 1) < 0 ||
        rename(tmp, path) < 0) {
        perror("jtag_model: bind/listen");
        close(fd);
        return -1;
    }
    return fd;
}

/* A TCP listener on 127.0.0.1 at a free port, written to portfile (renamed into place). */
static int
listen_xvc(const char *portfile)
{
    struct sockaddr_in sa;
    socklen_t len = sizeof(sa);
    char tmp[4096];
    FILE *f;
    int fd = socket(AF_INET, SOCK_STREAM, 0);

    if (fd < 0) {
        perror("jtag_model: socket");
        return -1;
    }
    memset(&sa, 0, sizeof(sa));
    sa.sin_family = AF_INET;
    sa.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (bind(fd, (struct sockaddr *)&sa, sizeof(sa)) < 0 || listen(fd, 1) < 0 ||
        getsockname(fd, (struct sockaddr *)&sa, &len) < 0) {
        perror("jtag_model: bind/listen");
        close(fd);
        return -1;
    }
    snprintf(tmp, sizeof(tmp), "%s.tmp", portfile);
    f = fopen(tmp, "w");
    if (!f || fprintf(f, "%u\n", (unsigned)ntohs(sa.sin_port)) < 0 || fclose(f) ||
        rename(tmp, portfile) < 0) {
        fprintf(stderr, "jtag_model: cannot write %s\n", portfile);
        close(fd);
        return -1;
    }
    return fd;
}

static int
wait_readable(int fd, int timeout_s)
{
    struct pollfd p = {.fd = fd, .events = POLLIN};
    int n;

    do {
        n = poll(&p, 1, timeout_s * 1000);
    } while (n < 0 && errno == EINTR);
    return n > 0 ? 0 : -1;
}

static int
write_all(int fd, const char *buf, size_t n)
{
    while (n > 0) {
        ssize_t w = write(fd, buf, n);
        if (w < 0 && errno == EINTR) {
            continue;
        }
        if (w <= 0) {
            return -1;
        }
        buf += w;
        n -= (size_t)w;
    }
    return 0;
}

/* Serves one session. 0 when OpenOCD quit or closed the connection, -1 on a timeout. */
static int
serve(int fd, struct tap *tap, bool no_tap, int timeout_s)
{
    static char in[65536], out[65536];
    int tck = 0;

    for (;;) {
        size_t nout = 0;
        ssize_t n;

        if (wait_readable(fd, timeout_s) < 0) {
            fprintf(stderr, "jtag_model: no data from OpenOCD for %d s\n", timeout_s);
            return -1;
        }
        n = read(fd, in, sizeof(in));
        if (n < 0 && errno == EINTR) {
            continue;
        }
        if (n <= 0) {
            return 0;
        }
        for (ssize_t i = 0; i < n; i++) {
            char c = in[i];
            if (c >= '0' && c <= '7') {
                int v = c - '0';
                int new_tck = (v >> 2) & 1;
                if (!no_tap && new_tck && !tck) {
                    tap_clock(tap, (v >> 1) & 1, v & 1);
                }
                tck = new_tck;
            } else if (c == 'R') {
                /* Nothing on the chain: TDO is pulled high. */
                out[nout++] = (no_tap || tap_tdo(tap)) ? '1' : '0';
            } else if (c >= 'r' && c <= 'u') {
                if (((c - 'r') >> 1) & 1 && !no_tap) {
                    tap_reset(tap); /* TRST asserted */
                }
            } else if (c == 'Q') {
                return write_all(fd, out, nout) < 0 ? -1 : 0;
            }
            /* 'B'/'b' (blink) and anything else: no effect */
            if (nout == sizeof(out)) {
                if (write_all(fd, out, nout) < 0) {
                    return 0;
                }
                nout = 0;
            }
        }
        if (nout && write_all(fd, out, nout) < 0) {
            return 0;
        }
    }
}

/* Reads exactly n bytes: 0, 1 at a clean end of the session, -1 on a timeout or error. */
static int
read_exact(int fd, uint8_t *buf, size_t n, int timeout_s)
{
    size_t got = 0;

    while (got < n) {
        if (wait_readable(fd, timeout_s) < 0) {
            fprintf(stderr, "jtag_model: no data from the XVC client for %d s\n", timeout_s);
            return -1;
        }
        ssize_t r = read(fd, buf + got, n - got);
        if (r < 0 && errno == EINTR) {
            continue;
        }
        if (r <= 0) {
            return got == 0 ? 1 : -1;
        }
        got += (size_t)r;
    }
    return 0;
}

#define XVC_MAX_BYTES 2048u /* the largest vector the server takes, announced by getinfo */

/* Serves one XVC session: 0 at its end, -1 on a protocol error or a timeout. */
static int
serve_xvc(int fd, struct tap *tap, bool no_tap, int timeout_s)
{
    static uint8_t tms[XVC_MAX_BYTES], tdi[XVC_MAX_BYTES], tdo[XVC_MAX_BYTES];
    uint8_t cmd[8];
    int r;

    for (;;) {
        r = read_exact(fd, cmd, 2, timeout_s);
        if (r) {
            return r > 0 ? 0 : -1;
        }
        if (!memcmp(cmd, "ge", 2)) { /* getinfo: */
            static const char info[] = "xvcServer_v1.0:2048\n";
            if (read_exact(fd, cmd, 6, timeout_s) || memcmp(cmd, "tinfo:", 6) ||
                write_all(fd, info, sizeof(info) - 1)) {
                return -1;
            }
        } else if (!memcmp(cmd, "se", 2)) { /* settck:<period> -> the period in effect */
            if (read_exact(fd, cmd, 5, timeout_s) || memcmp(cmd, "ttck:", 5) ||
                read_exact(fd, cmd, 4, timeout_s) || write_all(fd, (char *)cmd, 4)) {
                return -1;
            }
        } else if (!memcmp(cmd, "sh", 2)) { /* shift:<bits><tms><tdi> -> <tdo> */
            if (read_exact(fd, cmd, 4, timeout_s) || memcmp(cmd, "ift:", 4) ||
                read_exact(fd, cmd, 4, timeout_s)) {
                return -1;
            }
            uint32_t bits = (uint32_t)cmd[0] | (uint32_t)cmd[1] << 8 | (uint32_t)cmd[2] << 16 |
                            (uint32_t)cmd[3] << 24;
            size_t n = (bits + 7u) / 8u;
            if (n > XVC_MAX_BYTES) {
                fprintf(stderr, "jtag_model: XVC shift of %u bits is over the %u-byte limit\n",
                        (unsigned)bits, XVC_MAX_BYTES);
                return -1;
            }
            if (read_exact(fd, tms, n, timeout_s) || read_exact(fd, tdi, n, timeout_s)) {
                return -1;
            }
            memset(tdo, 0, n);
            for (uint32_t i = 0; i < bits; i++) {
                tdo[i / 8] |= (uint8_t)((no_tap || tap_tdo(tap)) << (i % 8));
                if (!no_tap) {
                    tap_clock(tap, (tms[i / 8] >> (i % 8)) & 1, (tdi[i / 8] >> (i % 8)) & 1);
                }
            }
            if (write_all(fd, (char *)tdo, n)) {
                return -1;
            }
        } else {
            fprintf(stderr, "jtag_model: unknown XVC command\n");
            return -1;
        }
    }
}

static int
write_outputs(const struct options *o, const struct dm *dm, const struct tap *tap)
{
    if (o->dump_path) {
        FILE *f = fopen(o->dump_path, "wb");
        if (!f || fwrite(dm->ram, 1, dm->cfg.ram_size, f) != dm->cfg.ram_size || fclose(f)) {
            fprintf(stderr, "jtag_model: cannot write %s\n", o->dump_path);
            return -1;
        }
    }
    if (o->cfg_dump_path && tap->cfg_stream) {
        FILE *f = fopen(o->cfg_dump_path, "wb");
        size_t n = (size_t)(tap->cfg_bits / 8 < TAP_CFG_MAX ? tap->cfg_bits / 8 : TAP_CFG_MAX);
        if (!f || fwrite(tap->cfg_stream, 1, n, f) != n || fclose(f)) {
            fprintf(stderr, "jtag_model: cannot write %s\n", o->cfg_dump_path);
            return -1;
        }
    }
    if (o->stats_path) {
        FILE *f = fopen(o->stats_path, "w");
        if (!f) {
            fprintf(stderr, "jtag_model: cannot write %s\n", o->stats_path);
            return -1;
        }
        fprintf(f,
                "ram_base=0x%08x\nram_size=%u\nhalted=%d\nresumes=%u\nresume_pc=0x%08x\n"
                "ndmresets=%u\nsb_writes=%u\nsb_reads=%u\nabstract_cmds=%u\n"
                "abstract_errors=%u\nir_scans=%u\ndr_scans=%u\ncfg_bits=%llu\njprograms=%u\n"
                "done=%d\n",
                dm->cfg.ram_base, dm->cfg.ram_size, dm->halted ? 1 : 0, dm->stats.resumes,
                dm->stats.resume_pc, dm->stats.ndmresets, dm->stats.sb_writes, dm->stats.sb_reads,
                dm->stats.abstract_cmds, dm->stats.abstract_errors, tap->scans_ir, tap->scans_dr,
                (unsigned long long)tap->cfg_bits, tap->jprograms, tap->done ? 1 : 0);
        if (fclose(f)) {
            return -1;
        }
    }
    return 0;
}

int
main(int argc, char **argv)
{
    struct options o;
    static struct dm dm;
    static struct tap tap;
    int lfd, fd, rc;

    if (parse_args(argc, argv, &o) < 0) {
        usage();
        return 2;
    }
    if (dm_init(&dm, &o.dm) < 0) {
        fprintf(stderr, "jtag_model: out of memory for %u bytes of RAM\n", o.dm.ram_size);
        return 1;
    }
    if (tap_init(&tap, &o.tap, &dm) < 0) {
        fprintf(stderr, "jtag_model: out of memory for the configuration buffer\n");
        return 1;
    }
    const char *path = o.socket_path ? o.socket_path : o.xvc_portfile;
    lfd = o.socket_path ? listen_unix(path) : listen_xvc(path);
    if (lfd < 0) {
        return 1;
    }
    if (wait_readable(lfd, o.timeout_s) < 0) {
        fprintf(stderr, "jtag_model: no connection within %d s\n", o.timeout_s);
        unlink(path);
        return 1;
    }
    fd = accept(lfd, NULL, NULL);
    close(lfd);
    unlink(path);
    if (fd < 0) {
        perror("jtag_model: accept");
        return 1;
    }
    rc = o.socket_path ? serve(fd, &tap, o.no_tap, o.timeout_s) : serve_xvc(fd, &tap, o.no_tap, o.timeout_s);
    close(fd);
    if (write_outputs(&o, &dm, &tap) < 0) {
        rc = -1;
    }
    tap_free(&tap);
    dm_free(&dm);
    return rc < 0 ? 1 : 0;
}
