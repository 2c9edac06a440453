/*
 * firmware/app/draw.c - a retained frame (draw.h): vx_view_prepare, frame_begin, vx_draw with
 * every record to frame_draw, frame_end.
 */
#include "firmware/app/draw.h"

#include <errno.h>
#include <string.h>

#include "firmware/app/frame.h"
#include "firmware/link/crc32c.h"
#include "hal/timer.h"

struct emit_ctx {
    const struct scene *s;
    uint32_t emitted, rejected;
    uint32_t crc;      /* CRC-32C state over the records' wire bytes */
    uint32_t in_frame; /* instructions inside frame_draw (frame_end counts them already) */
    int want_crc;      /* MSG_DRAW_F_RECORD_CRC */
};

static int
emit(void *ctx, const struct msg_tri *t)
{
    struct emit_ctx *e = ctx;
    uint32_t t0;

    if (e->want_crc) {
        uint8_t rec[MSG_TRI_LIT_SIZE];
        int n = msg_tri_put(rec, sizeof(rec), t);

        e->crc = crc32c_update(e->crc, rec, n > 0 ? (size_t)n : 0u);
    }
    e->emitted++;
    t0 = timer_instret32();
    e->rejected += frame_draw(e->s, t) != 0;
    e->in_frame += timer_instret32() - t0;
    return 0; /* a refused record is counted, the others are still drawn (as TRI_BATCH) */
}

int
draw_mesh(const struct scene *s, const struct vx_mesh *m, struct vx_cache *c,
          const struct msg_draw *d, struct msg_frame_result *res)
{
    struct vx_modelview mv;
    struct vx_projection pr;
    struct vx_view v;
    struct emit_ctx e = {s, 0, 0, CRC32C_INIT, 0, (d->flags & MSG_DRAW_F_RECORD_CRC) != 0};
    uint64_t t0 = timer_instret64(), stage;
    int err;

    memcpy(mv.m, d->m, sizeof(mv.m));
    memcpy(mv.t, d->t, sizeof(mv.t));
    pr.focal = d->focal;
    pr.near = d->near;
    pr.far = d->far;
    pr.width = s->width;
    pr.height = s->height;
    err = vx_view_prepare(&v, m, &mv, &pr);
    if (err != 0) {
        return err == -EDOM ? LINK_E_BAD_MATRIX : LINK_E_BAD_PROJECTION; /* -ERANGE */
    }
    stage = timer_instret64() - t0;
    if (frame_begin(s, d->flags & (MSG_BEGIN_CLEAR_COLOR | MSG_BEGIN_CLEAR_DEPTH |
                                   MSG_BEGIN_NO_FB_CRC)) < 0) {
        return LINK_E_BUSY;
    }
    t0 = timer_instret64();
    (void)vx_draw(m, &v, c, emit, &e, NULL); /* emit never stops it; m was checked */
    stage += timer_instret64() - t0 - e.in_frame;
    memset(res, 0, sizeof(*res));
    err = frame_end(res);
    res->frame_id = d->frame_id;
    res->tri_count = e.emitted;
    res->rejected = e.rejected;
    res->stream_crc = e.want_crc ? e.crc ^ CRC32C_XOROUT : 0u;
    res->cpu_instr += stage;
    return err;
}
