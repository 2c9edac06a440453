/*
 * firmware/link/msg.c - encoders and bounds-checked decoders of every TRILINK payload.
 *
 * Every decoder checks the exact length (or, for TLV payloads, each TLV against what is left)
 * before it reads; every encoder checks the capacity before it writes. Every offset and size is
 * a MSG_<LAYOUT>_* name of firmware/link/gen/msg_layout.h (from msg_layout.def); the normals of
 * a LIT record are 9 i16, vertex-major (2 * (3 * vertex + axis)).
 */
#include "firmware/link/msg.h"
#include "firmware/link/msg_mesh.h"

#include <errno.h>
#include <string.h>

/* ---- helpers ---- */

static int
need(size_t cap, size_t n)
{
    return (cap < n || n > LINK_MAX_PAYLOAD) ? -EMSGSIZE : (int)n;
}

/* Append a TLV header + value at p[*len]; returns 0 or -EMSGSIZE. */
static int
tlv_put(uint8_t *p, size_t cap, size_t *len, uint8_t type, const uint8_t *val, size_t n)
{
    if (n > 255 || *len + 2 + n > cap || *len + 2 + n > LINK_MAX_PAYLOAD) {
        return -EMSGSIZE;
    }
    p[*len] = type;
    p[*len + 1] = (uint8_t)n;
    if (n > 0) {
        memcpy(p + *len + 2, val, n);
    }
    *len += 2 + n;
    return 0;
}

/* Next TLV from p[*off..len): 1 (type, value, n set), 0 at the end, -EBADMSG on overrun. */
static int
tlv_next(const uint8_t *p, size_t len, size_t *off, uint8_t *type, const uint8_t **val,
         uint8_t *n)
{
    if (*off >= len) {
        return 0;
    }
    if (len - *off < 2 || len - *off - 2 < p[*off + 1]) {
        return -EBADMSG;
    }
    *type = p[*off];
    *n = p[*off + 1];
    *val = p + *off + 2;
    *off += 2u + *n;
    return 1;
}

/* ---- handshake ---- */

int
msg_announce_put(uint8_t *p, size_t cap, const struct msg_announce *m)
{
    int n = need(cap, MSG_ANNOUNCE_SIZE);

    if (n < 0) {
        return n;
    }
    p[MSG_ANNOUNCE_PROTO_MIN] = m->proto_min;
    p[MSG_ANNOUNCE_PROTO_MAX] = m->proto_max;
    wire_put16(p + MSG_ANNOUNCE_BOARD, m->board);
    wire_put32(p + MSG_ANNOUNCE_BOOT_ID, m->boot_id);
    return n;
}

int
msg_announce_get(const uint8_t *p, size_t len, struct msg_announce *m)
{
    /* Longer ANNOUNCEs from later minor versions are accepted; the known prefix is read. */
    if (len < MSG_ANNOUNCE_SIZE) {
        return -EBADMSG;
    }
    m->proto_min = p[MSG_ANNOUNCE_PROTO_MIN];
    m->proto_max = p[MSG_ANNOUNCE_PROTO_MAX];
    m->board = wire_get16(p + MSG_ANNOUNCE_BOARD);
    m->boot_id = wire_get32(p + MSG_ANNOUNCE_BOOT_ID);
    return 0;
}

int
msg_hello_put(uint8_t *p, size_t cap, const struct msg_hello *m)
{
    uint8_t v[MSG_TLV_RX_SLOTS_SIZE];
    size_t len = MSG_HELLO_SIZE;

    if (cap < len) {
        return -EMSGSIZE;
    }
    wire_put16(p + MSG_HELLO_NONCE, m->nonce);
    p[MSG_HELLO_PROTO_MIN] = m->proto_min;
    p[MSG_HELLO_PROTO_MAX] = m->proto_max;
    v[MSG_TLV_RX_SLOTS_RX_SLOTS] = m->rx_slots;
    if (m->rx_slots != 0 && tlv_put(p, cap, &len, MSG_TLV_RX_SLOTS, v, MSG_TLV_RX_SLOTS_SIZE) < 0) {
        return -EMSGSIZE;
    }
    return (int)len;
}

int
msg_hello_get(const uint8_t *p, size_t len, struct msg_hello *m)
{
    size_t off = MSG_HELLO_SIZE;
    uint8_t type, n;
    const uint8_t *val;
    int r;

    if (len < MSG_HELLO_SIZE) {
        return -EBADMSG;
    }
    m->nonce = wire_get16(p + MSG_HELLO_NONCE);
    m->proto_min = p[MSG_HELLO_PROTO_MIN];
    m->proto_max = p[MSG_HELLO_PROTO_MAX];
    m->rx_slots = 0;
    while ((r = tlv_next(p, len, &off, &type, &val, &n)) > 0) {
        if (type == MSG_TLV_RX_SLOTS && n >= MSG_TLV_RX_SLOTS_SIZE) {
            m->rx_slots = val[MSG_TLV_RX_SLOTS_RX_SLOTS];
        }
    }
    return r;
}

