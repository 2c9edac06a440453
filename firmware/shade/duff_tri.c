/*
 * firmware/shade/duff_tri.c - a triangle's rows through span_duff straight into the
 * rasterizer's ring (span_duff_tri, span_duff_emit): the span iterator, the first normal of
 * each row, the PIXELS header and the pixel loop of a short row all inline in one loop.
 */
#include "firmware/shade/duff.h"

/*
 * duff_run's words case for the rows of a triangle, inline in their loop (the plan's rows are
 * 1-6 px on most meshes: ~250 instructions a row of calls, copies and register saves were the
 * rest): a row of one chunk that passes duff_chunk_ok goes straight into the pixel loop;
 * anything else takes duff_run. The same words as duff_run.
 */
static inline __attribute__((always_inline)) void
duff_row_words(const struct duff_plane *pl, const int32_t n0[3], int w, uint32_t *words)
{
    struct duff_run u;
    int ok = w > 1 && w <= DUFF_CHUNK ? duff_chunk_start(pl, n0, w, &u) : 0;

    if (ok == 0) {
        duff_run(pl, n0, w, (struct duff_out){NULL, words});
        return;
    }
    u.r = duff_newton((uint32_t)u.n2, duff_seed((uint32_t)u.n2));
    duff_chunk_to(pl, &u, ok == DUFF_TWO_STEPS, w, 1, NULL, words);
}

/* Bytes for the rows that do not go straight into the ring. */
static uint8_t duff_rgb[3 * SHADE_SPAN_MAX];

/* One row as one PIXELS command of o->zt: straight into the ring where it fits, else through
 * duff_rgb and setup's general writer. */
static inline __attribute__((always_inline)) int
duff_emit_row(const struct duff_plane *pl, const int32_t n0[3], int y, int x, int w,
              struct duff_target *o)
{
    uint32_t *words = setup_pixels_reserve(o->dev, o->zt, y, x, w);

    if (words != NULL) {
        duff_row_words(pl, n0, w, words);
        setup_pixels_commit(o->dev, o->zt, w);
    } else {
        int err;

        span_duff_run(pl, n0, w, duff_rgb);
        err = setup_emit_pixels_tri(o->dev, o->zt, y, x, w, duff_rgb);
        if (err != 0) {
            return err;
        }
    }
    o->st->spans++;
    o->st->cpu_pixels += (uint32_t)w;
    return 0;
}

int
span_duff_emit(const struct duff_plane *pl, const int32_t n0[3], int y, int x, int w,
               struct duff_target *o)
{
    return duff_emit_row(pl, n0, y, x, w, o);
}

/*
 * Can every row of t go straight into the ring with no test a row: the bbox within the
 * framebuffer, and the ring's free space before its end taking a command for each of its rows
 * of the full bbox width? (One test a triangle instead of ~40 instructions a row.)
 */
static int
duff_tri_direct(const struct rast_dev *dev, const struct setup_tri *t)
{
    uint32_t w = (uint32_t)(t->bx1 - t->bx0);
    uint32_t h = (uint32_t)(t->by1 - t->by0);

    return t->bx0 >= 0 && t->by0 >= 0 && (uint32_t)t->bx1 <= dev->fb.width &&
           (uint32_t)t->by1 <= dev->fb.height && w <= SHADE_SPAN_MAX && h <= SHADE_SPAN_MAX &&
           (uint64_t)h * (RAST_PIXELS_HDR_WORDS + RAST_PIXELS_Z_WORDS + w) < dev->ring_words / 2 &&
           rast_reserve_fits(dev, h * (RAST_PIXELS_HDR_WORDS + RAST_PIXELS_Z_WORDS + w));
}

int
span_duff_tri(const struct duff_plane *pl, const struct setup_plane *np,
              const struct setup_tri *t, struct duff_target *o)
{
    const struct setup_tri *zt = o->zt;
    struct setup_span_iter it;
    struct setup_span sp;
    uint32_t queued = 0; /* words written straight into the ring (direct) */
    uint32_t spans = 0;
    uint32_t pixels = 0;
    int direct = duff_tri_direct(o->dev, t);
    int err = 0;

    setup_span_begin(&it, t);
    while (setup_span_next(&it, &sp)) {
        int x = sp.x0;
        int w = sp.x1 - sp.x0;
        int32_t n0[3];
        int c;

        if (o->clip != NULL && !setup_clip_run(o->clip, sp.y, &x, &w)) {
            continue;
        }
        for (c = 0; c < 3; c++) {
            n0[c] = setup_plane_at(&np[c], x - zt->bx0, sp.y - zt->by0);
        }
        if (direct) {
            uint32_t *w0 = &o->dev->ring[o->dev->tail + queued];
            uint32_t *words = setup_pixels_header(w0, zt, sp.y, x, w);

            duff_row_words(pl, n0, w, words);
            queued += (uint32_t)(words - w0) + (uint32_t)w;
            spans++;
            pixels += (uint32_t)w;
            continue;
        }
        err = duff_emit_row(pl, n0, sp.y, x, w, o);
        if (err != 0) {
            break;
        }
    }
    if (queued != 0) {
        rast_commit(o->dev, queued);
    }
    o->st->spans += spans;
    o->st->cpu_pixels += pixels;
    return err;
}
