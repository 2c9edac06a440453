/*
 * firmware/shade/methods.h - the per-triangle methods, one entry point each, that
 * shade_triangle (tri.c) chooses from by ctx->method. Each takes the job (tri_job.h) with its
 * statistics' method set to the one requested; j->nu is set for every method but adaptive.
 * Each returns 0 (queued, or nothing visible) or a negative errno.
 */
#ifndef FIRMWARE_SHADE_METHODS_H
#define FIRMWARE_SHADE_METHODS_H

#include "firmware/shade/tri_job.h"

/* vertex, flat and gouraud: colours_draw (colours.h, inline in the dispatch). */

/* gouraud-sw, phong, segments, bisection (spans.c): the CPU span loop over setup's coverage in
 * chunks, one span kernel of span.h per chunk, PIXELS. */
int spans_draw(struct tri_job *j, enum shade_method m);
/* slerp (spans.c): the same loop over whole spans. */
int spans_draw_slerp(struct tri_job *j);

/* Highlight-preserving Gouraud (docs/METHODS.md 4, highlight.c): edge maxima t1..t3, TRIs. */
int highlight_draw(struct tri_job *j);

/* Bishop-Weimer (bishop_weimer.c: 2nd-order Taylor of N.L/|N| and N.H/|N| about the centroid),
 * PIXELS. Returns 0, -errno, or BW_FALLBACK (nothing queued) when the normal spread is too large
 * for the expansion; the caller then uses phong. */
#define BW_FALLBACK 1
int bishop_weimer_draw(struct tri_job *j);

/* The adaptive method (docs/METHODS.md 11, plan.c): Gouraud pieces within the bound, subdivision,
 * per pixel where it stops. Sets j->st (method: gouraud, adaptive = subdivided, phong). */
int plan_draw(struct tri_job *j);

#endif /* FIRMWARE_SHADE_METHODS_H */
