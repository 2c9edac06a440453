/*
 * firmware/app/app.c - the device's command handler (see app.h): link messages -> scene state
 * and frame commands -> replies.
 *
 * A message is consumed (released back to the link, which returns its credit) only once its
 * reply fits in the link's send window, so a slow host throttles the device and no reply is
 * ever dropped. While a READBACK is being streamed, later messages wait in their slots.
 */
#include "firmware/app/app.h"

#include <errno.h>
#include <string.h>

#include "firmware/app/frame.h"
#include "firmware/link/crc32c.h"

void
app_init(struct app *a, const struct app_config *cfg, uint32_t now_us)
{
    struct link_config lc;
    uint16_t w, h;
    uint8_t bpp, fmt;

    memset(a, 0, sizeof(*a));
    scene_init(&a->scene);
    frame_limits(&w, &h, &bpp, &fmt);
    a->caps.board_id = cfg->board;
    if (cfg->fw_id != NULL) {
        strncpy(a->caps.fw_id, cfg->fw_id, MSG_FW_ID_MAX);
    }
    a->caps.features = MSG_FEAT_READBACK | MSG_FEAT_TRI_RGB | MSG_FEAT_STATUS |
                       MSG_FEAT_READBACK_RLE;
    a->caps.max_tris = UINT32_MAX;
    a->caps.n_materials = MSG_MAX_MATERIALS;
    a->caps.n_lights = MSG_MAX_LIGHTS;
    a->caps.fb_w = w;
    a->caps.fb_h = h;
    a->caps.fb_format = fmt;
    a->caps.fb_bpp = bpp;
    a->caps.rast_id = cfg->rast_id;
    a->caps.rast_version = cfg->rast_version;
    for (unsigned i = 0; i < cfg->n_rates && i < MSG_RATES_MAX; i++) {
        a->caps.rates[a->caps.n_rates++] = cfg->rates[i];
    }
    if (a->caps.n_rates > 0) {
        a->caps.features |= MSG_FEAT_BAUD;
    }
    baud_dev_init(&a->baud, cfg->baud != 0 ? cfg->baud : 115200u, now_us);
    if (a->scene.width > w || a->scene.height > h) {
        a->scene.width = w;
        a->scene.height = h;
    }
    a->uart_overflows = cfg->uart_overflows;
    readback_rle_init(&a->rle);
    retained_init(&a->ret, &a->caps);
    memset(&lc, 0, sizeof(lc));
    lc.role = LINK_ROLE_DEVICE;
    lc.rx_slots = cfg->rx_slots;
    lc.byte_time_ns = cfg->byte_time_ns;
    lc.boot_id = cfg->boot_id;
    lc.board = cfg->board;
    lc.caps = &a->caps;
    lc.on_frame = cfg->on_frame;
    lc.hook_ctx = cfg->hook_ctx;
    link_init(&a->link, &lc, now_us);
    a->last_now = now_us;
}

void
app_rx(struct app *a, const uint8_t *buf, size_t n, uint32_t now_us)
{
    frame_link_enter();
    link_rx(&a->link, buf, n, now_us);
    frame_link_exit();
    a->last_now = now_us;
}

static void
reject(struct app *a, const struct link_msg *m, uint16_t code, uint32_t detail)
{
    a->rejects++;
    (void)link_send_error(&a->link, code, m->type, m->seq, detail, a->last_now);
}

static void
on_set_state(struct app *a, const struct link_msg *m)
{
    struct msg_state_item it;
    size_t off = 0;
    uint32_t index = 0;
    int r;

    a->state_refused = 0;
    while ((r = msg_state_next(m->payload, m->len, &off, &it)) > 0) {
        int code = scene_apply(&a->scene, &it, a->caps.fb_w, a->caps.fb_h);

        if (code != 0) {
            reject(a, m, (uint16_t)code, index);
            a->state_refused = 1;
        }
        index++;
    }
    if (r < 0) {
        reject(a, m, LINK_E_BAD_PAYLOAD, index);
        a->state_refused = 1;
    }
}

static void
on_begin(struct app *a, const struct link_msg *m)
{
    struct msg_begin_frame b;

    if (msg_begin_frame_get(m->payload, m->len, &b) < 0) {
        reject(a, m, LINK_E_BAD_PAYLOAD, 0);
        return;
    }
    /* A BEGIN_FRAME always (re)starts the frame: replay after a reset begins here. */
    a->have_result = 0;
    a->frame_open = 1;
    a->frame_id = b.frame_id;
    a->tri_count = 0;
    a->stream_crc = CRC32C_INIT;
    a->frame_rejects = 0;
    a->frame_refused = a->state_refused;
    readback_rle_frame_begin(&a->rle, a->scene.width, a->scene.height);
    if (a->frame_refused) {
        reject(a, m, LINK_E_BAD_STATE, b.frame_id);
        a->frame_rejects++;
    } else if (frame_begin(&a->scene, b.flags) < 0) {
        reject(a, m, LINK_E_BUSY, b.frame_id);
        a->frame_rejects++;
    }
}

