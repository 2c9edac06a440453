/*
 * model/rast_setup.c: the rasterizer's setup unit (TRI_V, interface 1.2, CAPS.SETUP). It turns a
 * triangle given by its vertices into the TRI that firmware/setup would send for it, with the
 * same arithmetic compiled from the same source (firmware/setup/derive.h), and executes that
 * TRI (rast_tri.c). Its cycle cost is RAST_CYC_SETUP (README.md "The setup unit": the schedule on
 * one pipelined multiplier and a radix-2 divider that the number comes from).
 */
#include "firmware/setup/derive.h"
#include "hal/gen/rast_regs.h"
#include "model/rast_draw.h"

static int
in_guard_px(int v)
{
    return v >= -RAST_GUARD_PX && v <= RAST_GUARD_PX;
}

int
rast_setup_derive(const uint32_t *w, uint32_t tri[RAST_TRI_WORDS])
{
    uint32_t flags = w[RAST_TRI_V_FLAGS];
    struct setup_vertex sv[3];
    struct setup_plane pl[RAST_ATTRS];
    struct setup_tri t;
    struct geom g;
    int64_t d;

    if ((flags & ~(RAST_DRAW_MODE_MASK | RAST_DRAW_ZTEST | RAST_DRAW_ZWRITE)) != 0 ||
        (flags & RAST_DRAW_MODE_MASK) > RAST_MODE_SIERP) {
        return -(int)RAST_STATUS_ERROR_BAD_CONFIG;
    }
    t.bx0 = RAST_LO16(w[RAST_TRI_V_BBOX_X]);
    t.bx1 = RAST_HI16(w[RAST_TRI_V_BBOX_X]);
    t.by0 = RAST_LO16(w[RAST_TRI_V_BBOX_Y]);
    t.by1 = RAST_HI16(w[RAST_TRI_V_BBOX_Y]);
    if (!in_guard_px(t.bx0) || !in_guard_px(t.bx1) || !in_guard_px(t.by0) ||
        !in_guard_px(t.by1)) {
        return -(int)RAST_STATUS_ERROR_GUARD_BAND;
    }
    for (int k = 0; k < 3; k++) {
        uint32_t rgb = w[RAST_TRI_V_RGB + k];

        sv[k].x = RAST_LO16(w[RAST_TRI_V_XY + k]);
        sv[k].y = RAST_HI16(w[RAST_TRI_V_XY + k]);
        sv[k].z = w[RAST_TRI_V_Z + k] & RAST_Z_MAX;
        sv[k].r = (uint8_t)(rgb >> 16);
        sv[k].g = (uint8_t)(rgb >> 8);
        sv[k].b = (uint8_t)rgb;
    }
    /* setup's facing and orientation (firmware/setup/setup.c, triangle_bbox) */
    d = (int64_t)(sv[1].x - sv[0].x) * (sv[2].y - sv[0].y) -
        (int64_t)(sv[2].x - sv[0].x) * (sv[1].y - sv[0].y);
    if (d == 0) {
        return 1;
    }
    t.swapped = d < 0;
    t.v[0] = &sv[0];
    t.v[1] = &sv[d < 0 ? 2 : 1];
    t.v[2] = &sv[d < 0 ? 1 : 2];
    t.d = d < 0 ? -d : d;
    t.mode = flags & RAST_DRAW_MODE_MASK;
    t.zflags = flags & (RAST_DRAW_ZTEST | RAST_DRAW_ZWRITE);
    /* the int64 edge path: for every input the same values as setup's int32 one where that is
     * taken (exact integers), and no overflow for any bbox in the guard band */
    setup_derive_edges(&t, 0);
    geom_of(&t, &g);
    setup_gouraud_planes(&t, &g, pl);
    setup_tri_words(tri, &t, pl);
    return 0;
}

int64_t
rast_setup_exec(struct rast_model *m, const uint32_t *w)
{
    static const uint64_t fetch_tri =
        RAST_CYC_CMD_BASE + (RAST_TRI_WORDS + RAST_CYC_FETCH_WPC - 1) / RAST_CYC_FETCH_WPC;
    uint64_t own = RAST_CYC_CMD_BASE + RAST_CYC_SETUP +
                   (RAST_TRI_V_WORDS + RAST_CYC_FETCH_WPC - 1) / RAST_CYC_FETCH_WPC;
    uint32_t tri[RAST_TRI_WORDS];
    struct rast_draw d;
    int64_t cost;
    int err = rast_setup_derive(w, tri);

    if (err < 0) {
        return err;
    }
    if (err > 0) {
        return (int64_t)own; /* D == 0: set up, nothing to traverse */
    }
    err = rast_draw_begin(m, &d, tri[RAST_TRI_FLAGS] & (RAST_DRAW_ZTEST | RAST_DRAW_ZWRITE));
    if (err < 0) {
        return err;
    }
    cost = rast_tri_exec(m, &d, tri);
    if (cost < 0) {
        return cost;
    }
    /* the derived TRI is not fetched: its traversal plus this command's fetch and setup */
    m->last_tri.cycles = (uint32_t)((uint64_t)cost - fetch_tri + own);
    return (int64_t)m->last_tri.cycles;
}
