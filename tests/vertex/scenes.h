/*
 * tests/vertex/scenes.h - integer-only scenes for the vertex stage that the host and the rv32
 * build both draw (tests/vertex/crc-match.sh compares their record CRCs, test_target.c also
 * measures instructions with them): a UV sphere from fx_sincos, views built from fx_sincos.
 */
#ifndef TESTS_VERTEX_SCENES_H
#define TESTS_VERTEX_SCENES_H

#include <stdint.h>

#include "firmware/vertex/vertex.h"

#define VS_SEG   64 /* sphere: VS_SEG segments around, VS_SEG / 2 rings */
#define VS_NVERT ((VS_SEG + 1) * (VS_SEG / 2 + 1))
#define VS_NTRI  (VS_SEG * (VS_SEG / 2) * 2 - 2 * VS_SEG)
#define VS_SLOTS 4096 /* >= VS_NVERT, a power of two */
#define VS_RADIUS (1 << 26)

/* The sphere (radius VS_RADIUS, counter-clockwise from outside, 16-bit indices); checked. */
void vs_sphere(struct vx_mesh *m);

/* The same sphere with every face turned round (all back faces from outside). */
void vs_sphere_inside_out(struct vx_mesh *m);

/* View k of VS_VIEWS: the sphere rotated by yaw/pitch at a distance in radii (Q16.16),
 * 320 x 240, fov about 40 degrees. */
#define VS_VIEWS 5
const char *vs_view(int k, const struct vx_mesh *m, struct vx_view *v);

/* FNV-1a of one record's fields (padding excluded). */
uint32_t vs_record_hash(uint32_t h, const struct msg_tri *t);

/* Draws every view (the last, from inside, of the inside-out sphere), printing
 * "crc NAME HASH emitted N culled N clipped N outside N" per view. Returns the number of draws
 * that failed. */
int vs_print_crcs(struct vx_vert *slots);

#endif