static void
on_tri_batch(struct app *a, const struct link_msg *m)
{
    struct msg_tri_batch b;
    size_t sz;

    if (msg_tri_batch_get(m->payload, m->len, &b) < 0) {
        reject(a, m, LINK_E_BAD_PAYLOAD, 0);
        return;
    }
    if (!a->frame_open || b.frame_id != (a->frame_id & MSG_TRI_BATCH_ID_MASK)) {
        reject(a, m, LINK_E_BAD_FRAME_ID, b.frame_id);
        return;
    }
    if (b.first_index != (a->tri_count & MSG_TRI_BATCH_INDEX_MASK)) {
        /* The link delivers exactly once and in order, so this is a host bug: refuse the
         * batch rather than draw it twice or leave a hole. END_FRAME will then mismatch. */
        reject(a, m, LINK_E_BAD_INDEX, a->tri_count);
        return;
    }
    sz = msg_tri_size(b.format);
    for (unsigned i = 0; i < b.count; i++) {
        struct msg_tri t;
        int code;

        msg_tri_get(&b, i, &t);
        a->stream_crc = crc32c_update(a->stream_crc, b.records + i * sz, sz);
        a->tri_count++;
        code = a->frame_refused ? 0 : frame_draw(&a->scene, &t);
        if (code != 0) {
            a->frame_rejects++;
            reject(a, m, (uint16_t)code, a->tri_count - 1u);
        }
    }
}

/* END_FRAME: needs one free send slot for FRAME_RESULT (checked by the caller). */
static void
on_end(struct app *a, const struct link_msg *m)
{
    struct msg_end_frame e;
    struct msg_frame_result r;
    uint8_t p[MSG_FRAME_RESULT_SIZE];
    int n;

    memset(&r, 0, sizeof(r));
    if (msg_end_frame_get(m->payload, m->len, &e) < 0) {
        reject(a, m, LINK_E_BAD_PAYLOAD, 0);
        return;
    }
    if (!a->frame_open && a->have_result && a->result.frame_id == e.frame_id) {
        r = a->result; /* repeated END_FRAME: the same answer, nothing re-rendered */
    } else if (!a->frame_open || a->frame_id != e.frame_id) {
        reject(a, m, LINK_E_BAD_FRAME_ID, e.frame_id);
        r.frame_id = e.frame_id;
        r.status = MSG_FR_REJECTED;
    } else {
        /* A refused frame drew nothing: no fence to wait for, no framebuffer to describe. */
        int err = a->frame_refused ? 0 : frame_end(&r);

        a->frame_open = 0;
        r.frame_id = e.frame_id;
        r.tri_count = a->tri_count;
        r.stream_crc = a->stream_crc ^ CRC32C_XOROUT;
        r.rejected = a->frame_rejects;
        if (err == -ETIMEDOUT) {
            r.status = MSG_FR_TIMEOUT;
        } else if (err < 0) {
            r.status = MSG_FR_RAST_ERROR;
        } else if (r.tri_count != e.tri_count || r.stream_crc != e.stream_crc) {
            r.status = MSG_FR_MISMATCH;
        } else if (r.rejected != 0) {
            r.status = MSG_FR_REJECTED;
        } else {
            r.status = MSG_FR_OK;
        }
        if (!a->frame_refused) {
            readback_rle_frame_end(&a->rle, e.frame_id, r.fb_w, r.fb_h);
        }
        a->result = r;
        a->have_result = 1;
        a->frames_done++;
    }
    n = msg_frame_result_put(p, sizeof(p), &r);
    if (n > 0) {
        (void)link_send(&a->link, LINK_T_FRAME_RESULT, p, (size_t)n);
    }
}

static void
on_readback(struct app *a, const struct link_msg *m)
{
    struct msg_readback_req q;
    size_t len;

    (void)frame_fb(&len);
    if (msg_readback_req_get(m->payload, m->len, &q) < 0) {
        reject(a, m, LINK_E_BAD_PAYLOAD, 0);
        return;
    }
    if (q.offset > len || q.length > len - q.offset || q.length == 0) {
        reject(a, m, LINK_E_BAD_REGION, (uint32_t)len);
        return;
    }
    a->rb_active = 1;
    a->rb_off = q.offset;
    a->rb_end = q.offset + q.length;
}

static void
on_readback_rle(struct app *a, const struct link_msg *m)
{
    struct msg_rle_req q;
    uint32_t detail = 0;
    int code;

    if (msg_rle_req_get(m->payload, m->len, &q) < 0) {
        reject(a, m, LINK_E_BAD_PAYLOAD, 0);
        return;
    }
    code = readback_rle_request(&a->rle, &q, &detail);
    if (code != 0) {
        reject(a, m, (uint16_t)code, detail);
    }
}