_Static_assert(MSG_TLV_PROTO_SIZE <= MSG_TLV_LIMITS_SIZE && MSG_TLV_BOARD_SIZE <= MSG_TLV_LIMITS_SIZE &&
                   MSG_TLV_BOOT_ID_SIZE <= MSG_TLV_LIMITS_SIZE &&
                   MSG_TLV_MAX_FRAME_SIZE <= MSG_TLV_LIMITS_SIZE &&
                   MSG_TLV_RX_SLOTS_SIZE <= MSG_TLV_LIMITS_SIZE &&
                   MSG_TLV_FEATURES_SIZE <= MSG_TLV_LIMITS_SIZE &&
                   MSG_TLV_RAST_SIZE <= MSG_TLV_LIMITS_SIZE,
               "LIMITS is the largest capability TLV value");

int
msg_hello_ack_put(uint8_t *p, size_t cap, const struct msg_hello_ack *m)
{
    uint8_t v[MSG_TLV_LIMITS_SIZE]; /* the largest capability value (asserted below) */
    size_t len = MSG_HELLO_ACK_SIZE, fw_n;

    if (cap < len) {
        return -EMSGSIZE;
    }
    wire_put16(p + MSG_HELLO_ACK_NONCE, m->nonce);
    p[MSG_HELLO_ACK_MAJOR] = m->major;
    p[MSG_HELLO_ACK_MINOR] = m->minor;
    p[MSG_HELLO_ACK_SESSION] = m->session;
    p[MSG_HELLO_ACK_RSVD] = 0;
    wire_put32(p + MSG_HELLO_ACK_BOOT_ID, m->boot_id);

    v[MSG_TLV_PROTO_MAJOR] = m->major;
    v[MSG_TLV_PROTO_MINOR] = m->minor;
    if (tlv_put(p, cap, &len, MSG_TLV_PROTO, v, MSG_TLV_PROTO_SIZE) < 0) {
        return -EMSGSIZE;
    }
    wire_put16(v + MSG_TLV_BOARD_VENDOR, m->board_vendor);
    wire_put16(v + MSG_TLV_BOARD_BOARD, m->board_id);
    v[MSG_TLV_BOARD_REV] = m->board_rev;
    if (tlv_put(p, cap, &len, MSG_TLV_BOARD, v, MSG_TLV_BOARD_SIZE) < 0) {
        return -EMSGSIZE;
    }
    fw_n = strnlen(m->fw_id, MSG_FW_ID_MAX);
    if (tlv_put(p, cap, &len, MSG_TLV_FW, (const uint8_t *)m->fw_id, fw_n) < 0) {
        return -EMSGSIZE;
    }
    wire_put32(v + MSG_TLV_BOOT_ID_BOOT_ID, m->boot_id);
    if (tlv_put(p, cap, &len, MSG_TLV_BOOT_ID, v, MSG_TLV_BOOT_ID_SIZE) < 0) {
        return -EMSGSIZE;
    }
    wire_put16(v + MSG_TLV_MAX_FRAME_MAX_FRAME, m->max_frame);
    if (tlv_put(p, cap, &len, MSG_TLV_MAX_FRAME, v, MSG_TLV_MAX_FRAME_SIZE) < 0) {
        return -EMSGSIZE;
    }
    v[MSG_TLV_RX_SLOTS_RX_SLOTS] = m->rx_slots;
    if (tlv_put(p, cap, &len, MSG_TLV_RX_SLOTS, v, MSG_TLV_RX_SLOTS_SIZE) < 0) {
        return -EMSGSIZE;
    }
    wire_put32(v + MSG_TLV_FEATURES_FEATURES, m->features);
    if (tlv_put(p, cap, &len, MSG_TLV_FEATURES, v, MSG_TLV_FEATURES_SIZE) < 0) {
        return -EMSGSIZE;
    }
    wire_put32(v + MSG_TLV_LIMITS_MAX_TRIS, m->max_tris);
    v[MSG_TLV_LIMITS_N_MATERIALS] = m->n_materials;
    v[MSG_TLV_LIMITS_N_LIGHTS] = m->n_lights;
    wire_put16(v + MSG_TLV_LIMITS_FB_W, m->fb_w);
    wire_put16(v + MSG_TLV_LIMITS_FB_H, m->fb_h);
    v[MSG_TLV_LIMITS_FB_FORMAT] = m->fb_format;
    v[MSG_TLV_LIMITS_FB_BPP] = m->fb_bpp;
    if (tlv_put(p, cap, &len, MSG_TLV_LIMITS, v, MSG_TLV_LIMITS_SIZE) < 0) {
        return -EMSGSIZE;
    }
    wire_put32(v + MSG_TLV_RAST_ID, m->rast_id);
    wire_put32(v + MSG_TLV_RAST_VERSION, m->rast_version);
    if (tlv_put(p, cap, &len, MSG_TLV_RAST, v, MSG_TLV_RAST_SIZE) < 0) {
        return -EMSGSIZE;
    }
    if (m->mesh_slots != 0) {
        uint8_t mv[MSG_TLV_MESH_SIZE];

        msg_tlv_mesh_put(mv, m);
        if (tlv_put(p, cap, &len, MSG_TLV_MESH, mv, MSG_TLV_MESH_SIZE) < 0) {
            return -EMSGSIZE;
        }
    }
    if (m->n_rates > 0) {
        uint8_t r[MSG_RATES_MAX * MSG_TLV_RATE_SIZE];
        unsigned k = m->n_rates < MSG_RATES_MAX ? m->n_rates : MSG_RATES_MAX;

        for (unsigned i = 0; i < k; i++) {
            wire_put32(r + i * MSG_TLV_RATE_SIZE + MSG_TLV_RATE_BAUD, m->rates[i]);
        }
        if (tlv_put(p, cap, &len, MSG_TLV_RATES, r, k * MSG_TLV_RATE_SIZE) < 0) {
            return -EMSGSIZE;
        }
    }
    return (int)len;
}

