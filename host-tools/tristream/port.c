/*
 * host-tools/tristream/port.c - TCP, termios serial and QEMU transports (see port.h).
 *
 * libserialport is deliberately not used here: its sp_open() refuses ptys (no sysfs device),
 * and a pty is how the serial path is tested against QEMU. It only lists ports (ports.c).
 */
#include "host-tools/tristream/port.h"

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
#include <sys/ioctl.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <termios.h>
#include <time.h>
#include <unistd.h>

#include "host-tools/tristream/serial_rate.h"
#include "host-tools/tristream/tool.h"

#define RUNNER_DEFAULT "boards/qemu-virt/run"

/* The link's timers (RTO floor, delayed ack) scale with the byte time. A TCP chardev has no
 * line rate: the time a frame takes is the emulated firmware's, which under QEMU with
 * trap-and-emulate is milliseconds per batch. A nominal 1 ms per byte (an RTO floor of about
 * half a second) stops retransmissions of frames the firmware simply has not read yet. */
#define TCP_BYTE_TIME_NS 86806u
#define FIRMWARE_DEFAULT "build/qemu-virt/firmware.elf"

static long
now_ms(void)
{
    struct timespec ts;

    clock_gettime(CLOCK_MONOTONIC, &ts);
    return ts.tv_sec * 1000L + ts.tv_nsec / 1000000L;
}

/* One connect attempt within timeout_ms: 0, or the errno of the failure. A name that does
 * not resolve is not a connection failure: *gai gets getaddrinfo's code (else 0). */
static int
tcp_try(const char *host, const char *service, int timeout_ms, int *fdp, int *gai)
{
    struct addrinfo hints, *res, *ai;
    int err = ECONNREFUSED, rc;

    memset(&hints, 0, sizeof(hints));
    hints.ai_socktype = SOCK_STREAM;
    *gai = 0;
    rc = getaddrinfo(host, service, &hints, &res);
    if (rc) {
        if (rc == EAI_SYSTEM) {
            return errno;
        }
        *gai = rc;
        return EHOSTUNREACH;
    }
    for (ai = res; ai; ai = ai->ai_next) {
        int fd = socket(ai->ai_family, ai->ai_socktype | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
        struct pollfd pfd;
        socklen_t len = sizeof(err);
        int one = 1;

        if (fd < 0) {
            err = errno;
            continue;
        }
        if (connect(fd, ai->ai_addr, ai->ai_addrlen) != 0 && errno != EINPROGRESS) {
            err = errno;
            close(fd);
            continue;
        }
        pfd.fd = fd;
        pfd.events = POLLOUT;
        if (poll(&pfd, 1, timeout_ms) != 1) {
            err = ETIMEDOUT;
            close(fd);
            continue;
        }
        if (getsockopt(fd, SOL_SOCKET, SO_ERROR, &err, &len) != 0 || err != 0) {
            close(fd);
            continue;
        }
        setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof(one));
        freeaddrinfo(res);
        *fdp = fd;
        return 0;
    }
    freeaddrinfo(res);
    return err;
}

static int
open_tcp(const char *arg, struct port *p)
{
    char host[128];
    const char *colon = strrchr(arg, ':');
    int err, gai;

    if (!colon || colon == arg || colon[1] == '\0' || (size_t)(colon - arg) >= sizeof(host)) {
        return tool_error(EXIT_USAGE, "tcp:%s: expected tcp:HOST:PORT", arg);
    }
    memcpy(host, arg, (size_t)(colon - arg));
    host[colon - arg] = '\0';
    err = tcp_try(host, colon + 1, PORT_CONNECT_MS, &p->fd, &gai);
    if (gai) {
        return tool_error(EXIT_LINK, "tcp:%s: cannot resolve host '%s' or port '%s': %s", arg,
                          host, colon + 1, gai_strerror(gai));
    }
    if (err) {
        return tool_error(EXIT_LINK, "tcp:%s: cannot connect: %s%s", arg, strerror(err),
                          err == ECONNREFUSED ? " (nothing listening on that port?)" : "");
    }
    p->byte_time_ns = TCP_BYTE_TIME_NS;
    return 0;
}

