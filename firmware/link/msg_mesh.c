/*
 * firmware/link/msg_mesh.c - the retained-mesh payloads' codecs (msg_mesh.h), offsets from
 * firmware/link/gen/msg_layout.h.
 */
#include "firmware/link/msg_mesh.h"

#include <errno.h>
#include <string.h>

#include "firmware/link/crc32c.h"

int
msg_mesh_layout(uint32_t nvert, uint32_t ntri, uint8_t idx_bits, uint8_t flags,
                struct msg_mesh_layout *l)
{
    uint64_t nrm = (uint64_t)nvert * 12u, idx = nrm + (uint64_t)nvert * 6u;
    uint64_t mat, total;

    if (idx_bits != 16 && idx_bits != 32) {
        return -EINVAL;
    }
    idx = (idx + 3u) & ~(uint64_t)3u;
    mat = idx + (uint64_t)ntri * 3u * (idx_bits / 8u);
    total = mat + ((flags & MSG_MESH_F_MATERIALS) ? (uint64_t)ntri * 2u : 0u);
    if (total > UINT32_MAX) {
        return -EINVAL;
    }
    l->nrm = (uint32_t)nrm;
    l->idx = (uint32_t)idx;
    l->mat = (uint32_t)mat;
    l->total = (uint32_t)total;
    return 0;
}

int
msg_mesh_begin_put(uint8_t *p, size_t cap, const struct msg_mesh_begin *m)
{
    if (cap < MSG_MESH_BEGIN_SIZE) {
        return -EMSGSIZE;
    }
    p[MSG_MESH_BEGIN_MESH] = m->mesh;
    p[MSG_MESH_BEGIN_IDX_BITS] = m->idx_bits;
    p[MSG_MESH_BEGIN_FLAGS] = m->flags;
    p[MSG_MESH_BEGIN_RSVD] = 0;
    wire_put32(p + MSG_MESH_BEGIN_NVERT, m->nvert);
    wire_put32(p + MSG_MESH_BEGIN_NTRI, m->ntri);
    wire_put32(p + MSG_MESH_BEGIN_KEY, m->key);
    return (int)MSG_MESH_BEGIN_SIZE;
}

int
msg_mesh_begin_get(const uint8_t *p, size_t len, struct msg_mesh_begin *m)
{
    if (len != MSG_MESH_BEGIN_SIZE) {
        return -EBADMSG;
    }
    m->mesh = p[MSG_MESH_BEGIN_MESH];
    m->idx_bits = p[MSG_MESH_BEGIN_IDX_BITS];
    m->flags = p[MSG_MESH_BEGIN_FLAGS];
    m->nvert = wire_get32(p + MSG_MESH_BEGIN_NVERT);
    m->ntri = wire_get32(p + MSG_MESH_BEGIN_NTRI);
    m->key = wire_get32(p + MSG_MESH_BEGIN_KEY);
    return 0;
}

int
msg_mesh_data_put(uint8_t *p, size_t cap, uint8_t mesh, uint32_t offset, const uint8_t *data,
                  size_t n)
{
    if (n > MSG_MESH_CHUNK_MAX || cap < MSG_MESH_DATA_HDR_SIZE + n) {
        return -EMSGSIZE;
    }
    memset(p, 0, MSG_MESH_DATA_HDR_SIZE);
    p[MSG_MESH_DATA_HDR_MESH] = mesh;
    wire_put32(p + MSG_MESH_DATA_HDR_OFFSET, offset);
    wire_put32(p + MSG_MESH_DATA_HDR_CRC, crc32c(data, n));
    memcpy(p + MSG_MESH_DATA_HDR_SIZE, data, n);
    return (int)(MSG_MESH_DATA_HDR_SIZE + n);
}

int
msg_mesh_data_get(const uint8_t *p, size_t len, struct msg_mesh_data *m)
{
    if (len < MSG_MESH_DATA_HDR_SIZE || len - MSG_MESH_DATA_HDR_SIZE > MSG_MESH_CHUNK_MAX) {
        return -EBADMSG;
    }
    m->mesh = p[MSG_MESH_DATA_HDR_MESH];
    m->offset = wire_get32(p + MSG_MESH_DATA_HDR_OFFSET);
    m->crc = wire_get32(p + MSG_MESH_DATA_HDR_CRC);
    m->data = p + MSG_MESH_DATA_HDR_SIZE;
    m->n = (uint16_t)(len - MSG_MESH_DATA_HDR_SIZE);
    return 0;
}

int
msg_mesh_ref_put(uint8_t *p, size_t cap, uint8_t mesh)
{
    if (cap < MSG_MESH_REF_SIZE) {
        return -EMSGSIZE;
    }
    p[MSG_MESH_REF_MESH] = mesh;
    return (int)MSG_MESH_REF_SIZE;
}

int
msg_mesh_ref_get(const uint8_t *p, size_t len, uint8_t *mesh)
{
    if (len != MSG_MESH_REF_SIZE) {
        return -EBADMSG;
    }
    *mesh = p[MSG_MESH_REF_MESH];
    return 0;
}

