/*
 * firmware/shade/colours.h - vertex, flat and gouraud: the vertex lighting of the Gouraud
 * family, one TRI whose colours the rasterizer interpolates. Inline in the dispatch (tri.c):
 * these triangles cost ~2200 instructions, of which a call of its own would take ~20.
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

/* vertex: the caller's colours; flat: the centroid normal's colour at every vertex; gouraud:
 * each vertex normal lit once (light_cache.h). One TRI. */
static inline int
colours_draw(struct tri_job *j, enum shade_method m)
{
    int32_t xy[3][2];
    uint32_t z[3];
    uint8_t rgb[3][3];
    q8_16_t lit[3];
    int k;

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
    } else if (m == SHADE_VERTEX) {
        for (k = 0; k < 3; k++) {
            rgb[k][0] = j->v[k].rgb[0];
            rgb[k][1] = j->v[k].rgb[1];
            rgb[k][2] = j->v[k].rgb[2];
        }
    } else {
        light_cache_rgb3(&j->env, j->v, rgb); /* normalizes itself: j->nu is not filled */
    }
    return tri_emit_rgb(j, xy, z, rgb);
}

#endif /* FIRMWARE_SHADE_COLOURS_H */