static speed_t
baud_code(unsigned long baud)
{
    static const struct {
        unsigned long baud;
        speed_t code;
    } tab[] = {
        {9600, B9600},       {19200, B19200},     {38400, B38400},     {57600, B57600},
        {115200, B115200},   {230400, B230400},   {460800, B460800},   {500000, B500000},
        {921600, B921600},   {1000000, B1000000}, {1500000, B1500000}, {2000000, B2000000},
        {3000000, B3000000}, {4000000, B4000000},
    };
    size_t i;

    for (i = 0; i < sizeof(tab) / sizeof(tab[0]); i++) {
        if (tab[i].baud == baud) {
            return tab[i].code;
        }
    }
    return 0;
}

static int
open_serial(const char *arg, struct port *p)
{
    char dev[128];
    const char *at = strrchr(arg, '@');
    unsigned long baud = PORT_DEFAULT_BAUD;
    size_t n = at ? (size_t)(at - arg) : strlen(arg);
    struct termios tio;
    speed_t code;
    char *end;

    if (n == 0 || n >= sizeof(dev)) {
        return tool_error(EXIT_USAGE, "serial:%s: expected serial:DEVICE[@BAUD]", arg);
    }
    memcpy(dev, arg, n);
    dev[n] = '\0';
    if (at) {
        errno = 0;
        baud = strtoul(at + 1, &end, 10);
        if (errno || end == at + 1 || *end) {
            return tool_error(EXIT_USAGE, "serial:%s: bad baud rate '%s'", arg, at + 1);
        }
    }
    if (baud < 1200 || baud > PORT_MAX_BAUD) {
        return tool_error(EXIT_USAGE, "serial:%s: unsupported baud rate %lu (1200 to %u)", arg,
                          baud, PORT_MAX_BAUD);
    }
    p->want_baud = at ? (uint32_t)baud : 0;
    /* Open at the boot rate; @BAUD is reached by the session's switch (port.h). */
    baud = PORT_DEFAULT_BAUD;
    code = baud_code(baud);
    p->fd = open(dev, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
    if (p->fd < 0) {
        return tool_error(EXIT_LINK, "%s: cannot open: %s", dev, strerror(errno));
    }
    if (!isatty(p->fd) || tcgetattr(p->fd, &tio) != 0) {
        close(p->fd);
        p->fd = -1;
        return tool_error(EXIT_LINK, "%s: not a serial port or terminal", dev);
    }
    /* Raw 8N1, no flow control (the link's credits do flow control), non-blocking reads. */
    cfmakeraw(&tio);
    tio.c_cflag &= ~(tcflag_t)(CSTOPB | PARENB | CRTSCTS);
    tio.c_cflag |= CLOCAL | CREAD | CS8;
    tio.c_iflag &= ~(tcflag_t)(IXON | IXOFF | IXANY);
    tio.c_cc[VMIN] = 0;
    tio.c_cc[VTIME] = 0;
    cfsetispeed(&tio, code);
    cfsetospeed(&tio, code);
    if (tcsetattr(p->fd, TCSANOW, &tio) != 0) {
        int e = errno;

        close(p->fd);
        p->fd = -1;
        return tool_error(EXIT_LINK, "%s: cannot configure: %s", dev, strerror(e));
    }
    tcflush(p->fd, TCIOFLUSH);
    /* 8N1: ten bit times per byte. */
    p->byte_time_ns = (uint32_t)(10000000000ull / baud);
    p->baud = (uint32_t)baud;
    return 0;
}

int
port_set_baud(struct port *p, uint32_t baud)
{
    long deadline = now_ms() + 500;
    int queued = 0, err;

    /* What we wrote (our last ack of CONFIG_ACK) goes out at the old rate: 500 ms holds a
     * 4 KiB driver buffer at 115200. */
    while (ioctl(p->fd, TIOCOUTQ, &queued) == 0 && queued > 0 && now_ms() < deadline) {
        usleep(1000);
    }
    err = serial_set_rate(p->fd, baud);
    if (err) {
        return tool_error(EXIT_LINK, "%s: cannot set %lu baud: %s", p->name,
                          (unsigned long)baud, strerror(err));
    }
    p->baud = baud;
    p->byte_time_ns = (uint32_t)(10000000000ull / baud);
    return 0;
}

static int
free_tcp_port(void)
{
    struct sockaddr_in a;
    socklen_t len = sizeof(a);
    int fd = socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0), port = -1;

    if (fd < 0) {
        return -1;
    }
    memset(&a, 0, sizeof(a));
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    if (bind(fd, (struct sockaddr *)&a, sizeof(a)) == 0 &&
        getsockname(fd, (struct sockaddr *)&a, &len) == 0) {
        port = ntohs(a.sin_port);
    }
    close(fd);
    return port;
}

