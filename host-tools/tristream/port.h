/*
 * host-tools/tristream/port.h - byte transports to the device: TCP (QEMU's chardev), serial
 * devices through POSIX termios (USB-UART bridges, CDC-ACM, ptys) and a QEMU child process.
 *
 * PORT syntax (docs/DESIGN.md section 10):
 *   tcp:HOST:PORT            connect to HOST:PORT (QEMU -serial tcp:...,server=on)
 *   serial:DEVICE[@BAUD]     open DEVICE raw, 8N1, no flow control, at the boards' boot rate
 *                            PORT_DEFAULT_BAUD; BAUD (default the same) is the rate to end up
 *                            at: the session switches to it when the device offers it (CONFIG,
 *                            firmware/link/baud.h) and reports why when it cannot
 *   qemu                     start QEMU (through boards/qemu-virt/run) with the firmware on a
 *                            free local TCP port, connect, and stop QEMU when the port closes
 * Every operation is bounded in time; nothing here blocks without a timeout.
 */
#ifndef TRISTREAM_PORT_H
#define TRISTREAM_PORT_H

#include <stddef.h>
#include <stdint.h>
#include <sys/types.h>

#define PORT_DEFAULT_BAUD 115200u /* every board's boot rate (firmware/main.c FW_BAUD) */
#define PORT_MAX_BAUD 12000000u    /* the fastest bridge the boards use (FT2232H) */
#define PORT_CONNECT_MS 5000 /* TCP connect and QEMU start-up bound */

struct port_opts {
    const char *firmware; /* for `qemu`: the ELF to boot (default build/qemu-virt/firmware.elf) */
    const char *runner;   /* for `qemu`: the board's QEMU script (default boards/qemu-virt/run;
                             it honours $QEMU for the emulator binary) */
    int verbose;
};

struct port {
    int fd;
    uint32_t byte_time_ns; /* one byte on the line (nominal for TCP), for the link's timers */
    uint32_t baud;         /* serial: the line rate now (0: TCP and QEMU, no line rate)      */
    uint32_t want_baud;    /* serial: the rate asked for with @BAUD (0: none asked)           */
    char name[160];        /* for messages */
    char spec[160];        /* PORT as given, for port_reopen */
    int lost;              /* the peer hung up, or the device went away (unplugged) */
    pid_t qemu_pid;        /* > 0 when we started QEMU */
    char qemu_log[64];     /* QEMU's stderr, kept for error messages */
};

/* Opens SPEC. Returns 0, or EXIT_USAGE (bad syntax) / EXIT_LINK (cannot open or connect) after
 * printing why. */
int port_open(const char *spec, const struct port_opts *o, struct port *p);

/* Reads what is available, waiting at most timeout_ms. Returns the byte count, 0 on timeout,
 * or -1 when the port failed (message printed) or was lost: the peer closed the connection
 * or the device went away (p->lost set, nothing printed: the caller reports it once, and may
 * port_reopen). */
ssize_t port_read(struct port *p, uint8_t *buf, size_t cap, int timeout_ms);

/* Writes all N bytes within timeout_ms. Returns 0 or -1 (message printed, or p->lost set as
 * for port_read). */
int port_write(struct port *p, const uint8_t *buf, size_t n, int timeout_ms);

/* One attempt to open a lost tcp: or serial: port again (a restarted QEMU on the same TCP
 * port, a USB-UART bridge plugged back), within about half a second. Returns 0 (p->lost
 * cleared) or -1 (still gone, or a `qemu` port: nothing printed). */
int port_reopen(struct port *p);

/* Serial: waits (bounded, 500 ms) until what was written has left, then sets the line rate.
 * Returns 0 or EXIT_LINK (message printed). */
int port_set_baud(struct port *p, uint32_t baud);

/* 1 while a QEMU child is still running (always 1 for other ports). */
int port_alive(struct port *p);

/* Closes the port; stops QEMU (SIGTERM, then SIGKILL after a bounded wait). */
void port_close(struct port *p);

#endif
