/*
 * firmware/link/msg.c - encoders and bounds-checked decoders of every TRILINK payload.
 *
 * Every decoder checks the exact length (or, for TLV payloads, each TLV against what is left)
 * before it reads; every encoder checks the capacity before it writes.
 */
#include "firmware/link/msg.h"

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
    p[0] = m->proto_min;
    p[1] = m->proto_max;
    wire_put16(p + 2, m->board);
    wire_put32(p + 4, m->boot_id);
    return n;
}

int
msg_announce_get(const uint8_t *p, size_t len, struct msg_announce *m)
{
    /* Longer ANNOUNCEs from later minor versions are accepted; the known prefix is read. */
    if (len < MSG_ANNOUNCE_SIZE) {
        return -EBADMSG;
    }
    m->proto_min = p[0];
    m->proto_max = p[1];
    m->board = wire_get16(p + 2);
    m->boot_id = wire_get32(p + 4);
    return 0;
}

int
msg_hello_put(uint8_t *p, size_t cap, const struct msg_hello *m)
{
    size_t len = 4;

    if (cap < len) {
        return -EMSGSIZE;
    }
    wire_put16(p, m->nonce);
    p[2] = m->proto_min;
    p[3] = m->proto_max;
    if (m->rx_slots != 0 && tlv_put(p, cap, &len, MSG_TLV_RX_SLOTS, &m->rx_slots, 1) < 0) {
        return -EMSGSIZE;
    }
    return (int)len;
}

int
msg_hello_get(const uint8_t *p, size_t len, struct msg_hello *m)
{
    size_t off = 4;
    uint8_t type, n;
    const uint8_t *val;
    int r;

    if (len < 4) {
        return -EBADMSG;
    }
    m->nonce = wire_get16(p);
    m->proto_min = p[2];
    m->proto_max = p[3];
    m->rx_slots = 0;
    while ((r = tlv_next(p, len, &off, &type, &val, &n)) > 0) {
        if (type == MSG_TLV_RX_SLOTS && n >= 1) {
            m->rx_slots = val[0];
        }
    }
    return r;
}

int
msg_hello_ack_put(uint8_t *p, size_t cap, const struct msg_hello_ack *m)
{
    uint8_t v[12];
    size_t len = 10, fw_n;

    if (cap < len) {
        return -EMSGSIZE;
    }
    wire_put16(p, m->nonce);
    p[2] = m->major;
    p[3] = m->minor;
    p[4] = m->session;
    p[5] = 0;
    wire_put32(p + 6, m->boot_id);

    v[0] = m->major;
    v[1] = m->minor;
    if (tlv_put(p, cap, &len, MSG_TLV_PROTO, v, 2) < 0) {
        return -EMSGSIZE;
    }
    wire_put16(v, m->board_vendor);
    wire_put16(v + 2, m->board_id);
    v[4] = m->board_rev;
    if (tlv_put(p, cap, &len, MSG_TLV_BOARD, v, 5) < 0) {
        return -EMSGSIZE;
    }
    fw_n = strnlen(m->fw_id, MSG_FW_ID_MAX);
    if (tlv_put(p, cap, &len, MSG_TLV_FW, (const uint8_t *)m->fw_id, fw_n) < 0) {
        return -EMSGSIZE;
    }
    wire_put32(v, m->boot_id);
    if (tlv_put(p, cap, &len, MSG_TLV_BOOT_ID, v, 4) < 0) {
        return -EMSGSIZE;
    }
    wire_put16(v, m->max_frame);
    if (tlv_put(p, cap, &len, MSG_TLV_MAX_FRAME, v, 2) < 0) {
        return -EMSGSIZE;
    }
    if (tlv_put(p, cap, &len, MSG_TLV_RX_SLOTS, &m->rx_slots, 1) < 0) {
        return -EMSGSIZE;
    }
    wire_put32(v, m->features);
    if (tlv_put(p, cap, &len, MSG_TLV_FEATURES, v, 4) < 0) {
        return -EMSGSIZE;
    }
    wire_put32(v, m->max_tris);
    v[4] = m->n_materials;
    v[5] = m->n_lights;
    wire_put16(v + 6, m->fb_w);
    wire_put16(v + 8, m->fb_h);
    v[10] = m->fb_format;
    v[11] = m->fb_bpp;
    if (tlv_put(p, cap, &len, MSG_TLV_LIMITS, v, 12) < 0) {
        return -EMSGSIZE;
    }
    wire_put32(v, m->rast_id);
    wire_put32(v + 4, m->rast_version);
    if (tlv_put(p, cap, &len, MSG_TLV_RAST, v, 8) < 0) {
        return -EMSGSIZE;
    }
    return (int)len;
}

