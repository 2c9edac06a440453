/*
 * host-tools/tristream/session.h - the host side of a TRILINK session over a port: handshake,
 * streaming one frame (stream.h) with replay after device resets, FRAME_RESULT, READBACK, and
 * the `info` query. Drives the shared sans-IO endpoint of firmware/link/link.h.
 *
 * Delivery (firmware/link/PROTOCOL.md 7): a frame counts as done only when its FRAME_RESULT(ok)
 * and its complete readback have arrived. Any device reset, lost link or MISMATCH before that
 * re-handshakes and replays the whole frame (state, BEGIN_FRAME, every batch, END_FRAME) under
 * a new frame id, so nothing sent is ever lost. Every wait is bounded: the handshake by
 * timeout_s, the rest by timeout_s without any valid frame from the device (EXIT_LINK) and by
 * timeout_s without progress - a new ack, FRAME_RESULT or readback byte (EXIT_DEVICE).
 */
#ifndef TRISTREAM_SESSION_H
#define TRISTREAM_SESSION_H

#include <stdint.h>
#include <stdio.h>

#include "firmware/link/baud.h"
#include "firmware/link/link.h"
#include "host-tools/tristream/port.h"
#include "host-tools/tristream/stream.h"

#define SESSION_DEFAULT_TIMEOUT_S 20u
#define SESSION_MAX_REPLAYS 5u
/* Reliable messages in flight at most, below the device's credit: a device that reads its
 * UART only between batches acks late, and a deep queue of frames waiting in the line turns
 * that into retransmissions (the link's design sizes W = 2-3 for 115200-921600). */
#define SESSION_DEFAULT_WINDOW 3u

struct session_opts {
    int verbose;        /* log link events on stderr */
    int progress;       /* progress bar on stderr (only when it is a terminal) */
    unsigned timeout_s; /* bound on any wait for the device (0: default) */
    unsigned window;    /* messages in flight at most (0: SESSION_DEFAULT_WINDOW) */
    int no_readback;    /* FRAME_RESULT(ok) ends the frame: nothing read back (fb NULL) */
    int want_fb_crc;    /* ask for FRAME_RESULT's fb_crc and check the readback against it
                           (a device without READBACK_RLE always sends and it is checked) */
};

struct session_result {
    struct msg_frame_result fr;
    uint8_t *fb;         /* readback, fb_len bytes (free()) */
    size_t fb_len;
    int fb_w, fb_h, fb_bpp, fb_format;
    double seconds;      /* first byte of the frame to FRAME_RESULT(ok) of the last attempt */
    double readback_seconds;
    size_t readback_bytes; /* payload bytes the readback took: READBACK_RLE's REGION, code and
                              END, or the framebuffer bytes of READBACK_DATA */
    int readback_rle;      /* the readback was READBACK_RLE (v1.1) */
    int fb_crc_checked;    /* the readback equals FRAME_RESULT's fb_crc; else the device was
                              not asked for it and fr.fb_crc is the readback's own CRC (0
                              without a readback) */
    uint32_t retx, device_resets, replays, mismatches, errors;
    uint32_t reconnects; /* the port was lost and reopened (session_render) */
    /* the host endpoint's link figures at the end (link counters and timer, firmware/link) */
    uint32_t rto_expiries, fast_retx, spurious_retx, link_lost;
    uint32_t rto_us, srtt_us; /* srtt 0: no RTT sample */
};

struct session {
    struct link *link;
    struct port *port;
    struct session_opts o;
    struct msg_hello_ack caps;
    struct baud_host baud;  /* serial:DEV@BAUD: the switch (firmware/link/baud.h) */
    int baud_said;          /* its outcome was reported */
};

/* Handshake on P, then (serial:DEV@BAUD) the switch to BAUD: a device without the feature goes on
 * at the start rate with a one-line notice, so does a rate that carried nothing (fallback).
 * Returns 0, or EXIT_LINK (no answer within the bound, version mismatch), EXIT_USAGE (the device
 * does not list BAUD), EXIT_DEVICE (it refused BAUD). */
int session_open(struct session *ss, struct port *p, const struct session_opts *o);

/* Streams F, waits for its result and reads the framebuffer back. Returns 0 or an EXIT_* code
 * (EXIT_LINK: device gone; EXIT_DEVICE: rejected, rasterizer error, too many resets, no
 * progress;
 * EXIT_MISMATCH: the readback's CRC differs from FRAME_RESULT's). */
int session_render(struct session *ss, const struct stream *f, struct session_result *r);

/* Prints the device's capabilities and STATUS counters (text or JSON) on out. */
int session_info(struct session *ss, FILE *out, int json);

/* -v: one line of the link's counters (frames and bytes sent, received, retransmitted, RTOs,
 * CRC errors, duplicates), as at the end of session_render. */
void session_log_link(const struct session *ss);

/* The link's retransmission figures (retx, RTO expiries, spurious, rto_us, srtt_us) into r. */
void session_link_figures(const struct session *ss, struct session_result *r);

/* For other message flows over the same session (host-tools/tristream/retained.c): one turn of
 * the event loop (send what the link has, wait up to wait_ms for bytes, feed them). Returns the
 * link events (LINK_EV_*), or SESSION_PUMP_LOST (the port went away) / SESSION_PUMP_FAILED
 * (reported). */
#define SESSION_PUMP_FAILED -1
#define SESSION_PUMP_LOST   -2
int session_pump(struct session *ss, int wait_ms);

/* A new handshake after a device reset or a lost link (reopening a lost port as
 * session_render does, counted in r). Returns 0 or EXIT_LINK (reported). */
int session_rehandshake(struct session *ss, struct session_result *r);

/* Sends RESET(host close), best effort, and frees the endpoint (the port stays open). */
void session_close(struct session *ss);

#endif