static void
show_qemu_log(const struct port *p)
{
    char line[256];
    FILE *f = fopen(p->qemu_log, "r");
    int n = 0;

    if (!f) {
        return;
    }
    while (n < 8 && fgets(line, sizeof(line), f)) {
        fprintf(stderr, "  qemu: %s", line);
        n++;
    }
    fclose(f);
}

/* The QEMU child must not outlive us (it holds a core and its TCP port). Normal exits stop it
 * in port_close; SIGINT/SIGTERM/SIGHUP stop it here and then end us as the signal would; the
 * child's parent-death signal covers SIGKILL and crashes. tests/tristream/link.sh checks all. */
static volatile pid_t qemu_child;
static char qemu_child_log[64];
static const int stop_signals[] = {SIGINT, SIGTERM, SIGHUP};
static struct sigaction stop_saved[3];

static void
on_stop_signal(int sig)
{
    if (qemu_child > 0) {
        kill(qemu_child, SIGTERM);
    }
    if (qemu_child_log[0]) {
        unlink(qemu_child_log);
    }
    signal(sig, SIG_DFL);
    raise(sig);
}

static void
watch_child(pid_t pid, const char *log)
{
    struct sigaction sa;
    size_t i;

    snprintf(qemu_child_log, sizeof(qemu_child_log), "%s", log);
    qemu_child = pid;
    memset(&sa, 0, sizeof(sa));
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    for (i = 0; i < sizeof(stop_signals) / sizeof(stop_signals[0]); i++) {
        sigaction(stop_signals[i], NULL, &stop_saved[i]);
        /* An ignored signal stays ignored (nohup; SIGINT of a shell's background job). */
        if (stop_saved[i].sa_handler != SIG_IGN) {
            sigaction(stop_signals[i], &sa, NULL);
        }
    }
}

static void
unwatch_child(void)
{
    size_t i;

    if (qemu_child <= 0) {
        return;
    }
    for (i = 0; i < sizeof(stop_signals) / sizeof(stop_signals[0]); i++) {
        sigaction(stop_signals[i], &stop_saved[i], NULL);
    }
    qemu_child = 0;
    qemu_child_log[0] = '\0';
}

