/*
 * firmware/shade/tri_job.h - one triangle being shaded (struct tri_job) and what the methods
 * share to draw it: its unit vertex normals, its set-up with the planes of its normals or
 * colours, a TRI of lit vertex colours, a PIXELS run. The methods' context, as llvmpipe's
 * lp_setup_context.h is its stages': every method includes this, no method another's
 * internals. Not part of the public API (shade.h).
 */
#ifndef FIRMWARE_SHADE_TRI_JOB_H
#define FIRMWARE_SHADE_TRI_JOB_H

#include <stdint.h>

#include "firmware/fixed/fxmath.h"
#include "firmware/setup/setup.h"
#include "firmware/shade/eval.h"
#include "firmware/shade/shade.h"

/* One triangle being shaded. */
struct tri_job {
    struct shade_env env;
    const struct shade_vertex *v; /* the caller's vertices */
    int32_t nu[3][3];             /* unit vertex normals, Q2.30 (tri_unit_normals) */
    struct rast_dev *dev;
    const struct setup_cfg *cfg;
    struct shade_tri_stats *st;
    const struct setup_tri *t; /* set by tri_setup_planes: tri_emit_span z-tests with its plane */
};

/* Queue one TRI with the given (already lit) vertex colours at positions xy (Q12.4) and depth z
 * (24 bit). Returns 0 (queued, culled or clipped away) or a negative errno. */
int tri_emit_rgb(struct tri_job *j, const int32_t xy[3][2], const uint32_t z[3],
                 const uint8_t rgb[3][3]);

/* Queue one TRI of the lit vertices sv (setup_draw: a TRI_V where the device has a setup unit)
 * and count it. Returns 0 (queued, culled or clipped away) or a negative errno. */
static inline int
tri_draw_vertices(struct tri_job *j, const struct setup_vertex sv[3])
{
    int err = setup_draw(j->dev, sv, j->cfg);

    if (err == SETUP_CULLED) {
        return 0;
    }
    if (err == 0) {
        j->st->pieces++;
    }
    return err;
}

/* Set up the job's triangle (sv must outlive t) and the planes pl[c] of colour channel c of
 * rgb (NULL: of normal component c, Q1.14 -> Q2.30). Returns 0, 1 when nothing is visible
 * (culled or clipped away), or a negative errno from setup. */
int tri_setup_planes(struct tri_job *j, struct setup_vertex sv[3], struct setup_tri *t,
                     struct setup_plane pl[3], const uint8_t (*rgb)[3]);

/* j->nu from the caller's normals (fx_normalize3; a zero normal faces the viewer). shade_triangle
 * calls it before every method but adaptive, whose plan_draw calls it only once past the
 * triangles of a few pixel centres (those need no unit vertex normal: ~750 instructions). */
static inline void
tri_unit_normals(struct tri_job *j)
{
    int k;

    for (k = 0; k < 3; k++) {
        int32_t n[3] = {j->v[k].n[0], j->v[k].n[1], j->v[k].n[2]};

        if (fx_normalize3(n, j->nu[k]) != 0) {
            j->nu[k][0] = 0;
            j->nu[k][1] = 0;
            j->nu[k][2] = -Q30_ONE; /* a zero normal faces the viewer */
        }
    }
}

/* Q8.16 intensities -> 8-bit colour, saturated. */
static inline void
tri_to_u8(const q8_16_t v[3], uint8_t out[3])
{
    int c;

    for (c = 0; c < 3; c++) {
        out[c] = (uint8_t)q8_16_to_u8_sat(v[c]);
    }
}

/* Queue one PIXELS run of w pixels at (x0, y) and count it in the statistics. 0 or -errno.
 * Inline, with setup_emit_pixels_tri()'s one-command case: once per row of every CPU-shaded
 * triangle (~50 instructions a row saved on 3-4 px rows). */
static inline int
tri_emit_span(struct tri_job *j, int y, int x0, int w, const uint8_t *rgb)
{
    int err = setup_emit_pixels_tri(j->dev, j->t, y, x0, w, rgb);

    if (err == 0) {
        j->st->spans++;
        j->st->cpu_pixels += (uint32_t)w;
    }
    return err;
}

#endif /* FIRMWARE_SHADE_TRI_JOB_H */