int
msg_hello_ack_get(const uint8_t *p, size_t len, struct msg_hello_ack *m)
{
    size_t off = MSG_HELLO_ACK_SIZE;
    uint8_t type, n;
    const uint8_t *v;
    int r;

    if (len < MSG_HELLO_ACK_SIZE) {
        return -EBADMSG;
    }
    memset(m, 0, sizeof(*m));
    m->nonce = wire_get16(p + MSG_HELLO_ACK_NONCE);
    m->major = p[MSG_HELLO_ACK_MAJOR];
    m->minor = p[MSG_HELLO_ACK_MINOR];
    m->session = p[MSG_HELLO_ACK_SESSION];
    m->boot_id = wire_get32(p + MSG_HELLO_ACK_BOOT_ID);
    /* A TLV shorter than the layout we know is ignored (as unknown); longer is fine. */
    while ((r = tlv_next(p, len, &off, &type, &v, &n)) > 0) {
        switch (type) {
        case MSG_TLV_BOARD:
            if (n >= MSG_TLV_BOARD_SIZE) {
                m->board_vendor = wire_get16(v + MSG_TLV_BOARD_VENDOR);
                m->board_id = wire_get16(v + MSG_TLV_BOARD_BOARD);
                m->board_rev = v[MSG_TLV_BOARD_REV];
            }
            break;
        case MSG_TLV_FW:
            memcpy(m->fw_id, v, n < MSG_FW_ID_MAX ? n : MSG_FW_ID_MAX);
            break;
        case MSG_TLV_MAX_FRAME:
            if (n >= MSG_TLV_MAX_FRAME_SIZE) {
                m->max_frame = wire_get16(v + MSG_TLV_MAX_FRAME_MAX_FRAME);
            }
            break;
        case MSG_TLV_RX_SLOTS:
            if (n >= MSG_TLV_RX_SLOTS_SIZE) {
                m->rx_slots = v[MSG_TLV_RX_SLOTS_RX_SLOTS];
            }
            break;
        case MSG_TLV_FEATURES:
            if (n >= MSG_TLV_FEATURES_SIZE) {
                m->features = wire_get32(v + MSG_TLV_FEATURES_FEATURES);
            }
            break;
        case MSG_TLV_LIMITS:
            if (n >= MSG_TLV_LIMITS_SIZE) {
                m->max_tris = wire_get32(v + MSG_TLV_LIMITS_MAX_TRIS);
                m->n_materials = v[MSG_TLV_LIMITS_N_MATERIALS];
                m->n_lights = v[MSG_TLV_LIMITS_N_LIGHTS];
                m->fb_w = wire_get16(v + MSG_TLV_LIMITS_FB_W);
                m->fb_h = wire_get16(v + MSG_TLV_LIMITS_FB_H);
                m->fb_format = v[MSG_TLV_LIMITS_FB_FORMAT];
                m->fb_bpp = v[MSG_TLV_LIMITS_FB_BPP];
            }
            break;
        case MSG_TLV_RAST:
            if (n >= MSG_TLV_RAST_SIZE) {
                m->rast_id = wire_get32(v + MSG_TLV_RAST_ID);
                m->rast_version = wire_get32(v + MSG_TLV_RAST_VERSION);
            }
            break;
        case MSG_TLV_MESH:
            if (n >= MSG_TLV_MESH_SIZE) {
                msg_tlv_mesh_get(v, m);
            }
            break;
        case MSG_TLV_RATES: /* whole values only, at most MSG_RATES_MAX */
            for (unsigned i = 0; i + MSG_TLV_RATE_SIZE <= n && m->n_rates < MSG_RATES_MAX;
                 i += MSG_TLV_RATE_SIZE) {
                m->rates[m->n_rates++] = wire_get32(v + i + MSG_TLV_RATE_BAUD);
            }
            break;
        default:
            break; /* MSG_TLV_PROTO and BOOT_ID repeat the fixed part; unknown: ignored */
        }
    }
    return r;
}