static int
open_qemu(const struct port_opts *o, struct port *p)
{
    const char *fw = o->firmware ? o->firmware : FIRMWARE_DEFAULT;
    const char *runner = o->runner ? o->runner : RUNNER_DEFAULT;
    char serial[96], service[16];
    struct stat st;
    long deadline;
    int port, logfd, err = ECONNREFUSED, status, gai;
    pid_t parent;

    if (stat(fw, &st) != 0 || !S_ISREG(st.st_mode)) {
        return tool_error(EXIT_LINK, "qemu: firmware %s not found (build it with `make`, or "
                          "pass --firmware FILE)", fw);
    }
    if (access(runner, X_OK) != 0) {
        return tool_error(EXIT_LINK, "qemu: QEMU runner %s not found (run from the repository "
                          "root, or pass --runner FILE)", runner);
    }
    port = free_tcp_port();
    if (port < 0) {
        return tool_error(EXIT_LINK, "qemu: no free TCP port: %s", strerror(errno));
    }
    snprintf(serial, sizeof(serial), "tcp:127.0.0.1:%d,server=on,wait=on", port);
    snprintf(service, sizeof(service), "%d", port);
    snprintf(p->qemu_log, sizeof(p->qemu_log), "/tmp/tristream-qemu-XXXXXX");
    logfd = mkstemp(p->qemu_log);
    if (logfd < 0) {
        return tool_error(EXIT_INTERNAL, "qemu: cannot create a log file: %s", strerror(errno));
    }
    parent = getpid();
    p->qemu_pid = fork();
    if (p->qemu_pid < 0) {
        close(logfd);
        return tool_error(EXIT_INTERNAL, "qemu: fork: %s", strerror(errno));
    }
    if (p->qemu_pid == 0) {
        /* The board's own runner owns the QEMU command line (machine, memory, -icount
         * shift=0 for exact instruction counts); we only choose the UART. The guest starts
         * once we connect (wait=on), so no ANNOUNCE is missed. */
        int nul = open("/dev/null", O_RDONLY);

        /* Die with us, whatever ends us (kept across the runner's exec of QEMU); if we are
         * already gone, do not start. */
        if (prctl(PR_SET_PDEATHSIG, SIGTERM) != 0 || getppid() != parent) {
            _exit(127);
        }
        dup2(nul, 0);
        dup2(logfd, 1);
        dup2(logfd, 2);
        setenv("QEMU_SERIAL", serial, 1);
        execl(runner, runner, fw, (char *)NULL);
        fprintf(stderr, "cannot run %s: %s\n", runner, strerror(errno));
        _exit(127);
    }
    close(logfd);
    watch_child(p->qemu_pid, p->qemu_log);
    snprintf(p->name, sizeof(p->name), "qemu (%s, tcp:127.0.0.1:%d)", fw, port);
    deadline = now_ms() + PORT_CONNECT_MS;
    while (now_ms() < deadline) {
        if (waitpid(p->qemu_pid, &status, WNOHANG) == p->qemu_pid) {
            p->qemu_pid = 0;
            unwatch_child();
            tool_error(EXIT_LINK, "qemu: %s exited before accepting the connection", runner);
            show_qemu_log(p);
            return EXIT_LINK;
        }
        err = tcp_try("127.0.0.1", service, 500, &p->fd, &gai);
        if (err == 0) {
            p->byte_time_ns = TCP_BYTE_TIME_NS;
            return 0;
        }
        usleep(20000);
    }
    tool_error(EXIT_LINK, "qemu: no connection to the emulator within %d ms: %s",
               PORT_CONNECT_MS, strerror(err));
    show_qemu_log(p);
    return EXIT_LINK;
}

int
port_open(const char *spec, const struct port_opts *o, struct port *p)
{
    int rc;

    memset(p, 0, sizeof(*p));
    p->fd = -1;
    snprintf(p->name, sizeof(p->name), "%s", spec);
    snprintf(p->spec, sizeof(p->spec), "%s", spec);
    if (strncmp(spec, "tcp:", 4) == 0) {
        rc = open_tcp(spec + 4, p);
    } else if (strncmp(spec, "serial:", 7) == 0) {
        rc = open_serial(spec + 7, p);
    } else if (strcmp(spec, "qemu") == 0) {
        rc = open_qemu(o, p);
    } else {
        rc = tool_error(EXIT_USAGE,
                        "unknown port '%s' (expected tcp:HOST:PORT, serial:DEVICE[@BAUD] or "
                        "qemu)", spec);
    }
    if (rc) {
        port_close(p);
    }
    return rc;
}

/* Errors that mean the other end went away rather than a fault of ours. */
static int
lost_errno(int e)
{
    return e == ECONNRESET || e == EPIPE || e == EIO || e == ENXIO || e == ENODEV;
}

