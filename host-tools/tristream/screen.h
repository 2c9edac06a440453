/*
 * host-tools/tristream/screen.h - the screen-space scene every tristream command works on.
 *
 * Coordinates follow docs/tri-format.md: pixels, x right, y down, origin at the framebuffer's
 * top-left corner, pixel (i, j) centred at (i + 0.5, j + 0.5); z in [0, 1], smaller is nearer.
 * Normals are unit vectors in the same screen-aligned axes (z away from the viewer, so the
 * viewer direction is V = (0, 0, -1)). A scene comes from a .tri file (trifile.h) or from a mesh
 * through the camera (view.h). Lighting parameters travel with it (struct screen_light).
 */
#ifndef TRISTREAM_SCREEN_H
#define TRISTREAM_SCREEN_H

#include <stddef.h>
#include <stdint.h>

#define SCREEN_DEFAULT_WIDTH 320
#define SCREEN_DEFAULT_HEIGHT 240
#define SCREEN_MAX_DIM 1536 /* with the guard band (view.h), inside Q12.4's +-2048 px */

enum screen_tri_kind {
    SCREEN_TRI_LIT,   /* `trin` or a mesh: lit with the scene's light and material */
    SCREEN_TRI_COLOR, /* `tri`: vertex colours, Gouraud, no lighting */
};

struct screen_vertex {
    double x, y, z; /* pixels, pixels, [0, 1] */
    double n[3];    /* unit normal (LIT) */
    double rgb[3];  /* 0-255 (COLOR) */
};

struct screen_tri {
    enum screen_tri_kind kind;
    uint16_t material;
    uint8_t colored;  /* LIT: the mesh file gave this face a colour (mesh.h) */
    double color[3];  /* that colour, 0-255; stream.c turns the colours into materials */
    struct screen_vertex v[3];
};

/* One directional light and material (docs/DESIGN.md section 7). Defaults: screen_light_default. */
struct screen_light {
    double dir[3];   /* unit vector toward the light, screen-aligned axes */
    double ka, kd, ks, shininess;
    double color[3]; /* material colour C, 0-255 */
};

struct screen {
    int width, height;
    size_t ntri, cap;
    struct screen_tri *tri;
    /* Statistics of the mesh path (zero for .tri scenes). */
    size_t src_tris, culled, clipped_away, clip_split;
};

/* Default light (-1, -1, -2) normalized (upper left, in front), ka 0.1, kd 0.7, ks 0.5,
 * n 32, colour (200, 150, 90). */
void screen_light_default(struct screen_light *l);

void screen_init(struct screen *s, int width, int height);
void screen_push(struct screen *s, const struct screen_tri *t);
void screen_free(struct screen *s);

#endif
