/*
 * tests/vertex/vref.h - the vertex stage's double-precision reference and the scenes its tests
 * share: a double mesh (host-tools/tristream/mesh.h) quantized to the stage's integer mesh, a
 * camera (the host tool's fit, view.c) quantized to its matrices, and the exact double transform
 * of that same integer mesh under those same matrices.
 */
#ifndef TESTS_VERTEX_VREF_H
#define TESTS_VERTEX_VREF_H

#include <stdint.h>

#include "firmware/vertex/vertex.h"
#include "host-tools/tristream/mesh.h"

/* An integer mesh and the storage behind it. */
struct vref_mesh {
    struct vx_mesh m;
    int32_t (*pos)[3];
    int16_t (*nrm)[3];
    void *idx;
    double c[3];  /* model position of integer (0, 0, 0) */
    double scale; /* integer units per model unit */
};

/* Quantizes d: positions about the bounding box centre, the largest |coordinate| becomes
 * `extent` integer units (<= VX_POS_MAX); normals Q1.14; 16-bit indices when nvert <= 65536
 * and !force32. Runs vx_mesh_check; returns its value. */
int vref_mesh_from(struct vref_mesh *q, const struct mesh *d, int32_t extent, int force32);
void vref_mesh_free(struct vref_mesh *q);

/* A camera in model space (like the host tool's view_opts). */
struct vref_camera {
    double eye[3], target[3], up[3];
    double fov_deg;
    double near, far; /* model units */
    int width, height;
};

/* The host tool's fit (view.c setup_camera): looking along -z at the box centre from where the
 * bounding sphere fills the narrower fov; near and far around the sphere. */
void vref_fit(const struct mesh *d, int width, int height, struct vref_camera *cam);

/* The stage's matrices for q seen by cam: view units = integer units * view_scale. */
void vref_matrices(const struct vref_mesh *q, const struct vref_camera *cam, double view_scale,
                   struct vx_modelview *mv, struct vx_projection *pr);

/* The exact double transform of vertex i of q under mv and pr (the quantized values). */
struct vref_vert {
    double v[3];    /* view coordinates */
    double x, y, z; /* pixels, pixels, depth in [0, 1] (valid when near <= W <= far) */
    double n[3];    /* unit normal in view space */
};
void vref_vertex(const struct vref_mesh *q, const struct vx_modelview *mv,
                 const struct vx_projection *pr, uint32_t i, struct vref_vert *out);

#endif
