/*
 * firmware/vertex/draw.c - the vertex stage's driver (vertex.h): the frame's vertices (all of
 * them first with the per-frame array, on demand with a direct-mapped cache), then every
 * triangle: trivial rejection, back-face culling on the Q12.4 vertices, the clipper for
 * triangles that cross a plane, and the LIT records to the callback.
 *
 * The triangle loop is written once (draw_tris, inlined with constant index width and cache
 * kind), so the common case of the per-frame array, a culled back face, is the three index
 * loads, the outcode test and the facing test.
 */
#include <errno.h>
#include <stddef.h>

#include "firmware/vertex/stage.h"

/* Counts kept in the loop; culled triangles are what is left over (see vx_draw). */
struct loop_counts {
    uint32_t done, outside, clipped_in, direct;
};

static inline __attribute__((always_inline)) int
draw_tris(const struct vx_mesh *m, const struct vx_view *v, const struct vx_cache *c,
          vx_emit_fn emit, void *ctx, struct vx_stats *st, struct loop_counts *lc, int wide,
          int array)
{
    const uint16_t *i16 = m->idx;
    const uint32_t *i32 = m->idx;
    const struct vx_vert *slots = c->slots;

    for (uint32_t t = 0; t < m->ntri; t++) {
        uint32_t i0 = wide ? i32[3 * t] : i16[3 * t];
        uint32_t i1 = wide ? i32[3 * t + 1] : i16[3 * t + 1];
        uint32_t i2 = wide ? i32[3 * t + 2] : i16[3 * t + 2];
        const struct vx_vert *a, *b, *d;
        struct vx_vert la, lb;
        uint32_t any;
        int err;

        if (array) {
            a = &slots[i0];
            b = &slots[i1];
            d = &slots[i2];
        } else {
            a = vx_cache_get(c, m, v, i0, &st->transformed);
            b = vx_cache_get(c, m, v, i1, &st->transformed);
            d = vx_cache_get(c, m, v, i2, &st->transformed);
            if (a->key != vx_cache_key(c, i0) || b->key != vx_cache_key(c, i1)) {
                /* two of the vertices share a slot: keep copies */
                la = *vx_cache_get(c, m, v, i0, &st->transformed);
                lb = *vx_cache_get(c, m, v, i1, &st->transformed);
                d = vx_cache_get(c, m, v, i2, &st->transformed);
                a = &la;
                b = &lb;
            }
        }
        any = a->out | b->out | d->out;
        if (any == 0) {
            if (!vx_front(a->x, a->y, b->x, b->y, d->x, d->y)) {
                continue;
            }
            lc->direct++;
            err = vx_emit(a, b, d, m->material != NULL ? m->material[t] : 0, emit, ctx);
        } else if ((a->out & b->out & d->out) != 0) {
            lc->outside++;
            continue;
        } else {
            lc->clipped_in++;
            err = vx_clip_draw(v, a, b, d, m->material != NULL ? m->material[t] : 0, emit, ctx,
                               st);
        }
        if (err != 0) {
            lc->done = t + 1;
            return err;
        }
    }
    lc->done = m->ntri;
    return 0;
}

int
vx_draw(const struct vx_mesh *m, const struct vx_view *v, struct vx_cache *c, vx_emit_fn emit,
        void *ctx, struct vx_stats *st)
{
    struct vx_stats local = {0};
    struct loop_counts lc = {0, 0, 0, 0};
    int array = c->mask >= m->nvert - 1;
    int err;

    if (!m->checked) {
        return -EINVAL;
    }
    vx_cache_next_frame(c);
    if (array) {
        vx_cache_fill_all(c, m, v);
        local.transformed = m->nvert;
    }
    if (m->idx_bits == 32) {
        err = array ? draw_tris(m, v, c, emit, ctx, &local, &lc, 1, 1)
                    : draw_tris(m, v, c, emit, ctx, &local, &lc, 1, 0);
    } else {
        err = array ? draw_tris(m, v, c, emit, ctx, &local, &lc, 0, 1)
                    : draw_tris(m, v, c, emit, ctx, &local, &lc, 0, 0);
    }
    local.tris = lc.done;
    local.outside = lc.outside;
    local.clipped = lc.clipped_in;
    /* every triangle read is rejected, clipped (its pieces counted by the clipper), emitted
     * directly or culled */
    local.culled += lc.done - lc.outside - lc.clipped_in - lc.direct;
    local.emitted += lc.direct;
    if (st != NULL) {
        *st = local;
    }
    return err;
}
