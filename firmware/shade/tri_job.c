/*
 * firmware/shade/tri_job.c - the job's shared drawing steps (tri_job.h): a TRI of lit vertex
 * colours, and the set-up of the triangle with the planes of its normals or colours.
 */
#include "firmware/shade/tri_job.h"

#include "hal/rast_cmd.h"

/* The scan's edge values fit int32 below vertex extents of 2^11 subpixels (|E| <= 2 2^11 2^11),
 * which bboxes of TRI_SCAN_BOX px keep. */
_Static_assert(16 * (TRI_SCAN_BOX + 1) <= 1 << 11, "the scan's edge values in int32");

/* The top-left rule's edge function of p -> q at centre (cx, cy) for a triangle with D > 0:
 * >= 0 iff covered (setup.c's edge_at). */
static inline int32_t
cover_edge(int32_t px, int32_t py, int32_t qx, int32_t qy, int32_t cx, int32_t cy)
{
    int32_t dx = qx - px, dy = qy - py;
    int tl = dy < 0 || (dy == 0 && dx > 0);

    return dx * (cy - py) - dy * (cx - px) + tl - 1;
}

/* 1 when a centre of the bbox of w x h centres from corner (bx0, by0) (subpixel centre
 * 16 i + 8) is covered, the vertices ordered with D > 0: three edge values stepped by their x
 * and y increments. Out of line: the exits before it (culled, large) then save no registers. */
static __attribute__((noinline)) int
cover_scan(const int32_t x[3], const int32_t y[3], int bx0, int by0, int w, int h)
{
    int32_t cx = 16 * bx0 + 8, cy = 16 * by0 + 8;
    int32_t e0 = cover_edge(x[0], y[0], x[1], y[1], cx, cy);
    int32_t e1 = cover_edge(x[1], y[1], x[2], y[2], cx, cy);
    int32_t e2 = cover_edge(x[2], y[2], x[0], y[0], cx, cy);
    int32_t a0 = 16 * (y[0] - y[1]), a1 = 16 * (y[1] - y[2]), a2 = 16 * (y[2] - y[0]);
    int32_t b0 = 16 * (x[1] - x[0]), b1 = 16 * (x[2] - x[1]), b2 = 16 * (x[0] - x[2]);
    int i, j;

    for (j = 0; j < h; j++) {
        int32_t f0 = e0, f1 = e1, f2 = e2;

        for (i = 0; i < w; i++) {
            if ((f0 | f1 | f2) >= 0) {
                return 1;
            }
            f0 += a0;
            f1 += a1;
            f2 += a2;
        }
        e0 += b0;
        e1 += b1;
        e2 += b2;
    }
    return 0;
}

int
tri_draws_nothing(const struct shade_vertex v[3], const struct setup_cfg *cfg, int max_box,
                  int facing)
{
    int32_t x[3] = {v[0].x, v[1].x, v[2].x};
    int32_t y[3] = {v[0].y, v[1].y, v[2].y};
    int32_t xmin, xmax, ymin, ymax, d, t;
    int bx0, bx1, by0, by1;

    xmin = x[0] < x[1] ? x[0] : x[1];
    xmin = x[2] < xmin ? x[2] : xmin;
    xmax = x[0] > x[1] ? x[0] : x[1];
    xmax = x[2] > xmax ? x[2] : xmax;
    ymin = y[0] < y[1] ? y[0] : y[1];
    ymin = y[2] < ymin ? y[2] : ymin;
    ymax = y[0] > y[1] ? y[0] : y[1];
    ymax = y[2] > ymax ? y[2] : ymax;
    if (cfg->mode > RAST_MODE_SIERP || (cfg->zflags & ~(RAST_DRAW_ZTEST | RAST_DRAW_ZWRITE)) ||
        xmin < RAST_VERTEX_MIN || xmax > RAST_VERTEX_MAX || ymin < RAST_VERTEX_MIN ||
        ymax > RAST_VERTEX_MAX) {
        return 0; /* an error: setup reports it */
    }
    if (xmax - xmin >= 16 * (max_box + 1) || ymax - ymin >= 16 * (max_box + 1)) {
        /* more than max_box centres wide or tall (unless scissored): the facing alone */
        int64_t dw = (int64_t)(x[1] - x[0]) * (y[2] - y[0]) - (int64_t)(x[2] - x[0]) * (y[1] - y[0]);

        return facing && (dw == 0 || (dw > 0 && cfg->cull == SETUP_CULL_BACK));
    }
    /* setup's facing rule and bbox (candidate centres 16 i + 8 in [min, max], scissored) */
    d = (x[1] - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (y[1] - y[0]);
    if (d == 0 || (d > 0 && cfg->cull == SETUP_CULL_BACK)) {
        return 1;
    }
    bx0 = (xmin + 7) >> 4;
    bx1 = ((xmax - 8) >> 4) + 1;
    by0 = (ymin + 7) >> 4;
    by1 = ((ymax - 8) >> 4) + 1;
    bx0 = bx0 > cfg->scissor.x0 ? bx0 : cfg->scissor.x0;
    bx1 = bx1 < cfg->scissor.x1 ? bx1 : cfg->scissor.x1;
    by0 = by0 > cfg->scissor.y0 ? by0 : cfg->scissor.y0;
    by1 = by1 < cfg->scissor.y1 ? by1 : cfg->scissor.y1;
    if (bx0 >= bx1 || by0 >= by1) {
        return 1;
    }
    if ((bx1 - bx0) * (by1 - by0) > max_box) {
        return 0;
    }
    if (d < 0) {
        /* setup's swap: the rasterizer's edges run with D > 0 */
        t = x[1], x[1] = x[2], x[2] = t;
        t = y[1], y[1] = y[2], y[2] = t;
    }
    return !cover_scan(x, y, bx0, by0, bx1 - bx0, by1 - by0);
}

static void
to_setup_vertex(struct setup_vertex *sv, int32_t x, int32_t y, uint32_t z24, const uint8_t rgb[3])
{
    sv->x = x;
    sv->y = y;
    sv->z = z24;
    sv->r = rgb[0];
    sv->g = rgb[1];
    sv->b = rgb[2];
}

int
tri_emit_rgb(struct tri_job *j, const int32_t xy[3][2], const uint32_t z[3],
             const uint8_t rgb[3][3])
{
    struct setup_vertex sv[3];
    int k;

    for (k = 0; k < 3; k++) {
        to_setup_vertex(&sv[k], xy[k][0], xy[k][1], z[k], rgb[k]);
    }
    return tri_draw_vertices(j, sv);
}

int
tri_setup_planes(struct tri_job *j, struct setup_vertex sv[3], struct setup_tri *t,
                 struct setup_plane pl[3], const uint8_t (*rgb)[3])
{
    static const uint8_t black[3] = {0, 0, 0};
    int err;
    int k;
    int c;

    for (k = 0; k < 3; k++) {
        to_setup_vertex(&sv[k], j->v[k].x, j->v[k].y, j->v[k].z >> 8, rgb ? rgb[k] : black);
    }
    err = setup_triangle(t, sv, j->cfg);
    if (err != 0) {
        return err == SETUP_CULLED ? 1 : err;
    }
    if (t->bx0 >= t->bx1 || t->by0 >= t->by1) {
        return 1;
    }
    j->t = t;
    for (c = 0; c < 3; c++) {
        int32_t a[3];

        for (k = 0; k < 3; k++) {
            a[k] = rgb ? rgb[k][c] : j->v[k].n[c];
        }
        setup_plane_orig(t, a, &pl[c]);
    }
    return 0;
}
