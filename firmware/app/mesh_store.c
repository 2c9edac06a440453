/*
 * firmware/app/mesh_store.c - the retained-mesh store (mesh_store.h): slots in one packed arena,
 * the chunked upload and its checks.
 */
#include "firmware/app/mesh_store.h"

#include <string.h>

#include "firmware/link/crc32c.h"

void
mesh_store_init(struct mesh_store *s, uint8_t *arena, uint32_t size, uint32_t max_vert,
                uint32_t max_tri)
{
    memset(s, 0, sizeof(*s));
    s->arena = arena;
    s->size = size & ~3u;
    s->max_vert = max_vert;
    s->max_tri = max_tri;
    for (unsigned i = 0; i < MESH_STORE_SLOTS; i++) {
        s->slot[i].st.mesh = (uint8_t)i;
    }
}

static uint32_t
span(const struct mesh_slot *sl)
{
    return (sl->lay.total + 3u) & ~3u;
}

/* The vx_mesh pointers of slot sl into the arena (after an upload or a move). */
static void
point(struct mesh_store *s, struct mesh_slot *sl)
{
    uint8_t *base = s->arena + sl->off;

    sl->vx.nvert = sl->st.nvert;
    sl->vx.ntri = sl->st.ntri;
    sl->vx.pos = (const int32_t(*)[3])(void *)base;
    sl->vx.nrm = (const int16_t(*)[3])(void *)(base + sl->lay.nrm);
    sl->vx.idx = base + sl->lay.idx;
    sl->vx.idx_bits = sl->st.idx_bits;
    sl->vx.material = (sl->st.flags & MSG_MESH_F_MATERIALS)
                          ? (const uint16_t *)(void *)(base + sl->lay.mat)
                          : NULL;
}

/* Releases slot sl's bytes: the meshes above it move down by its span. */
static void
release(struct mesh_store *s, struct mesh_slot *sl)
{
    uint32_t off = sl->off, n = span(sl);

    if (sl->st.state != MSG_MESH_FREE) {
        memmove(s->arena + off, s->arena + off + n, s->used - off - n);
        s->used -= n;
        for (unsigned i = 0; i < MESH_STORE_SLOTS; i++) {
            struct mesh_slot *o = &s->slot[i];

            if (o != sl && o->st.state != MSG_MESH_FREE && o->off > off) {
                o->off -= n;
                point(s, o);
            }
        }
    }
    memset(sl, 0, sizeof(*sl));
    sl->st.mesh = (uint8_t)(sl - s->slot);
}

int
mesh_store_begin(struct mesh_store *s, const struct msg_mesh_begin *b, uint32_t *detail)
{
    struct mesh_slot *sl;
    struct msg_mesh_layout lay;
    uint32_t room;

    *detail = 0;
    if (b->mesh >= MESH_STORE_SLOTS) {
        *detail = MESH_STORE_SLOTS;
        return LINK_E_MESH_UNKNOWN;
    }
    sl = &s->slot[b->mesh];
    if (b->nvert == 0 || b->ntri == 0 || (b->flags & ~MSG_MESH_F_MATERIALS) != 0 ||
        msg_mesh_layout(b->nvert, b->ntri, b->idx_bits, b->flags, &lay) != 0 ||
        lay.total > UINT32_MAX - 3u) {
        return LINK_E_BAD_PAYLOAD;
    }
    if (sl->st.state != MSG_MESH_FREE && sl->st.key == b->key && sl->st.nvert == b->nvert &&
        sl->st.ntri == b->ntri && sl->st.idx_bits == b->idx_bits && sl->st.flags == b->flags) {
        return 0; /* the same mesh: resume (or already complete) */
    }
    if (b->nvert > s->max_vert) {
        *detail = s->max_vert;
        return LINK_E_MESH_LIMIT;
    }
    if (b->ntri > s->max_tri) {
        *detail = s->max_tri;
        return LINK_E_MESH_LIMIT;
    }
    room = s->size - s->used + (sl->st.state != MSG_MESH_FREE ? span(sl) : 0u);
    if (((lay.total + 3u) & ~3u) > room) {
        *detail = room;
        return LINK_E_MESH_LIMIT;
    }
    release(s, sl);
    sl->lay = lay;
    sl->off = s->used;
    sl->crc = CRC32C_INIT;
    sl->st.state = MSG_MESH_LOADING;
    sl->st.idx_bits = b->idx_bits;
    sl->st.flags = b->flags;
    sl->st.nvert = b->nvert;
    sl->st.ntri = b->ntri;
    sl->st.key = b->key;
    sl->st.received = 0;
    sl->st.total = lay.total;
    s->used += span(sl);
    point(s, sl);
    return 0;
}

/* The last chunk arrived: the whole upload's CRC and the mesh check. */
static int
complete(struct mesh_store *s, struct mesh_slot *sl, uint32_t *detail)
{
    uint32_t bad;

    if ((sl->crc ^ CRC32C_XOROUT) != sl->st.key) {
        *detail = sl->st.total;
        release(s, sl);
        return LINK_E_MESH_CHUNK;
    }
    if (vx_mesh_check(&sl->vx, &bad) != 0) {
        *detail = bad;
        release(s, sl);
        return LINK_E_MESH_INDEX;
    }
    sl->st.state = MSG_MESH_READY;
    return 0;
}

int
mesh_store_data(struct mesh_store *s, const struct msg_mesh_data *d, int *ready, uint32_t *detail)
{
    struct mesh_slot *sl;

    *ready = 0;
    *detail = 0;
    if (d->mesh >= MESH_STORE_SLOTS || s->slot[d->mesh].st.state == MSG_MESH_FREE) {
        *detail = d->mesh;
        return LINK_E_MESH_UNKNOWN;
    }
    sl = &s->slot[d->mesh];
    *detail = sl->st.received;
    if (sl->st.state != MSG_MESH_LOADING || d->offset != sl->st.received || d->n == 0 ||
        d->n > sl->st.total - sl->st.received || crc32c(d->data, d->n) != d->crc) {
        return LINK_E_MESH_CHUNK;
    }
    memcpy(s->arena + sl->off + sl->st.received, d->data, d->n);
    sl->crc = crc32c_update(sl->crc, d->data, d->n);
    sl->st.received += d->n;
    if (sl->st.received < sl->st.total) {
        return 0;
    }
    *ready = 1;
    return complete(s, sl, detail);
}

int
mesh_store_free(struct mesh_store *s, uint8_t id)
{
    if (id >= MESH_STORE_SLOTS) {
        return LINK_E_MESH_UNKNOWN;
    }
    release(s, &s->slot[id]);
    return 0;
}

const struct msg_mesh_status *
mesh_store_status(const struct mesh_store *s, uint8_t id)
{
    return id < MESH_STORE_SLOTS ? &s->slot[id].st : NULL;
}

const struct vx_mesh *
mesh_store_get(const struct mesh_store *s, uint8_t id, int *code, uint32_t *detail)
{
    const struct mesh_slot *sl = id < MESH_STORE_SLOTS ? &s->slot[id] : NULL;

    *detail = id;
    if (sl == NULL || sl->st.state == MSG_MESH_FREE) {
        *code = LINK_E_MESH_UNKNOWN;
        return NULL;
    }
    if (sl->st.state != MSG_MESH_READY) {
        *code = LINK_E_MESH_INCOMPLETE;
        *detail = sl->st.received;
        return NULL;
    }
    *code = 0;
    return &sl->vx;
}
