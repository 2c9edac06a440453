/*
 * host-tools/tristream/rmesh.h - a mesh as the device's vertex stage keeps it (retained mode,
 * TRILINK v1.1 MESH): the upload (firmware/link/msg_mesh.h) and, per frame, the DRAW's
 * model-view and projection for a camera of view.h.
 *
 * Quantization (firmware/vertex/README.md "Conventions"): positions about the bounding box
 * centre, the largest |coordinate| RMESH_EXTENT integer units; normals Q1.14 rounded; 16-bit
 * indices up to 65,536 vertices, else 32-bit; one material per triangle from the file's colours
 * (the immediate path's palette, stream.h), sent only when there is more than one. A view unit
 * is an integer unit, shrunk when the mesh's box or the far plane would pass VX_VIEW_MAX. The
 * frames then match the immediate path's (view.c, quant.c) as closely as the vertex stage's
 * rounding allows: firmware/vertex/README.md measures 0/16 px position, 49 units of Q0.32
 * depth and 1 ulp of normal between the two, and tests/tristream/retained.sh holds the images
 * of both within its stated bound.
 */
#ifndef TRISTREAM_RMESH_H
#define TRISTREAM_RMESH_H

#include <stdint.h>

#include "firmware/link/msg_mesh.h"
#include "firmware/vertex/vertex.h"
#include "host-tools/tristream/mesh.h"
#include "host-tools/tristream/stream.h"
#include "host-tools/tristream/view.h"

#define RMESH_EXTENT (1 << 26)

struct rmesh {
    uint8_t *bytes;              /* the upload, lay.total bytes */
    struct msg_mesh_layout lay;
    struct msg_mesh_begin begin; /* its MESH_BEGIN (mesh id, sizes, key) */
    struct vx_mesh vx;           /* the same arrays, checked (the host's --model draws it) */
    double c[3], scale;          /* integer units = (model - c) * scale */
    struct stream state;         /* SET_STATE items: viewport, shading, light, materials */
};

/* Quantizes D for mesh id MESH, with the lighting and method of the immediate path (its state
 * items, for a width x height frame). Returns 0, or EXIT_INPUT after printing why (the stage
 * refuses the mesh). */
int rmesh_build(struct rmesh *q, const struct mesh *d, const struct screen_light *l, int method,
                int brdf, int width, int height, uint8_t mesh);

/* The DRAW of frame FRAME_ID seeing q through camera vc (view_camera of the same mesh). */
void rmesh_draw(const struct rmesh *q, const struct view_camera *vc, uint32_t frame_id,
                struct msg_draw *d);

void rmesh_free(struct rmesh *q);

#endif