int
msg_ping_put(uint8_t *p, size_t cap, const struct msg_ping *m)
{
    int n = need(cap, MSG_PING_SIZE);

    if (n < 0) {
        return n;
    }
    wire_put32(p + MSG_PING_TOKEN, m->token);
    wire_put32(p + MSG_PING_BOOT_ID, m->boot_id);
    wire_put16(p + MSG_PING_ACK, m->ack);
    p[MSG_PING_CREDIT] = m->credit;
    p[MSG_PING_RSVD] = 0;
    return n;
}

int
msg_ping_get(const uint8_t *p, size_t len, struct msg_ping *m)
{
    if (len < MSG_PING_SIZE) {
        return -EBADMSG;
    }
    m->token = wire_get32(p + MSG_PING_TOKEN);
    m->boot_id = wire_get32(p + MSG_PING_BOOT_ID);
    m->ack = wire_get16(p + MSG_PING_ACK);
    m->credit = p[MSG_PING_CREDIT];
    return 0;
}

int
msg_ack_put(uint8_t *p, size_t cap, const struct msg_ack *m)
{
    int n;

    if (!m->has_sack) {
        return 0;
    }
    n = need(cap, MSG_ACK_SACK_SIZE);
    if (n < 0) {
        return n;
    }
    wire_put32(p + MSG_ACK_SACK_BITMAP, m->sack);
    p[MSG_ACK_SACK_RX_ERRORS] = m->rx_errors;
    return n;
}

int
msg_ack_get(const uint8_t *p, size_t len, struct msg_ack *m)
{
    if (len == 0) {
        m->has_sack = 0;
        m->sack = 0;
        m->rx_errors = 0;
        return 0;
    }
    if (len < MSG_ACK_SACK_SIZE) {
        return -EBADMSG;
    }
    m->has_sack = 1;
    m->sack = wire_get32(p + MSG_ACK_SACK_BITMAP);
    m->rx_errors = p[MSG_ACK_SACK_RX_ERRORS];
    return 0;
}

int
msg_error_put(uint8_t *p, size_t cap, const struct msg_error *m)
{
    int n = need(cap, MSG_ERROR_SIZE);

    if (n < 0) {
        return n;
    }
    wire_put16(p + MSG_ERROR_CODE, m->code);
    p[MSG_ERROR_REF_TYPE] = m->ref_type;
    p[MSG_ERROR_RSVD] = 0;
    wire_put16(p + MSG_ERROR_REF_SEQ, m->ref_seq);
    wire_put32(p + MSG_ERROR_DETAIL, m->detail);
    return n;
}

int
msg_error_get(const uint8_t *p, size_t len, struct msg_error *m)
{
    if (len < MSG_ERROR_SIZE) {
        return -EBADMSG;
    }
    m->code = wire_get16(p + MSG_ERROR_CODE);
    m->ref_type = p[MSG_ERROR_REF_TYPE];
    m->ref_seq = wire_get16(p + MSG_ERROR_REF_SEQ);
    m->detail = wire_get32(p + MSG_ERROR_DETAIL);
    return 0;
}

/* ---- application ---- */

int
msg_begin_frame_put(uint8_t *p, size_t cap, const struct msg_begin_frame *m)
{
    int n = need(cap, MSG_BEGIN_FRAME_SIZE);

    if (n < 0) {
        return n;
    }
    wire_put32(p + MSG_BEGIN_FRAME_FRAME_ID, m->frame_id);
    p[MSG_BEGIN_FRAME_FLAGS] = m->flags;
    memset(p + MSG_BEGIN_FRAME_RSVD, 0, MSG_BEGIN_FRAME_SIZE - MSG_BEGIN_FRAME_RSVD);
    return n;
}

