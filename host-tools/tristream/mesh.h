/*
 * host-tools/tristream/mesh.h - a world-space triangle mesh, loaded from a file through assimp
 * or generated (sphere, torus).
 *
 * Owns loading and validation only: every position is finite and within MESH_MAX_COORD, every
 * normal is unit length (missing or degenerate normals are replaced by smooth area-weighted
 * vertex normals), normals that point against the faces' winding are flipped (see
 * mesh_opts), and the file's colours are kept per triangle. The camera, clipping and
 * projection live in view.h.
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
    /* The file's colour of each triangle, 0-255 (NULL when no triangle has one): the mean of
     * its vertex colours if the file gives them, else its material's diffuse colour. Only
     * triangles with colored[t] != 0 have one (assimp's DefaultMaterial, given to files
     * without materials, is no colour). Textures are not sampled. */
    double (*rgb)[3];
    uint8_t *colored;
    /* The rotation the shape is best seen at when the user gives none (degrees about x, y,
     * z, as view_opts.rotate): a torus is tilted so its hole shows; zero for files. */
    double view_rotate[3];
    /* aiMeshes of the file whose normals were flipped to follow the winding (mesh_opts). */
    size_t flipped_meshes;
};

struct mesh_opts {
    /* 0 (default): an aiMesh whose normals mostly point against its faces' geometric normals
     * (the counter-clockwise winding; area-weighted vote) gets all its normals negated, and
     * mesh_load says so once on stderr. 1: keep the file's normals as they are. */
    int keep_normals;
    /* 1: ignore the file's colours (mesh.rgb stays NULL), as when the user gives a colour. */
    int no_colors;
};

/* Loads SPEC into *m: a generated shape (see mesh_is_generated) or a mesh file read through
 * assimp (all meshes of the file, node transforms applied, polygons triangulated, points and
 * lines dropped). Returns 0, or an EXIT_* code after printing the reason (missing file,
 * unsupported or malformed format, no triangles, non-finite or huge coordinates). */
int mesh_load(const char *spec, struct mesh *m);

/* mesh_load with options (O NULL: the defaults, as mesh_load). */
int mesh_load_opts(const char *spec, const struct mesh_opts *o, struct mesh *m);

/* Generated shapes: "sphere[:N]" (N segments around, N/2 rings; default 32; 3 <= N <= 2048)
 * and "torus[:N]" (N segments around the ring and N/2 around the tube, tube radius 0.4 of
 * the ring radius; default 48; 3 <= N <= 2048). Returns 1 if SPEC names one. */
int mesh_is_generated(const char *spec);

/* Replaces every normal by the area-weighted average of the adjacent face normals; a vertex of
 * zero-area faces only gets (0, 0, -1). */
void mesh_smooth_normals(struct mesh *m);

void mesh_free(struct mesh *m);

#endif
