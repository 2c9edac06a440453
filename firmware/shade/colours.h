/*
 * firmware/shade/colours.h - vertex, flat and gouraud: the vertex lighting of the Gouraud
 * family, one TRI whose colours the rasterizer interpolates. Inline in the dispatch (tri.c):
 * these triangles cost ~1000 instructions (gouraud, `wuson`), of which a call would take ~20.
 */
#ifndef FIRMWARE_SHADE_COLOURS_H
#define FIRMWARE_SHADE_COLOURS_H

#include "firmware/shade/light_cache.h"
#include "firmware/shade/tri_job.h"

static inline void
colours_vertex_xyz(const struct tri_job *j, int32_t xy[3][2], uint32_t z[3])
{
    int k;

    for (k = 0; k < 3; k++) {
        xy[k][0] = j->v[k].x;
        xy[k][1] = j->v[k].y;
        z[k] = j->v[k].z >> 8;
    }
}

/* gouraud: each vertex normal lit once (light_cache.h, which normalizes what it lights: j->nu
 * is not filled), straight into setup's vertices. One TRI. */
static inline int
colours_gouraud(struct tri_job *j)
{
    struct setup_vertex sv[3];

    light_cache_check(&j->env);
    for (int k = 0; k < 3; k++) {
        uint8_t c[3];

        light_cache_rgb(&j->env, j->v[k].n, c);
        sv[k] = (struct setup_vertex){j->v[k].x, j->v[k].y, j->v[k].z >> 8, c[0], c[1], c[2]};
    }
    return tri_draw_vertices(j, sv);
}

/* vertex: the caller's colours; flat: the centroid normal's colour at every vertex; gouraud:
 * colours_gouraud. One TRI. */
static inline int
colours_draw(struct tri_job *j, enum shade_method m)
{
    int32_t xy[3][2];
    uint32_t z[3];
    uint8_t rgb[3][3];
    q8_16_t lit[3];
    int k;

    if (m == SHADE_GOURAUD) {
        return colours_gouraud(j);
    }
    colours_vertex_xyz(j, xy, z);
    if (m == SHADE_FLAT) {
        int32_t sum[3];
        int32_t n[3];

        for (k = 0; k < 3; k++) {
            sum[k] = (j->nu[0][k] >> 2) + (j->nu[1][k] >> 2) + (j->nu[2][k] >> 2);
        }
        if (fx_normalize3(sum, n) != 0) {
            n[0] = 0;
            n[1] = 0;
            n[2] = -Q30_ONE;
        }
        (void)shade_eval_unit(&j->env, n, lit);
        tri_to_u8(lit, rgb[0]);
        for (k = 1; k < 3; k++) {
            rgb[k][0] = rgb[0][0];
            rgb[k][1] = rgb[0][1];
            rgb[k][2] = rgb[0][2];
        }
    } else {
        for (k = 0; k < 3; k++) {
            rgb[k][0] = j->v[k].rgb[0];
            rgb[k][1] = j->v[k].rgb[1];
            rgb[k][2] = j->v[k].rgb[2];
        }
    }
    return tri_emit_rgb(j, xy, z, rgb);
}

#endif /* FIRMWARE_SHADE_COLOURS_H */