int
msg_begin_frame_get(const uint8_t *p, size_t len, struct msg_begin_frame *m)
{
    if (len != MSG_BEGIN_FRAME_SIZE) {
        return -EBADMSG;
    }
    m->frame_id = wire_get32(p + MSG_BEGIN_FRAME_FRAME_ID);
    m->flags = p[MSG_BEGIN_FRAME_FLAGS];
    return 0;
}

int
msg_end_frame_put(uint8_t *p, size_t cap, const struct msg_end_frame *m)
{
    int n = need(cap, MSG_END_FRAME_SIZE);

    if (n < 0) {
        return n;
    }
    wire_put32(p + MSG_END_FRAME_FRAME_ID, m->frame_id);
    wire_put32(p + MSG_END_FRAME_TRI_COUNT, m->tri_count);
    wire_put32(p + MSG_END_FRAME_STREAM_CRC, m->stream_crc);
    return n;
}

int
msg_end_frame_get(const uint8_t *p, size_t len, struct msg_end_frame *m)
{
    if (len != MSG_END_FRAME_SIZE) {
        return -EBADMSG;
    }
    m->frame_id = wire_get32(p + MSG_END_FRAME_FRAME_ID);
    m->tri_count = wire_get32(p + MSG_END_FRAME_TRI_COUNT);
    m->stream_crc = wire_get32(p + MSG_END_FRAME_STREAM_CRC);
    return 0;
}

int
msg_frame_result_put(uint8_t *p, size_t cap, const struct msg_frame_result *m)
{
    int n = need(cap, MSG_FRAME_RESULT_SIZE);

    if (n < 0) {
        return n;
    }
    wire_put32(p + MSG_FRAME_RESULT_FRAME_ID, m->frame_id);
    wire_put16(p + MSG_FRAME_RESULT_STATUS, m->status);
    wire_put16(p + MSG_FRAME_RESULT_RAST_STATUS, m->rast_status);
    wire_put32(p + MSG_FRAME_RESULT_TRI_COUNT, m->tri_count);
    wire_put32(p + MSG_FRAME_RESULT_TRIS_DRAWN, m->tris_drawn);
    wire_put32(p + MSG_FRAME_RESULT_STREAM_CRC, m->stream_crc);
    wire_put32(p + MSG_FRAME_RESULT_FB_CRC, m->fb_crc);
    wire_put64(p + MSG_FRAME_RESULT_CPU_INSTR, m->cpu_instr);
    wire_put64(p + MSG_FRAME_RESULT_LINK_INSTR, m->link_instr);
    wire_put64(p + MSG_FRAME_RESULT_RAST_CYCLES, m->rast_cycles);
    wire_put32(p + MSG_FRAME_RESULT_RAST_PIXELS, m->rast_pixels);
    wire_put16(p + MSG_FRAME_RESULT_FB_W, m->fb_w);
    wire_put16(p + MSG_FRAME_RESULT_FB_H, m->fb_h);
    wire_put32(p + MSG_FRAME_RESULT_REJECTED, m->rejected);
    return n;
}

int
msg_frame_result_get(const uint8_t *p, size_t len, struct msg_frame_result *m)
{
    if (len < MSG_FRAME_RESULT_SIZE) {
        return -EBADMSG;
    }
    m->frame_id = wire_get32(p + MSG_FRAME_RESULT_FRAME_ID);
    m->status = wire_get16(p + MSG_FRAME_RESULT_STATUS);
    m->rast_status = wire_get16(p + MSG_FRAME_RESULT_RAST_STATUS);
    m->tri_count = wire_get32(p + MSG_FRAME_RESULT_TRI_COUNT);
    m->tris_drawn = wire_get32(p + MSG_FRAME_RESULT_TRIS_DRAWN);
    m->stream_crc = wire_get32(p + MSG_FRAME_RESULT_STREAM_CRC);
    m->fb_crc = wire_get32(p + MSG_FRAME_RESULT_FB_CRC);
    m->cpu_instr = wire_get64(p + MSG_FRAME_RESULT_CPU_INSTR);
    m->link_instr = wire_get64(p + MSG_FRAME_RESULT_LINK_INSTR);
    m->rast_cycles = wire_get64(p + MSG_FRAME_RESULT_RAST_CYCLES);
    m->rast_pixels = wire_get32(p + MSG_FRAME_RESULT_RAST_PIXELS);
    m->fb_w = wire_get16(p + MSG_FRAME_RESULT_FB_W);
    m->fb_h = wire_get16(p + MSG_FRAME_RESULT_FB_H);
    m->rejected = wire_get32(p + MSG_FRAME_RESULT_REJECTED);
    return 0;
}

