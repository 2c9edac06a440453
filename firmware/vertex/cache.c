/*
 * firmware/vertex/cache.c - the transformed-vertex cache (vertex.h): slots tagged with the
 * vertex index and stamped with the frame, so a new frame invalidates every slot by one
 * increment, and the fill of a slot (transform, normal, projection). When the frame number
 * wraps to 0 every slot is cleared, so a stamp of 2^32 frames ago cannot pass for current.
 */
#include <errno.h>
#include <string.h>

#include "firmware/vertex/stage.h"

int
vx_cache_init(struct vx_cache *c, struct vx_vert *slots, uint32_t nslots)
{
    if (nslots == 0 || (nslots & (nslots - 1)) != 0 || slots == NULL) {
        return -EINVAL;
    }
    c->slots = slots;
    c->mask = nslots - 1;
    c->frame = 0; /* stamps are 0: the first frame is 1 */
    memset(slots, 0, (size_t)nslots * sizeof(*slots));
    return 0;
}

void
vx_cache_fill(const struct vx_cache *c, const struct vx_mesh *m, const struct vx_view *v,
              uint32_t i, struct vx_vert *e)
{
    vx_transform_pos(v, m->pos[i], e->v);
    vx_transform_nrm(v, m->nrm[i], e->n);
    e->out = (uint8_t)vx_project(v, e->v, &e->x, &e->y, &e->z);
    e->stamp = c->frame;
    e->tag = i;
}
