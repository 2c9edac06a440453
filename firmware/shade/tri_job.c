/*
 * firmware/shade/tri_job.c - the job's shared drawing steps (tri_job.h): a TRI of lit vertex
 * colours, and the set-up of the triangle with the planes of its normals or colours.
 */
#include "firmware/shade/tri_job.h"

#include "hal/rast_cmd.h"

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