int
msg_readback_req_put(uint8_t *p, size_t cap, const struct msg_readback_req *m)
{
    int n = need(cap, MSG_READBACK_REQ_SIZE);

    if (n < 0) {
        return n;
    }
    wire_put32(p + MSG_READBACK_REQ_FRAME_ID, m->frame_id);
    wire_put32(p + MSG_READBACK_REQ_OFFSET, m->offset);
    wire_put32(p + MSG_READBACK_REQ_LENGTH, m->length);
    return n;
}

int
msg_readback_req_get(const uint8_t *p, size_t len, struct msg_readback_req *m)
{
    if (len != MSG_READBACK_REQ_SIZE) {
        return -EBADMSG;
    }
    m->frame_id = wire_get32(p + MSG_READBACK_REQ_FRAME_ID);
    m->offset = wire_get32(p + MSG_READBACK_REQ_OFFSET);
    m->length = wire_get32(p + MSG_READBACK_REQ_LENGTH);
    return 0;
}

int
msg_readback_data_put(uint8_t *p, size_t cap, uint32_t offset, const uint8_t *data, size_t n)
{
    int len = need(cap, MSG_READBACK_HDR + n);

    if (len < 0) {
        return len;
    }
    wire_put32(p + MSG_READBACK_HDR_OFFSET, offset);
    memcpy(p + MSG_READBACK_HDR, data, n);
    return len;
}

int
msg_readback_data_get(const uint8_t *p, size_t len, struct msg_readback_data *m)
{
    if (len < MSG_READBACK_HDR || len > LINK_MAX_PAYLOAD) {
        return -EBADMSG;
    }
    m->offset = wire_get32(p + MSG_READBACK_HDR_OFFSET);
    m->n = (uint16_t)(len - MSG_READBACK_HDR);
    m->data = p + MSG_READBACK_HDR;
    return 0;
}

/* ---- SET_STATE ---- */

static size_t
state_size(uint8_t type)
{
    switch (type) {
    case MSG_ST_LIGHT:
        return MSG_ST_LIGHT_SIZE;
    case MSG_ST_MATERIAL:
        return MSG_ST_MATERIAL_SIZE;
    case MSG_ST_VIEWPORT:
        return MSG_ST_VIEWPORT_SIZE;
    case MSG_ST_SHADING:
        return MSG_ST_SHADING_SIZE;
    case MSG_ST_CLEAR:
        return MSG_ST_CLEAR_SIZE;
    default:
        return 0;
    }
}

/* The value buffer of msg_state_append holds the largest state item. */
#define MSG_ST_MAX_SIZE MSG_ST_MATERIAL_SIZE
_Static_assert(MSG_ST_LIGHT_SIZE <= MSG_ST_MAX_SIZE && MSG_ST_VIEWPORT_SIZE <= MSG_ST_MAX_SIZE &&
                   MSG_ST_SHADING_SIZE <= MSG_ST_MAX_SIZE && MSG_ST_CLEAR_SIZE <= MSG_ST_MAX_SIZE,
               "MSG_ST_MAX_SIZE is the largest state item");

int
msg_state_append(uint8_t *p, size_t cap, size_t *len, const struct msg_state_item *it)
{
    uint8_t v[MSG_ST_MAX_SIZE] = {0};
    size_t n = state_size(it->type);

    switch (it->type) {
    case MSG_ST_LIGHT:
        v[MSG_ST_LIGHT_INDEX] = it->u.light.index;
        for (int i = 0; i < 3; i++) {
            wire_put16(v + MSG_ST_LIGHT_DIR + 2 * i, (uint16_t)it->u.light.dir[i]);
        }
        break;
    case MSG_ST_MATERIAL:
        v[MSG_ST_MATERIAL_INDEX] = it->u.material.index;
        memcpy(v + MSG_ST_MATERIAL_RGB, it->u.material.rgb, 3);
        wire_put16(v + MSG_ST_MATERIAL_KA, it->u.material.ka);
        wire_put16(v + MSG_ST_MATERIAL_KD, it->u.material.kd);
        wire_put16(v + MSG_ST_MATERIAL_KS, it->u.material.ks);
        wire_put16(v + MSG_ST_MATERIAL_SHININESS, it->u.material.shininess);
        break;
    case MSG_ST_VIEWPORT:
        wire_put16(v + MSG_ST_VIEWPORT_WIDTH, it->u.viewport.w);
        wire_put16(v + MSG_ST_VIEWPORT_HEIGHT, it->u.viewport.h);
        break;
    case MSG_ST_SHADING:
        v[MSG_ST_SHADING_METHOD] = it->u.shading.method;
        v[MSG_ST_SHADING_BRDF] = it->u.shading.brdf;
        break;
    case MSG_ST_CLEAR:
        memcpy(v + MSG_ST_CLEAR_RGB, it->u.clear.rgb, 3);
        wire_put32(v + MSG_ST_CLEAR_DEPTH, it->u.clear.depth);
        break;
    default:
        return -EINVAL;
    }
    if (tlv_put(p, cap, len, it->type, v, n) < 0) {
        return -EMSGSIZE;
    }
    return (int)*len;
}