int
msg_hello_ack_get(const uint8_t *p, size_t len, struct msg_hello_ack *m)
{
    size_t off = 10;
    uint8_t type, n;
    const uint8_t *v;
    int r;

    if (len < 10) {
        return -EBADMSG;
    }
    memset(m, 0, sizeof(*m));
    m->nonce = wire_get16(p);
    m->major = p[2];
    m->minor = p[3];
    m->session = p[4];
    m->boot_id = wire_get32(p + 6);
    /* A TLV shorter than the layout we know is ignored (as unknown); longer is fine. */
    while ((r = tlv_next(p, len, &off, &type, &v, &n)) > 0) {
        switch (type) {
        case MSG_TLV_BOARD:
            if (n >= 5) {
                m->board_vendor = wire_get16(v);
                m->board_id = wire_get16(v + 2);
                m->board_rev = v[4];
            }
            break;
        case MSG_TLV_FW:
            memcpy(m->fw_id, v, n < MSG_FW_ID_MAX ? n : MSG_FW_ID_MAX);
            break;
        case MSG_TLV_MAX_FRAME:
            if (n >= 2) {
                m->max_frame = wire_get16(v);
            }
            break;
        case MSG_TLV_RX_SLOTS:
            if (n >= 1) {
                m->rx_slots = v[0];
            }
            break;
        case MSG_TLV_FEATURES:
            if (n >= 4) {
                m->features = wire_get32(v);
            }
            break;
        case MSG_TLV_LIMITS:
            if (n >= 12) {
                m->max_tris = wire_get32(v);
                m->n_materials = v[4];
                m->n_lights = v[5];
                m->fb_w = wire_get16(v + 6);
                m->fb_h = wire_get16(v + 8);
                m->fb_format = v[10];
                m->fb_bpp = v[11];
            }
            break;
        case MSG_TLV_RAST:
            if (n >= 8) {
                m->rast_id = wire_get32(v);
                m->rast_version = wire_get32(v + 4);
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
    wire_put32(p, m->token);
    wire_put32(p + 4, m->boot_id);
    wire_put16(p + 8, m->ack);
    p[10] = m->credit;
    p[11] = 0;
    return n;
}

int
msg_ping_get(const uint8_t *p, size_t len, struct msg_ping *m)
{
    if (len < MSG_PING_SIZE) {
        return -EBADMSG;
    }
    m->token = wire_get32(p);
    m->boot_id = wire_get32(p + 4);
    m->ack = wire_get16(p + 8);
    m->credit = p[10];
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
    wire_put32(p, m->sack);
    p[4] = m->rx_errors;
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
    m->sack = wire_get32(p);
    m->rx_errors = p[4];
    return 0;
}

int
msg_error_put(uint8_t *p, size_t cap, const struct msg_error *m)
{
    int n = need(cap, MSG_ERROR_SIZE);

    if (n < 0) {
        return n;
    }
    wire_put16(p, m->code);
    p[2] = m->ref_type;
    p[3] = 0;
    wire_put16(p + 4, m->ref_seq);
    wire_put32(p + 6, m->detail);
    return n;
}

int
msg_error_get(const uint8_t *p, size_t len, struct msg_error *m)
{
    if (len < MSG_ERROR_SIZE) {
        return -EBADMSG;
    }
    m->code = wire_get16(p);
    m->ref_type = p[2];
    m->ref_seq = wire_get16(p + 4);
    m->detail = wire_get32(p + 6);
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
    wire_put32(p, m->frame_id);
    p[4] = m->flags;
    p[5] = p[6] = p[7] = 0;
    return n;
}

int
msg_begin_frame_get(const uint8_t *p, size_t len, struct msg_begin_frame *m)
{
    if (len != MSG_BEGIN_FRAME_SIZE) {
        return -EBADMSG;
    }
    m->frame_id = wire_get32(p);
    m->flags = p[4];
    return 0;
}

int
msg_end_frame_put(uint8_t *p, size_t cap, const struct msg_end_frame *m)
{
    int n = need(cap, MSG_END_FRAME_SIZE);

    if (n < 0) {
        return n;
    }
    wire_put32(p, m->frame_id);
    wire_put32(p + 4, m->tri_count);
    wire_put32(p + 8, m->stream_crc);
    return n;
}

int
msg_end_frame_get(const uint8_t *p, size_t len, struct msg_end_frame *m)
{
    if (len != MSG_END_FRAME_SIZE) {
        return -EBADMSG;
    }
    m->frame_id = wire_get32(p);
    m->tri_count = wire_get32(p + 4);
    m->stream_crc = wire_get32(p + 8);
    return 0;
}

int
msg_frame_result_put(uint8_t *p, size_t cap, const struct msg_frame_result *m)
{
    int n = need(cap, MSG_FRAME_RESULT_SIZE);

    if (n < 0) {
        return n;
    }
    wire_put32(p, m->frame_id);
    wire_put16(p + 4, m->status);
    wire_put16(p + 6, m->rast_status);
    wire_put32(p + 8, m->tri_count);
    wire_put32(p + 12, m->tris_drawn);
    wire_put32(p + 16, m->stream_crc);
    wire_put32(p + 20, m->fb_crc);
    wire_put64(p + 24, m->cpu_instr);
    wire_put64(p + 32, m->link_instr);
    wire_put64(p + 40, m->rast_cycles);
    wire_put32(p + 48, m->rast_pixels);
    wire_put16(p + 52, m->fb_w);
    wire_put16(p + 54, m->fb_h);
    wire_put32(p + 56, m->rejected);
    return n;
}

int
msg_frame_result_get(const uint8_t *p, size_t len, struct msg_frame_result *m)
{
    if (len < MSG_FRAME_RESULT_SIZE) {
        return -EBADMSG;
    }
    m->frame_id = wire_get32(p);
    m->status = wire_get16(p + 4);
    m->rast_status = wire_get16(p + 6);
    m->tri_count = wire_get32(p + 8);
    m->tris_drawn = wire_get32(p + 12);
    m->stream_crc = wire_get32(p + 16);
    m->fb_crc = wire_get32(p + 20);
    m->cpu_instr = wire_get64(p + 24);
    m->link_instr = wire_get64(p + 32);
    m->rast_cycles = wire_get64(p + 40);
    m->rast_pixels = wire_get32(p + 48);
    m->fb_w = wire_get16(p + 52);
    m->fb_h = wire_get16(p + 54);
    m->rejected = wire_get32(p + 56);
    return 0;
}

int
msg_readback_req_put(uint8_t *p, size_t cap, const struct msg_readback_req *m)
{
    int n = need(cap, MSG_READBACK_REQ_SIZE);

    if (n < 0) {
        return n;
    }
    wire_put32(p, m->frame_id);
    wire_put32(p + 4, m->offset);
    wire_put32(p + 8, m->length);
    return n;
}

int
msg_readback_req_get(const uint8_t *p, size_t len, struct msg_readback_req *m)
{
    if (len != MSG_READBACK_REQ_SIZE) {
        return -EBADMSG;
    }
    m->frame_id = wire_get32(p);
    m->offset = wire_get32(p + 4);
    m->length = wire_get32(p + 8);
    return 0;
}

int
msg_readback_data_put(uint8_t *p, size_t cap, uint32_t offset, const uint8_t *data, size_t n)
{
    int len = need(cap, MSG_READBACK_HDR + n);

    if (len < 0) {
        return len;
    }
    wire_put32(p, offset);
    memcpy(p + MSG_READBACK_HDR, data, n);
    return len;
}

int
msg_readback_data_get(const uint8_t *p, size_t len, struct msg_readback_data *m)
{
    if (len < MSG_READBACK_HDR || len > LINK_MAX_PAYLOAD) {
        return -EBADMSG;
    }
    m->offset = wire_get32(p);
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
        return 7;
    case MSG_ST_MATERIAL:
        return 12;
    case MSG_ST_VIEWPORT:
        return 4;
    case MSG_ST_SHADING:
        return 2;
    case MSG_ST_CLEAR:
        return 8;
    default:
        return 0;
    }
}

int
msg_state_append(uint8_t *p, size_t cap, size_t *len, const struct msg_state_item *it)
{
    uint8_t v[12] = {0};
    size_t n = state_size(it->type);

    switch (it->type) {
    case MSG_ST_LIGHT:
        v[0] = it->u.light.index;
        for (int i = 0; i < 3; i++) {
            wire_put16(v + 1 + 2 * i, (uint16_t)it->u.light.dir[i]);
        }
        break;
    case MSG_ST_MATERIAL:
        v[0] = it->u.material.index;
        memcpy(v + 1, it->u.material.rgb, 3);
        wire_put16(v + 4, it->u.material.ka);
        wire_put16(v + 6, it->u.material.kd);
        wire_put16(v + 8, it->u.material.ks);
        wire_put16(v + 10, it->u.material.shininess);
        break;
    case MSG_ST_VIEWPORT:
        wire_put16(v, it->u.viewport.w);
        wire_put16(v + 2, it->u.viewport.h);
        break;
    case MSG_ST_SHADING:
        v[0] = it->u.shading.method;
        v[1] = it->u.shading.brdf;
        break;
    case MSG_ST_CLEAR:
        memcpy(v, it->u.clear.rgb, 3);
        wire_put32(v + 4, it->u.clear.depth);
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
        it->u.light.index = v[0];
        for (int i = 0; i < 3; i++) {
            it->u.light.dir[i] = (int16_t)wire_get16(v + 1 + 2 * i);
        }
        break;
    case MSG_ST_MATERIAL:
        it->u.material.index = v[0];
        memcpy(it->u.material.rgb, v + 1, 3);
        it->u.material.ka = wire_get16(v + 4);
        it->u.material.kd = wire_get16(v + 6);
        it->u.material.ks = wire_get16(v + 8);
        it->u.material.shininess = wire_get16(v + 10);
        break;
    case MSG_ST_VIEWPORT:
        it->u.viewport.w = wire_get16(v);
        it->u.viewport.h = wire_get16(v + 2);
        break;
    case MSG_ST_SHADING:
        it->u.shading.method = v[0];
        it->u.shading.brdf = v[1];
        break;
    default: /* MSG_ST_CLEAR */
        memcpy(it->u.clear.rgb, v, 3);
        it->u.clear.depth = wire_get32(v + 4);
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
    int n = need(cap, MSG_TRI_BATCH_HDR);

    if (n < 0) {
        return n;
    }
    if (m->count == 0 || m->count > 15 || m->format > 15) {
        return -EINVAL;
    }
    p[0] = (uint8_t)(m->frame_id & MSG_TRI_BATCH_ID_MASK);
    wire_put16(p + 1, (uint16_t)(m->first_index & MSG_TRI_BATCH_INDEX_MASK));
    p[3] = (uint8_t)(m->count | (m->format << 4));
    return n;
}

int
msg_tri_put(uint8_t *p, size_t cap, const struct msg_tri *t)
{
    size_t n = msg_tri_size(t->format);

    if (n == 0 || cap < n) {
        return -EINVAL;
    }
    for (int i = 0; i < 3; i++) {
        uint8_t *q = (t->format == MSG_TRI_FMT_LIT) ? p + 8 * i : p + 12 * i;

        wire_put16(q, (uint16_t)t->v[i].x);
        wire_put16(q + 2, (uint16_t)t->v[i].y);
        wire_put32(q + 4, t->v[i].z);
        if (t->format == MSG_TRI_FMT_RGB) {
            memcpy(q + 8, t->v[i].rgb, 3);
            q[11] = 0;
        } else {
            for (int k = 0; k < 3; k++) {
                wire_put16(p + 24 + 6 * i + 2 * k, (uint16_t)t->v[i].n[k]);
            }
        }
    }
    if (t->format == MSG_TRI_FMT_LIT) {
        wire_put16(p + 42, t->material);
    }
    return (int)n;
}

int
msg_tri_batch_get(const uint8_t *p, size_t len, struct msg_tri_batch *m)
{
    size_t sz;

    if (len < MSG_TRI_BATCH_HDR) {
        return -EBADMSG;
    }
    m->frame_id = p[0];
    m->first_index = wire_get16(p + 1);
    m->count = p[3] & 0x0Fu;
    m->format = p[3] >> 4;
    sz = msg_tri_size(m->format);
    if (sz == 0 || m->count == 0 || len != MSG_TRI_BATCH_HDR + (size_t)m->count * sz) {
        return -EBADMSG;
    }
    m->records = p + MSG_TRI_BATCH_HDR;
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
        const uint8_t *q = (m->format == MSG_TRI_FMT_LIT) ? p + 8 * k : p + 12 * k;

        t->v[k].x = (int16_t)wire_get16(q);
        t->v[k].y = (int16_t)wire_get16(q + 2);
        t->v[k].z = wire_get32(q + 4);
        if (m->format == MSG_TRI_FMT_RGB) {
            memcpy(t->v[k].rgb, q + 8, 3);
        } else {
            for (int c = 0; c < 3; c++) {
                t->v[k].n[c] = (int16_t)wire_get16(p + 24 + 6 * k + 2 * c);
            }
        }
    }
    if (m->format == MSG_TRI_FMT_LIT) {
        t->material = wire_get16(p + 42);
    }
}

/* ---- STATUS ---- */

int
msg_status_append(uint8_t *p, size_t cap, size_t *len, uint8_t id, uint32_t value)
{
    uint8_t v[4];

    wire_put32(v, value);
    if (tlv_put(p, cap, len, id, v, 4) < 0) {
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
        if (n == 4) {
            *id = type;
            *value = wire_get32(v);
            return 1;
        }
    }
    return r;
}
