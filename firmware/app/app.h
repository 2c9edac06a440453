/*
 * firmware/app/app.h - the firmware's command handler: the device end of the link, the scene
 * state and the frame commands, with no I/O of its own.
 *
 * Owns the meaning of every application message on the device (SET_STATE, BEGIN_FRAME,
 * TRI_BATCH, END_FRAME -> FRAME_RESULT, READBACK_REQ -> READBACK_DATA, STATUS_REQ -> STATUS,
 * CONFIG -> CONFIG_ACK through firmware/link/baud.h),
 * their validation (bad input gets ERROR(code) and loses nothing) and the idempotency rules
 * (firmware/link/PROTOCOL.md section 1). Rendering goes through firmware/app/frame.h. Bytes in with
 * app_rx(), wire frames out with app_tx(); time is passed in (sans-IO), so the same code runs
 * in the firmware (firmware/main.c) and natively in the channel simulator (tests/link).
 */
#ifndef FIRMWARE_APP_APP_H
#define FIRMWARE_APP_APP_H

#include <stddef.h>
#include <stdint.h>

#include "firmware/app/readback.h"
#include "firmware/app/retained.h"
#include "firmware/app/scene.h"
#include "firmware/link/baud.h"
#include "firmware/link/link.h"

/* Application messages handled per app_tx() call at most (bounds the work per loop turn). */
#define APP_MSGS_PER_TURN 4u

struct app_config {
    uint32_t boot_id;
    uint32_t byte_time_ns; /* line rate, for the link's timers (0 = 115200) */
    uint8_t rx_slots;      /* link window (0 = default) */
    uint16_t board;
    const char *fw_id;     /* firmware id for HELLO_ACK (e.g. git describe), may be NULL */
    uint32_t rast_id, rast_version; /* as read at boot */
    uint32_t (*uart_overflows)(void); /* for STATUS, may be NULL */
    uint32_t baud;          /* the UART's start rate (0 = 115200) */
    const uint32_t *rates;  /* the rates it can switch to (TLV 11); n_rates 0: no baud switch */
    uint8_t n_rates;
    /* test hook, passed to link_config.on_frame (NULL in the firmware) */
    void (*on_frame)(void *ctx, const uint8_t *frame, size_t n);
    void *hook_ctx;
};

struct app {
    struct link link;
    struct scene scene;
    struct msg_hello_ack caps;
    struct baud_dev baud;   /* CONFIG: the driver programs baud_dev_due()'s rate (main.c) */
    uint32_t (*uart_overflows)(void);
    /* The last SET_STATE had a refused item (e.g. a viewport larger than the framebuffer):
     * frames are refused, not rendered with the state the host did not ask for, until a
     * SET_STATE is accepted whole. */
    uint8_t state_refused;
    /* the open frame: what arrived, for END_FRAME's end-to-end check */
    uint8_t frame_open;
    uint8_t frame_refused;  /* begun while state_refused: nothing is drawn */
    uint32_t frame_id;
    uint32_t tri_count;     /* records received (drawn or rejected), in index order */
    uint32_t stream_crc;    /* CRC-32C state over those records' wire bytes */
    uint32_t frame_rejects; /* records of this frame that were rejected */
    /* the last finished frame's result, re-sent if END_FRAME is repeated */
    struct msg_frame_result result;
    uint8_t have_result;
    /* READBACK in progress: [rb_off, rb_end) still to send */
    uint8_t rb_active;
    uint32_t rb_off, rb_end;
    struct readback rle;    /* READBACK_RLE (v1.1): firmware/app/readback.h */
    uint32_t rejects;       /* application rejects (ERROR codes >= 16) */
    uint32_t frames_done;
    uint32_t last_now;
    struct retained ret;    /* retained meshes and DRAW (firmware/app/retained.h) */
};

void app_init(struct app *a, const struct app_config *cfg, uint32_t now_us);

/* Received line bytes (from the UART ring). */
void app_rx(struct app *a, const uint8_t *buf, size_t n, uint32_t now_us);

/* Handle pending messages (bounded) and produce the next wire frame to send into out
 * (cap >= LINK_MAX_WIRE + 1); returns its length or 0. Call until it returns 0. */
int app_tx(struct app *a, uint32_t now_us, uint8_t *out, size_t cap);

/* Microseconds until app_tx() has timer work (for an idle wait); 0 = now. */
uint32_t app_next_timeout(const struct app *a, uint32_t now_us);

#endif /* FIRMWARE_APP_APP_H */
