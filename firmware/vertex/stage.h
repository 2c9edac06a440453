/*
 * firmware/vertex/stage.h - the vertex stage's internal interfaces between its files (see
 * vertex.h for the formats): the per-vertex transform and projection, back-face culling, the
 * clipper and the cache lookup. Not for callers outside firmware/vertex.
 */
#ifndef FIRMWARE_VERTEX_STAGE_H
#define FIRMWARE_VERTEX_STAGE_H

#include <stdint.h>

#include "firmware/vertex/project.h"
#include "firmware/vertex/transform.h"
#include "firmware/vertex/vertex.h"

/* clip.c: draws a triangle whose vertices are not all inside (a | b | c has VX_OUT_* bits, no
 * bit common to all three): clipped, projected, culled and emitted. Returns 0 or emit's value. */
int vx_clip_draw(const struct vx_view *v, const struct vx_vert *a, const struct vx_vert *b,
                 const struct vx_vert *c, uint16_t material, vx_emit_fn emit, void *ctx,
                 struct vx_stats *st);

/* cache.c: starts a frame of c (the keys of every earlier frame stop matching). */
void vx_cache_next_frame(struct vx_cache *c);

/* cache.c: the per-frame array's pass: every vertex i of m into slot i (c->mask >= nvert - 1). */
void vx_cache_fill_all(const struct vx_cache *c, const struct vx_mesh *m, const struct vx_view *v);

/* cache.c: computes vertex i of m under v into slot e, with key. */
void vx_cache_fill(const struct vx_mesh *m, const struct vx_view *v, uint32_t i, uint32_t key,
                   struct vx_vert *e);

/* The transformed vertex i from the direct-mapped cache, computed now on a miss (counted). */
static inline const struct vx_vert *
vx_cache_get(const struct vx_cache *c, const struct vx_mesh *m, const struct vx_view *v,
             uint32_t i, uint32_t *transformed)
{
    struct vx_vert *e = &c->slots[i & c->mask];
    uint32_t key = vx_cache_key(c, i);

    if (e->key != key) {
        vx_cache_fill(m, v, i, key, e);
        ++*transformed;
    }
    return e;
}

/*
 * Back-face culling: 1 when the screen triangle (Q12.4) is front-facing, D < 0 with
 * D = (x1-x0)(y2-y0) - (x2-x0)(y1-y0) (firmware/setup's facing; D == 0 covers nothing and is
 * dropped too). Vertices inside the guard band differ by < 2^15, so each product is < 2^30 and
 * D fits int32.
 */
static inline int
vx_front(int32_t x0, int32_t y0, int32_t x1, int32_t y1, int32_t x2, int32_t y2)
{
    return (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0) < 0;
}

/* The LIT record of three projected vertices (x, y, z, n) to emit; returns its value. Inline:
 * the driver (draw.c) and the clipper (clip.c) both hand records on, and neither calls the
 * other back. */
static inline int
vx_emit(const struct vx_vert *a, const struct vx_vert *b, const struct vx_vert *c,
        uint16_t material, vx_emit_fn emit, void *ctx)
{
    const struct vx_vert *p[3] = {a, b, c};
    struct msg_tri t;

    t.format = MSG_TRI_FMT_LIT;
    t.material = material;
    for (int k = 0; k < 3; k++) {
        t.v[k].x = p[k]->x;
        t.v[k].y = p[k]->y;
        t.v[k].z = p[k]->z;
        for (int i = 0; i < 3; i++) {
            t.v[k].n[i] = p[k]->n[i];
            t.v[k].rgb[i] = 0;
        }
    }
    return emit(ctx, &t);
}

#endif /* FIRMWARE_VERTEX_STAGE_H */
