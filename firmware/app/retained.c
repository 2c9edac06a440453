/*
 * firmware/app/retained.c - the retained-mesh commands of the device (retained.h).
 */
#include "firmware/app/retained.h"

#include <errno.h>
#include <string.h>

#include "firmware/app/app.h"
#include "firmware/app/draw.h"

static uint8_t arena[MESH_ARENA_BYTES] __attribute__((aligned(4)));
static struct vx_vert cache_slots[MESH_CACHE_SLOTS];

/* The smallest vertex (position and normal) and triangle (16-bit indices, no material). */
#define VERT_MIN_BYTES 18u
#define TRI_MIN_BYTES  6u

void
retained_init(struct retained *r, struct msg_hello_ack *caps)
{
    memset(r, 0, sizeof(*r));
    mesh_store_init(&r->store, arena, sizeof(arena), sizeof(arena) / VERT_MIN_BYTES,
                    sizeof(arena) / TRI_MIN_BYTES);
    caps->features |= MSG_FEAT_MESH;
    caps->mesh_max_vert = r->store.max_vert;
    caps->mesh_max_tri = r->store.max_tri;
    caps->mesh_arena = r->store.size;
    caps->mesh_slots = MESH_STORE_SLOTS;
}

int
retained_owns(uint8_t t)
{
    return t >= LINK_T_MESH_BEGIN && t <= LINK_T_DRAW;
}

static void
refuse(struct app *a, const struct link_msg *m, int code, uint32_t detail)
{
    a->rejects++;
    (void)link_send_error(&a->link, (uint16_t)code, m->type, m->seq, detail, a->last_now);
}

static void
send_status(struct app *a, uint8_t id)
{
    uint8_t p[MSG_MESH_STATUS_SIZE];
    int n = msg_mesh_status_put(p, sizeof(p), mesh_store_status(&a->ret.store, id));

    if (n > 0) {
        (void)link_send(&a->link, LINK_T_MESH_STATUS, p, (size_t)n);
    }
}

static void
send_list(struct app *a)
{
    uint8_t p[MESH_STORE_SLOTS * MSG_MESH_STATUS_SIZE];
    size_t len = 0;

    _Static_assert(sizeof(p) <= LINK_MAX_PAYLOAD, "MESH_LIST holds every slot");
    for (uint8_t i = 0; i < MESH_STORE_SLOTS; i++) {
        const struct msg_mesh_status *st = mesh_store_status(&a->ret.store, i);

        if (st->state != MSG_MESH_FREE) {
            len += (size_t)msg_mesh_status_put(p + len, sizeof(p) - len, st);
        }
    }
    (void)link_send(&a->link, LINK_T_MESH_LIST, p, len);
}

static void
send_result(struct app *a, const struct msg_frame_result *r)
{
    uint8_t p[MSG_FRAME_RESULT_SIZE];
    int n = msg_frame_result_put(p, sizeof(p), r);

    if (n > 0) {
        (void)link_send(&a->link, LINK_T_FRAME_RESULT, p, (size_t)n);
    }
}

static void
on_draw(struct app *a, const struct link_msg *m)
{
    struct retained *r = &a->ret;
    struct msg_draw d;
    struct msg_frame_result res;
    const struct vx_mesh *mesh;
    uint32_t detail;
    int code, err;

    memset(&res, 0, sizeof(res));
    if (msg_draw_get(m->payload, m->len, &d) != 0) {
        refuse(a, m, LINK_E_BAD_PAYLOAD, 0);
        return;
    }
    if (r->cache.slots == NULL) {
        /* at the first DRAW, not at every app_init: clearing 2 MiB per reset would cost the
         * channel simulator's reset cells seconds (tests/link/sim.c) */
        (void)vx_cache_init(&r->cache, cache_slots, MESH_CACHE_SLOTS);
    }
    if (r->have_result && r->result.frame_id == d.frame_id) {
        send_result(a, &r->result); /* a repeated DRAW: the same answer, nothing redrawn */
        return;
    }
    a->frame_open = 0; /* the renderer is this frame's now: an open immediate frame is over */
    res.frame_id = d.frame_id;
    res.status = MSG_FR_REJECTED;
    mesh = mesh_store_get(&r->store, d.mesh, &code, &detail);
    if (mesh == NULL) {
        refuse(a, m, code, detail);
    } else if (a->state_refused) {
        refuse(a, m, LINK_E_BAD_STATE, d.frame_id);
    } else if (readback_rle_frame_begin(&a->rle, a->scene.width, a->scene.height),
               (err = draw_mesh(&a->scene, mesh, &r->cache, &d, &res)) > 0) {
        refuse(a, m, err, d.frame_id);
        res.status = MSG_FR_REJECTED;
    } else {
        readback_rle_frame_end(&a->rle, d.frame_id, a->scene.width, a->scene.height);
        res.status = err == -ETIMEDOUT ? MSG_FR_TIMEOUT
                     : err < 0         ? MSG_FR_RAST_ERROR
                     : res.rejected    ? MSG_FR_REJECTED
                                       : MSG_FR_OK;
        r->result = res;
        r->have_result = 1;
        a->frames_done++;
    }
    send_result(a, &res);
}

void
retained_handle(struct app *a, const struct link_msg *m)
{
    struct mesh_store *s = &a->ret.store;
    uint32_t detail = 0;
    uint8_t id;
    int code, ready;

    switch (m->type) {
    case LINK_T_MESH_BEGIN: {
        struct msg_mesh_begin b;

        if (msg_mesh_begin_get(m->payload, m->len, &b) != 0) {
            refuse(a, m, LINK_E_BAD_PAYLOAD, 0);
        } else if ((code = mesh_store_begin(s, &b, &detail)) != 0) {
            refuse(a, m, code, detail);
        } else {
            send_status(a, b.mesh);
        }
        break;
    }
    case LINK_T_MESH_DATA: {
        struct msg_mesh_data d;

        if (msg_mesh_data_get(m->payload, m->len, &d) != 0) {
            refuse(a, m, LINK_E_BAD_PAYLOAD, 0);
        } else if ((code = mesh_store_data(s, &d, &ready, &detail)) != 0) {
            refuse(a, m, code, detail);
            if (ready) {
                send_status(a, d.mesh); /* refused whole: now FREE */
            }
        } else if (ready) {
            send_status(a, d.mesh);
        }
        break;
    }
    case LINK_T_MESH_QUERY:
    case LINK_T_MESH_FREE:
        if (msg_mesh_ref_get(m->payload, m->len, &id) != 0) {
            refuse(a, m, LINK_E_BAD_PAYLOAD, 0);
        } else if (m->type == LINK_T_MESH_QUERY && id == MSG_MESH_ALL) {
            send_list(a);
        } else if (mesh_store_status(s, id) == NULL) {
            refuse(a, m, LINK_E_MESH_UNKNOWN, MESH_STORE_SLOTS);
        } else {
            if (m->type == LINK_T_MESH_FREE) {
                (void)mesh_store_free(s, id);
            }
            send_status(a, id);
        }
        break;
    default: /* LINK_T_DRAW */
        on_draw(a, m);
        break;
    }
}
