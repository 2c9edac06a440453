/*
 * host-tools/tristream/mesh.h - a world-space triangle mesh, loaded from a file through assimp
 * or generated (sphere, torus).
 *
 * Owns loading and validation only: every position is finite and within MESH_MAX_COORD, every
 * normal is unit length (missing or degenerate normals are replaced by smooth area-weighted
 * vertex normals). The camera, clipping and projection live in view.h.
 */
#ifndef TRISTREAM_MESH_H
#define TRISTREAM_MESH_H

#include <stddef.h>
#include <stdint.h>

/* Largest accepted |coordinate| in a mesh file. Beyond it, squared lengths lose all precision
 * in double; such files are rejected as malformed rather than rendered as garbage. */
#define MESH_MAX_COORD 1e15

struct mesh {
    size_t nvert;
    size_t ntri;
    double (*pos)[3];
    double (*nrm)[3];   /* unit vertex normals */
    uint32_t (*idx)[3]; /* counter-clockwise seen from the front (assimp's convention) */
};

/* Loads SPEC into *m: a generated shape (see mesh_is_generated) or a mesh file read through
 * assimp (all meshes of the file, node transforms applied, polygons triangulated, points and
 * lines dropped). Returns 0, or an EXIT_* code after printing the reason (missing file,
 * unsupported or malformed format, no triangles, non-finite or huge coordinates). */
int mesh_load(const char *spec, struct mesh *m);

/* Generated shapes: "sphere[:N]" (N segments around, N/2 rings; default 32; 3 <= N <= 2048)
 * and "torus[:N]" (N segments around the ring and N/2 around the tube, tube radius 0.4 of
 * the ring radius; default 48; 3 <= N <= 2048). Returns 1 if SPEC names one. */
int mesh_is_generated(const char *spec);

/* Replaces every normal by the area-weighted average of the adjacent face normals; a vertex of
 * zero-area faces only gets (0, 0, -1). */
void mesh_smooth_normals(struct mesh *m);

void mesh_free(struct mesh *m);

#endif
