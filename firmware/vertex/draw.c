/*
 * firmware/vertex/draw.c - the vertex stage's driver (vertex.h): every triangle of an indexed
 * mesh through the cache, trivial rejection, back-face culling on the Q12.4 vertices, the
 * clipper for triangles that cross a plane, and the LIT records to the callback.
 *
 * The loop is written once for both index widths (draw_tris is inlined with a constant
 * width), so the common case (all three vertices inside, cached) costs the three lookups, the
 * outcode test and the facing test.
 */
#include <errno.h>
#include <stddef.h>

#include "firmware/vertex/stage.h"

int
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

static inline __attribute__((always_inline)) int
draw_tris(const struct vx_mesh *m, const struct vx_view *v, const struct vx_cache *c,
          vx_emit_fn emit, void *ctx, struct vx_stats *st, int wide)
{
    const uint16_t *i16 = m->idx;
    const uint32_t *i32 = m->idx;

    for (uint32_t t = 0; t < m->ntri; t++) {
        uint32_t i0 = wide ? i32[3 * t] : i16[3 * t];
        uint32_t i1 = wide ? i32[3 * t + 1] : i16[3 * t + 1];
        uint32_t i2 = wide ? i32[3 * t + 2] : i16[3 * t + 2];
        const struct vx_vert *a = vx_cache_get(c, m, v, i0, &st->transformed);
        const struct vx_vert *b = vx_cache_get(c, m, v, i1, &st->transformed);
        const struct vx_vert *d = vx_cache_get(c, m, v, i2, &st->transformed);
        uint16_t mat = m->material != NULL ? m->material[t] : 0;
        struct vx_vert la, lb;
        int err;

        if (((a->tag ^ i0) | (b->tag ^ i1)) != 0) {
            /* two of the vertices share a slot of a direct-mapped cache: keep copies */
            la = *vx_cache_get(c, m, v, i0, &st->transformed);
            lb = *vx_cache_get(c, m, v, i1, &st->transformed);
            d = vx_cache_get(c, m, v, i2, &st->transformed);
            a = &la;
            b = &lb;
        }

        if ((a->out | b->out | d->out) != 0) {
            if ((a->out & b->out & d->out) != 0) {
                st->outside++;
                continue;
            }
            err = vx_clip_draw(v, a, b, d, mat, emit, ctx, st);
        } else if (!vx_front(a->x, a->y, b->x, b->y, d->x, d->y)) {
            st->culled++;
            continue;
        } else {
            st->emitted++;
            err = vx_emit(a, b, d, mat, emit, ctx);
        }
        if (err != 0) {
            return err;
        }
    }
    return 0;
}

int
vx_draw(const struct vx_mesh *m, const struct vx_view *v, struct vx_cache *c, vx_emit_fn emit,
        void *ctx, struct vx_stats *st)
{
    struct vx_stats local = {0};
    int err;

    if (!m->checked) {
        return -EINVAL;
    }
    if (++c->frame == 0) {
        for (uint32_t i = 0; i <= c->mask; i++) {
            c->slots[i].stamp = 0;
        }
        c->frame = 1;
    }
    local.tris = m->ntri;
    err = m->idx_bits == 32 ? draw_tris(m, v, c, emit, ctx, &local, 1)
                            : draw_tris(m, v, c, emit, ctx, &local, 0);
    if (st != NULL) {
        *st = local;
    }
    return err;
}