int
msg_state_next(const uint8_t *p, size_t len, size_t *off, struct msg_state_item *it)
{
    uint8_t type, n;
    const uint8_t *v;
    int r = tlv_next(p, len, off, &type, &v, &n);

    if (r <= 0) {
        return r;
    }
    memset(it, 0, sizeof(*it));
    it->type = type;
    if (state_size(type) == 0) {
        return 1; /* unknown: skipped by the caller */
    }
    if (n != state_size(type)) {
        return -EBADMSG;
    }
    switch (type) {
    case MSG_ST_LIGHT:
        it->u.light.index = v[MSG_ST_LIGHT_INDEX];
        for (int i = 0; i < 3; i++) {
            it->u.light.dir[i] = (int16_t)wire_get16(v + MSG_ST_LIGHT_DIR + 2 * i);
        }
        break;
    case MSG_ST_MATERIAL:
        it->u.material.index = v[MSG_ST_MATERIAL_INDEX];
        memcpy(it->u.material.rgb, v + MSG_ST_MATERIAL_RGB, 3);
        it->u.material.ka = wire_get16(v + MSG_ST_MATERIAL_KA);
        it->u.material.kd = wire_get16(v + MSG_ST_MATERIAL_KD);
        it->u.material.ks = wire_get16(v + MSG_ST_MATERIAL_KS);
        it->u.material.shininess = wire_get16(v + MSG_ST_MATERIAL_SHININESS);
        break;
    case MSG_ST_VIEWPORT:
        it->u.viewport.w = wire_get16(v + MSG_ST_VIEWPORT_WIDTH);
        it->u.viewport.h = wire_get16(v + MSG_ST_VIEWPORT_HEIGHT);
        break;
    case MSG_ST_SHADING:
        it->u.shading.method = v[MSG_ST_SHADING_METHOD];
        it->u.shading.brdf = v[MSG_ST_SHADING_BRDF];
        break;
    default: /* MSG_ST_CLEAR */
        memcpy(it->u.clear.rgb, v + MSG_ST_CLEAR_RGB, 3);
        it->u.clear.depth = wire_get32(v + MSG_ST_CLEAR_DEPTH);
        break;
    }
    return 1;
}

/* ---- TRI_BATCH ---- */

size_t
msg_tri_size(uint8_t format)
{
    switch (format) {
    case MSG_TRI_FMT_LIT:
        return MSG_TRI_LIT_SIZE;
    case MSG_TRI_FMT_RGB:
        return MSG_TRI_RGB_SIZE;
    default:
        return 0;
    }
}

int
msg_tri_batch_hdr_put(uint8_t *p, size_t cap, const struct msg_tri_batch *m)
{
    int n = need(cap, MSG_TRI_BATCH_HDR_SIZE);

    if (n < 0) {
        return n;
    }
    if (m->count == 0 || m->count > 15 || m->format > 15) {
        return -EINVAL;
    }
    p[MSG_TRI_BATCH_HDR_FRAME_ID] = (uint8_t)(m->frame_id & MSG_TRI_BATCH_ID_MASK);
    wire_put16(p + MSG_TRI_BATCH_HDR_FIRST_INDEX,
               (uint16_t)(m->first_index & MSG_TRI_BATCH_INDEX_MASK));
    p[MSG_TRI_BATCH_HDR_COUNT_FORMAT] = (uint8_t)(m->count | (m->format << 4));
    return n;
}

/* Vertex k's position in a record of the format. */
static size_t
tri_pos_off(uint8_t format, int k)
{
    return format == MSG_TRI_FMT_LIT
               ? MSG_TRI_LIT_POS + (size_t)k * MSG_TRI_POS_SIZE
               : MSG_TRI_RGB_V + (size_t)k * MSG_TRI_RGB_VERTEX_SIZE + MSG_TRI_RGB_VERTEX_POS;
}