int
port_reopen(struct port *p)
{
    int fd = -1;

    if (strncmp(p->spec, "tcp:", 4) == 0) {
        const char *arg = p->spec + 4, *colon = strrchr(arg, ':');
        char host[128];
        int gai;

        if (!colon || (size_t)(colon - arg) >= sizeof(host)) {
            return -1;
        }
        memcpy(host, arg, (size_t)(colon - arg));
        host[colon - arg] = '\0';
        if (tcp_try(host, colon + 1, 500, &fd, &gai) != 0) {
            return -1;
        }
    } else if (strncmp(p->spec, "serial:", 7) == 0) {
        char dev[128];
        const char *at = strrchr(p->spec + 7, '@');
        size_t n = at ? (size_t)(at - (p->spec + 7)) : strlen(p->spec + 7);
        struct port q;

        if (n >= sizeof(dev)) {
            return -1;
        }
        memcpy(dev, p->spec + 7, n);
        dev[n] = '\0';
        fd = open(dev, O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
        if (fd < 0) {
            return -1; /* not back yet */
        }
        close(fd);
        memset(&q, 0, sizeof(q));
        if (open_serial(p->spec + 7, &q) != 0) {
            return -1;
        }
        fd = q.fd;
        p->baud = q.baud; /* a replugged bridge's device boots at its start rate again */
        p->byte_time_ns = q.byte_time_ns;
    } else {
        return -1;
    }
    if (p->fd >= 0) {
        close(p->fd);
    }
    p->fd = fd;
    p->lost = 0;
    return 0;
}

ssize_t
port_read(struct port *p, uint8_t *buf, size_t cap, int timeout_ms)
{
    struct pollfd pfd = {p->fd, POLLIN, 0};
    ssize_t n;
    int rc;

    rc = poll(&pfd, 1, timeout_ms);
    if (rc < 0) {
        if (errno == EINTR) {
            return 0;
        }
        tool_error(EXIT_LINK, "%s: poll: %s", p->name, strerror(errno));
        return -1;
    }
    if (rc == 0) {
        return 0;
    }
    n = read(p->fd, buf, cap);
    if (n < 0 && (errno == EAGAIN || errno == EINTR)) {
        return 0;
    }
    if (n < 0 && !lost_errno(errno)) {
        tool_error(EXIT_LINK, "%s: read: %s", p->name, strerror(errno));
        return -1;
    }
    if (n <= 0) {
        p->lost = 1; /* end of file: the peer closed; EIO/ENXIO: the device is gone */
        return -1;
    }
    return n;
}

int
port_write(struct port *p, const uint8_t *buf, size_t n, int timeout_ms)
{
    long deadline = now_ms() + timeout_ms;

    while (n > 0) {
        struct pollfd pfd = {p->fd, POLLOUT, 0};
        long left = deadline - now_ms();
        ssize_t w;

        if (left <= 0) {
            tool_error(EXIT_LINK, "%s: write timed out (the device does not read)", p->name);
            return -1;
        }
        if (poll(&pfd, 1, (int)left) <= 0) {
            continue;
        }
        w = write(p->fd, buf, n);
        if (w < 0 && (errno == EAGAIN || errno == EINTR)) {
            continue;
        }
        if (w < 0 && lost_errno(errno)) {
            p->lost = 1; /* a hang-up seen by a write first (the link sends HELLO twice) */
            return -1;
        }
        if (w <= 0) {
            tool_error(EXIT_LINK, "%s: write: %s", p->name, strerror(errno));
            return -1;
        }
        buf += w;
        n -= (size_t)w;
    }
    return 0;
}

int
port_alive(struct port *p)
{
    int status;

    if (p->qemu_pid > 0 && waitpid(p->qemu_pid, &status, WNOHANG) == p->qemu_pid) {
        p->qemu_pid = 0;
        unwatch_child(); /* reaped: its pid may be reused */
        return 0;
    }
    return 1;
}

void
port_close(struct port *p)
{
    int i, status;

    if (p->fd >= 0) {
        close(p->fd);
        p->fd = -1;
    }
    if (p->qemu_pid > 0) {
        kill(p->qemu_pid, SIGTERM);
        for (i = 0; i < 100 && waitpid(p->qemu_pid, &status, WNOHANG) == 0; i++) {
            usleep(20000);
        }
        if (i == 100) {
            kill(p->qemu_pid, SIGKILL);
            waitpid(p->qemu_pid, &status, 0);
        }
        p->qemu_pid = 0;
    }
    unwatch_child();
    if (p->qemu_log[0]) {
        unlink(p->qemu_log);
        p->qemu_log[0] = '\0';
    }
}
