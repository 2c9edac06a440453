/*
 * firmware/vertex/cache.c - the transformed-vertex cache (vertex.h): its initialisation, the
 * start of a frame (the frame number that the slot keys carry; every key cleared when it wraps,
 * so a key of nslots frames ago cannot pass for current) and the fill of a slot: the whole
 * per-vertex stage, transform.h and project.h inlined into one function.
 */
#include <errno.h>
#include <string.h>

#include "firmware/vertex/stage.h"

int
vx_cache_init(struct vx_cache *c, struct vx_vert *slots, uint32_t nslots)
{
    if (nslots < 2 || (nslots & (nslots - 1)) != 0 || slots == NULL) {
        return -EINVAL;
    }
    c->slots = slots;
    c->mask = nslots - 1;
    c->frame = 0; /* keys are 0, never current: frame numbers mod nslots are >= 1 */
    memset(slots, 0, (size_t)nslots * sizeof(*slots));
    return 0;
}

void
vx_cache_next_frame(struct vx_cache *c)
{
    if ((++c->frame & c->mask) == 0) {
        for (uint32_t i = 0; i <= c->mask; i++) {
            c->slots[i].key = 0;
        }
        c->frame++;
    }
}

static inline __attribute__((always_inline)) void
fill(const struct vx_mesh *m, const struct vx_view *v, uint32_t i, uint32_t key,
     struct vx_vert *e)
{
    vx_transform_pos(v, m->pos[i], e->v);
    vx_transform_nrm(v, m->nrm[i], e->n);
    e->out = (uint8_t)vx_project(v, e->v, &e->x, &e->y, &e->z);
    e->key = key;
}

void
vx_cache_fill(const struct vx_mesh *m, const struct vx_view *v, uint32_t i, uint32_t key,
              struct vx_vert *e)
{
    fill(m, v, i, key, e);
}

void
vx_cache_fill_all(const struct vx_cache *c, const struct vx_mesh *m, const struct vx_view *v)
{
    uint32_t key = vx_cache_key(c, 0);

    for (uint32_t i = 0; i < m->nvert; i++) {
        fill(m, v, i, key, &c->slots[i]);
    }
}
