/*
 * firmware/shade/cone.h - where the highlight lies against the cone of a triangle's unit vertex
 * normals (docs/METHODS.md 11 (a)-(c)): the cap tests and the barycentric weights of the peak. Pure
 * geometry on Q2.30 vectors; used by highlight.c (its interior peak point) and segments.c (the
 * triangle's bound of N.H).
 */
#ifndef FIRMWARE_SHADE_CONE_H
#define FIRMWARE_SHADE_CONE_H

#include <stdint.h>

#include "firmware/fixed/q.h"

/*
 * Highlight tests with cap cos^2(gamma0) = (1 - cap_lambda)^2 (Q2.30): CONE_HL_VERTEX: a vertex
 * is inside the cap; CONE_HL_EDGE: an edge arc reaches it; CONE_HL_INSIDE: H lies inside the
 * spherical triangle of the vertex normals. 0: no highlight anywhere on the triangle.
 */
#define CONE_HL_VERTEX 1u
#define CONE_HL_EDGE   2u
#define CONE_HL_INSIDE 4u
unsigned cone_highlight_tests(const int32_t nu[3][3], const int32_t h[3], q2_30_t cap_lambda);

/* When H lies strictly inside the spherical triangle nu (docs/METHODS.md 11 (c)), the barycentric
 * weights (Q2.30, sum 1) of the point whose lerp normal is parallel to H: returns 1; else 0. */
int cone_peak_barycentric(const int32_t nu[3][3], const int32_t h[3], int32_t lam[3]);

#endif /* FIRMWARE_SHADE_CONE_H */