int
msg_tri_put(uint8_t *p, size_t cap, const struct msg_tri *t)
{
    size_t n = msg_tri_size(t->format);

    if (n == 0 || cap < n) {
        return -EINVAL;
    }
    for (int i = 0; i < 3; i++) {
        uint8_t *q = p + tri_pos_off(t->format, i);

        wire_put16(q + MSG_TRI_POS_X, (uint16_t)t->v[i].x);
        wire_put16(q + MSG_TRI_POS_Y, (uint16_t)t->v[i].y);
        wire_put32(q + MSG_TRI_POS_Z, t->v[i].z);
        if (t->format == MSG_TRI_FMT_RGB) {
            uint8_t *rv = p + MSG_TRI_RGB_V + (size_t)i * MSG_TRI_RGB_VERTEX_SIZE;

            memcpy(rv + MSG_TRI_RGB_VERTEX_RGB, t->v[i].rgb, 3);
            rv[MSG_TRI_RGB_VERTEX_RSVD] = 0;
        } else {
            for (int k = 0; k < 3; k++) {
                wire_put16(p + MSG_TRI_LIT_NORMAL + 2 * (3 * i + k), (uint16_t)t->v[i].n[k]);
            }
        }
    }
    if (t->format == MSG_TRI_FMT_LIT) {
        wire_put16(p + MSG_TRI_LIT_MATERIAL, t->material);
    }
    return (int)n;
}

int
msg_tri_batch_get(const uint8_t *p, size_t len, struct msg_tri_batch *m)
{
    size_t sz;

    if (len < MSG_TRI_BATCH_HDR_SIZE) {
        return -EBADMSG;
    }
    m->frame_id = p[MSG_TRI_BATCH_HDR_FRAME_ID];
    m->first_index = wire_get16(p + MSG_TRI_BATCH_HDR_FIRST_INDEX);
    m->count = p[MSG_TRI_BATCH_HDR_COUNT_FORMAT] & 0x0Fu;
    m->format = p[MSG_TRI_BATCH_HDR_COUNT_FORMAT] >> 4;
    sz = msg_tri_size(m->format);
    if (sz == 0 || m->count == 0 || len != MSG_TRI_BATCH_HDR_SIZE + (size_t)m->count * sz) {
        return -EBADMSG;
    }
    m->records = p + MSG_TRI_BATCH_HDR_SIZE;
    return 0;
}

void
msg_tri_get(const struct msg_tri_batch *m, unsigned i, struct msg_tri *t)
{
    size_t sz = msg_tri_size(m->format);
    const uint8_t *p = m->records + (size_t)i * sz;

    memset(t, 0, sizeof(*t));
    t->format = m->format;
    for (int k = 0; k < 3; k++) {
        const uint8_t *q = p + tri_pos_off(m->format, k);

        t->v[k].x = (int16_t)wire_get16(q + MSG_TRI_POS_X);
        t->v[k].y = (int16_t)wire_get16(q + MSG_TRI_POS_Y);
        t->v[k].z = wire_get32(q + MSG_TRI_POS_Z);
        if (m->format == MSG_TRI_FMT_RGB) {
            memcpy(t->v[k].rgb, p + MSG_TRI_RGB_V + (size_t)k * MSG_TRI_RGB_VERTEX_SIZE +
                                    MSG_TRI_RGB_VERTEX_RGB,
                   3);
        } else {
            for (int c = 0; c < 3; c++) {
                t->v[k].n[c] = (int16_t)wire_get16(p + MSG_TRI_LIT_NORMAL + 2 * (3 * k + c));
            }
        }
    }
    if (m->format == MSG_TRI_FMT_LIT) {
        t->material = wire_get16(p + MSG_TRI_LIT_MATERIAL);
    }
}

/* ---- STATUS ---- */

int
msg_status_append(uint8_t *p, size_t cap, size_t *len, uint8_t id, uint32_t value)
{
    uint8_t v[MSG_TLV_COUNTER_SIZE];

    wire_put32(v + MSG_TLV_COUNTER_VALUE, value);
    if (tlv_put(p, cap, len, id, v, MSG_TLV_COUNTER_SIZE) < 0) {
        return -EMSGSIZE;
    }
    return (int)*len;
}

int
msg_status_next(const uint8_t *p, size_t len, size_t *off, uint8_t *id, uint32_t *value)
{
    uint8_t type, n;
    const uint8_t *v;
    int r;

    while ((r = tlv_next(p, len, off, &type, &v, &n)) > 0) {
        if (n == MSG_TLV_COUNTER_SIZE) {
            *id = type;
            *value = wire_get32(v + MSG_TLV_COUNTER_VALUE);
            return 1;
        }
    }
    return r;
}

const char *
msg_status_name(uint8_t id)
{
    switch (id) {
#define MSG_STATUS_CASE_(name, value, lower, doc) \
    case value:                                   \
        return #lower;
        MSG_STATUS_LIST(MSG_STATUS_CASE_)
#undef MSG_STATUS_CASE_
    default:
        return wire_ctr_name(id);
    }
}
