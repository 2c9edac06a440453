/*
 * firmware/shade/tri.h - internal interfaces between the triangle driver (tri.c) and the
 * per-triangle methods: highlight splitting (highlight.c), the adaptive plan (plan.c) and
 * Bishop-Weimer (bishop_weimer.c). Not part of the public API (shade.h).
 */
#ifndef FIRMWARE_SHADE_TRI_H
#define FIRMWARE_SHADE_TRI_H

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

/* Highlight-preserving Gouraud (docs/METHODS.md 4): split at the edge maxima t1..t3, TRIs. */
int highlight_draw(struct tri_job *j);

/* Bishop-Weimer (2nd-order Taylor of N.L/|N| and N.H/|N| about the centroid), PIXELS.
 * Returns 0, -errno, or BW_FALLBACK (nothing queued) when the normal spread is too large for
 * the expansion; the caller then uses phong. */
#define BW_FALLBACK 1
int bishop_weimer_draw(struct tri_job *j);

/* The adaptive method (docs/METHODS.md 11, plan.c): Gouraud pieces within the bound, subdivision,
 * per pixel where it stops. Sets j->st (method: gouraud, adaptive = subdivided, phong). */
int plan_draw(struct tri_job *j);

/*
 * Highlight tests of docs/METHODS.md 11 with cap cos^2(gamma0) = (1 - cap_lambda)^2 (Q2.30):
 * bit 0: a vertex is inside the cap; bit 1: an edge arc reaches it; bit 2: H lies inside the
 * spherical triangle of the vertex normals. 0: no highlight anywhere on the triangle.
 */
#define PLAN_HL_VERTEX 1u
#define PLAN_HL_EDGE   2u
#define PLAN_HL_INSIDE 4u
/* When H lies strictly inside the spherical triangle nu (docs/METHODS.md 11 (c)), the barycentric
 * weights (Q2.30, sum 1) of the point whose lerp normal is parallel to H: returns 1; else 0. */
int plan_peak_barycentric(const int32_t nu[3][3], const int32_t h[3], int32_t lam[3]);

unsigned plan_highlight_tests(const int32_t nu[3][3], const int32_t h[3], q2_30_t cap_lambda);

#endif /* FIRMWARE_SHADE_TRI_H */