static void
on_status(struct app *a)
{
    uint8_t p[LINK_MAX_PAYLOAD];
    size_t len = 0;
    const struct link_stats *s = link_get_stats(&a->link);

    /* 238 bytes hold 39 six-byte TLVs: every link counter and the application's. */
    for (unsigned i = 0; i < LINK_C_COUNT; i++) {
        (void)msg_status_append(p, sizeof(p), &len, (uint8_t)i, s->c[i]);
    }
    (void)msg_status_append(p, sizeof(p), &len, MSG_STATUS_UART_OVERFLOW,
                            a->uart_overflows != NULL ? a->uart_overflows() : 0);
    (void)msg_status_append(p, sizeof(p), &len, MSG_STATUS_BOOT_ID, a->link.cfg.boot_id);
    (void)msg_status_append(p, sizeof(p), &len, MSG_STATUS_APP_REJECTS, a->rejects);
    (void)msg_status_append(p, sizeof(p), &len, MSG_STATUS_FRAMES_DONE, a->frames_done);
    (void)link_send(&a->link, LINK_T_STATUS, p, len);
}

/* Send READBACK chunks while the window allows. */
/*
 * Readback chunks are sized like the host's triangle batches (link_batch_hint, from the
 * frame error rate the ARQ observes): at BER 1e-3 a full 238-byte frame survives with
 * p ~ 0.15, so full chunks stall the readback on retransmissions; smaller ones get through.
 * MSG_READBACK_CHUNK is 9 units of 26 bytes; the fixed part is header, CRC, COBS and offset.
 */
#define RB_UNIT  26u
#define RB_FIXED (LINK_OVERHEAD + 2u + MSG_READBACK_HDR)

static uint32_t
chunk_size(struct app *a)
{
    return RB_UNIT * link_batch_hint(&a->link, MSG_READBACK_CHUNK / RB_UNIT, RB_UNIT, RB_FIXED);
}

static void
readback_pump(struct app *a)
{
    size_t len;
    const uint8_t *fb = frame_fb(&len);

    while (a->rb_active && link_send_space(&a->link) > 0) {
        uint8_t p[LINK_MAX_PAYLOAD];
        uint32_t n = a->rb_end - a->rb_off;
        int m;

        if (a->rb_end > len) {
            a->rb_active = 0; /* the viewport shrank under us */
            break;
        }
        uint32_t chunk = chunk_size(a);

        if (n > chunk) {
            n = chunk;
        }
        m = msg_readback_data_put(p, sizeof(p), a->rb_off, fb + a->rb_off, n);
        if (m < 0 || link_send(&a->link, LINK_T_READBACK_DATA, p, (size_t)m) < 0) {
            break;
        }
        a->rb_off += n;
        if (a->rb_off >= a->rb_end) {
            a->rb_active = 0;
        }
    }
}

static void
handle_messages(struct app *a)
{
    struct link_msg m;

    for (unsigned k = 0; k < APP_MSGS_PER_TURN; k++) {
        if (a->rb_active || readback_rle_active(&a->rle) || link_recv(&a->link, &m) <= 0) {
            return;
        }
        /* Replies need a send slot: leave the message in its slot until there is one. */
        if ((m.type == LINK_T_END_FRAME || m.type == LINK_T_STATUS_REQ ||
             m.type == LINK_T_CONFIG || retained_owns(m.type)) &&
            link_send_space(&a->link) == 0) {
            return;
        }
        switch (m.type) {
        case LINK_T_SET_STATE:
            on_set_state(a, &m);
            break;
        case LINK_T_BEGIN_FRAME:
            on_begin(a, &m);
            break;
        case LINK_T_TRI_BATCH:
            on_tri_batch(a, &m);
            break;
        case LINK_T_END_FRAME:
            on_end(a, &m);
            break;
        case LINK_T_READBACK_REQ:
            on_readback(a, &m);
            break;
        case LINK_T_CONFIG:
            baud_dev_on_config(&a->baud, &a->link, &m);
            break;
        case LINK_T_READBACK_RLE_REQ:
            on_readback_rle(a, &m);
            break;
        case LINK_T_MESH_BEGIN: case LINK_T_MESH_DATA: case LINK_T_MESH_QUERY:
        case LINK_T_MESH_FREE: case LINK_T_DRAW:
            retained_handle(a, &m);
            break;
        default: /* LINK_T_STATUS_REQ: the link delivers only the types the device knows */
            on_status(a);
            break;
        }
        link_recv_done(&a->link);
    }
}

int
app_tx(struct app *a, uint32_t now_us, uint8_t *out, size_t cap)
{
    int n;

    a->last_now = now_us;
    if (link_events(&a->link) & (LINK_EV_UP | LINK_EV_LOST)) {
        a->rb_active = 0; /* a new session: the host re-asks for what it still needs */
        readback_rle_stop(&a->rle);
    }
    handle_messages(a);
    readback_pump(a);
    if (readback_rle_active(&a->rle)) {
        readback_rle_pump(&a->rle, &a->link, chunk_size(a));
    }
    frame_link_enter();
    n = link_tx(&a->link, now_us, out, cap);
    frame_link_exit();
    return n;
}

uint32_t
app_next_timeout(const struct app *a, uint32_t now_us)
{
    if (a->rb_active || readback_rle_active(&a->rle) || a->link.dl_count > 0) {
        return 0;
    }
    return link_next_timeout(&a->link, now_us);
}