int
msg_draw_put(uint8_t *p, size_t cap, const struct msg_draw *m)
{
    if (cap < MSG_DRAW_SIZE) {
        return -EMSGSIZE;
    }
    memset(p, 0, MSG_DRAW_SIZE);
    wire_put32(p + MSG_DRAW_FRAME_ID, m->frame_id);
    p[MSG_DRAW_MESH] = m->mesh;
    p[MSG_DRAW_FLAGS] = m->flags;
    for (unsigned i = 0; i < 9; i++) {
        wire_put32(p + MSG_DRAW_M + 4u * i, (uint32_t)m->m[i / 3][i % 3]);
    }
    for (unsigned i = 0; i < 3; i++) {
        wire_put32(p + MSG_DRAW_T + 4u * i, (uint32_t)m->t[i]);
    }
    wire_put32(p + MSG_DRAW_FOCAL, m->focal);
    wire_put32(p + MSG_DRAW_NEAR, (uint32_t)m->near);
    wire_put32(p + MSG_DRAW_FAR, (uint32_t)m->far);
    return (int)MSG_DRAW_SIZE;
}

int
msg_draw_get(const uint8_t *p, size_t len, struct msg_draw *m)
{
    if (len != MSG_DRAW_SIZE) {
        return -EBADMSG;
    }
    m->frame_id = wire_get32(p + MSG_DRAW_FRAME_ID);
    m->mesh = p[MSG_DRAW_MESH];
    m->flags = p[MSG_DRAW_FLAGS];
    for (unsigned i = 0; i < 9; i++) {
        m->m[i / 3][i % 3] = (int32_t)wire_get32(p + MSG_DRAW_M + 4u * i);
    }
    for (unsigned i = 0; i < 3; i++) {
        m->t[i] = (int32_t)wire_get32(p + MSG_DRAW_T + 4u * i);
    }
    m->focal = wire_get32(p + MSG_DRAW_FOCAL);
    m->near = (int32_t)wire_get32(p + MSG_DRAW_NEAR);
    m->far = (int32_t)wire_get32(p + MSG_DRAW_FAR);
    return 0;
}

int
msg_mesh_status_put(uint8_t *p, size_t cap, const struct msg_mesh_status *m)
{
    if (cap < MSG_MESH_STATUS_SIZE) {
        return -EMSGSIZE;
    }
    p[MSG_MESH_STATUS_MESH] = m->mesh;
    p[MSG_MESH_STATUS_STATE] = m->state;
    p[MSG_MESH_STATUS_IDX_BITS] = m->idx_bits;
    p[MSG_MESH_STATUS_FLAGS] = m->flags;
    wire_put32(p + MSG_MESH_STATUS_NVERT, m->nvert);
    wire_put32(p + MSG_MESH_STATUS_NTRI, m->ntri);
    wire_put32(p + MSG_MESH_STATUS_KEY, m->key);
    wire_put32(p + MSG_MESH_STATUS_RECEIVED, m->received);
    wire_put32(p + MSG_MESH_STATUS_TOTAL, m->total);
    return (int)MSG_MESH_STATUS_SIZE;
}

static void
status_read(const uint8_t *p, struct msg_mesh_status *m)
{
    m->mesh = p[MSG_MESH_STATUS_MESH];
    m->state = p[MSG_MESH_STATUS_STATE];
    m->idx_bits = p[MSG_MESH_STATUS_IDX_BITS];
    m->flags = p[MSG_MESH_STATUS_FLAGS];
    m->nvert = wire_get32(p + MSG_MESH_STATUS_NVERT);
    m->ntri = wire_get32(p + MSG_MESH_STATUS_NTRI);
    m->key = wire_get32(p + MSG_MESH_STATUS_KEY);
    m->received = wire_get32(p + MSG_MESH_STATUS_RECEIVED);
    m->total = wire_get32(p + MSG_MESH_STATUS_TOTAL);
}

int
msg_mesh_status_get(const uint8_t *p, size_t len, struct msg_mesh_status *m)
{
    if (len != MSG_MESH_STATUS_SIZE) {
        return -EBADMSG;
    }
    status_read(p, m);
    return 0;
}

int
msg_mesh_list_get(const uint8_t *p, size_t len, unsigned i, struct msg_mesh_status *m)
{
    if (len % MSG_MESH_STATUS_SIZE != 0 || i >= len / MSG_MESH_STATUS_SIZE) {
        return -EBADMSG;
    }
    status_read(p + i * MSG_MESH_STATUS_SIZE, m);
    return 0;
}

void
msg_tlv_mesh_put(uint8_t *v, const struct msg_hello_ack *m)
{
    wire_put32(v + MSG_TLV_MESH_MAX_VERTICES, m->mesh_max_vert);
    wire_put32(v + MSG_TLV_MESH_MAX_TRIANGLES, m->mesh_max_tri);
    wire_put32(v + MSG_TLV_MESH_ARENA_BYTES, m->mesh_arena);
    v[MSG_TLV_MESH_SLOTS] = m->mesh_slots;
}

void
msg_tlv_mesh_get(const uint8_t *v, struct msg_hello_ack *m)
{
    m->mesh_max_vert = wire_get32(v + MSG_TLV_MESH_MAX_VERTICES);
    m->mesh_max_tri = wire_get32(v + MSG_TLV_MESH_MAX_TRIANGLES);
    m->mesh_arena = wire_get32(v + MSG_TLV_MESH_ARENA_BYTES);
    m->mesh_slots = v[MSG_TLV_MESH_SLOTS];
}
