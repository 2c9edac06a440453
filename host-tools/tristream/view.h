/*
 * host-tools/tristream/view.h - camera, model transform, culling, clipping and projection:
 * a world-space mesh in, a screen-space scene out (double precision throughout).
 *
 * World space is right-handed and y-up (assimp's convention); front faces are
 * counter-clockwise. The camera looks from EYE at TARGET with UP; by default it looks along -z
 * at the mesh and fits it to the frame (VIEW_FIT_FRAME: the nearest distance, and a sideways
 * shift, at which every vertex projects inside VIEW_FIT_MARGIN of the frame, so a long mesh
 * fills the width; near and far planes from the vertices' depths). VIEW_FIT_SPHERE is the
 * earlier fit (the bounding sphere touches the narrower side of the frustum, near and far
 * from the sphere), kept for the bench so its figures stay comparable. Clipping is done in homogeneous space against the near and
 * far planes and the guard band (VIEW_GUARD pixels around the framebuffer), so every projected
 * vertex is finite and inside the Q12.4 range of the wire record.
 */
#ifndef TRISTREAM_VIEW_H
#define TRISTREAM_VIEW_H

#include "host-tools/tristream/mesh.h"
#include "host-tools/tristream/screen.h"

/* Pixels beyond each framebuffer edge that geometry may reach before it is clipped. */
#define VIEW_GUARD 256

/* The fitted mesh's projection stays within this fraction of the half-width and half-height. */
#define VIEW_FIT_MARGIN 0.95

enum view_fit {
    VIEW_FIT_FRAME,  /* default */
    VIEW_FIT_SPHERE, /* the bench's cameras */
};

struct view_opts {
    int width, height;
    double fov_deg;   /* vertical field of view, default 40 */
    int have_rotate;  /* 0: the mesh's own view_rotate (a torus is tilted), 1: rotate */
    double rotate[3]; /* model rotation in degrees about x, then y, then z, about the centre */
    enum view_fit fit; /* the default camera (no eye given) */
    int have_eye, have_target;
    double eye[3], target[3], up[3];
    int cull;         /* back-face culling, default on */
};

void view_opts_default(struct view_opts *o);

/* Projects MESH into S (initialised here to o->width x o->height). Returns 0, or an EXIT_*
 * code after printing why (eye at the target, nothing visible). */
int view_project(const struct mesh *mesh, const struct view_opts *o, struct screen *s);

/* The camera view_project uses, for the vertex stage's matrices (host-tools/tristream/rmesh.h):
 * a model point P is seen at view = rows (rot (P - c) + c - eye), in model units, screen axes
 * (x right, y down, z away); a pixel is (w/2 + focal x/z, h/2 + focal y/z). */
struct view_camera {
    double rot[3][3], c[3];   /* the model rotation about the box centre c */
    double eye[3], rows[3][3];
    double focal, near, far;  /* px; model units along rows[2] */
};

/* Returns 0, or an EXIT_* code after printing why (as view_project). */
int view_camera(const struct mesh *mesh, const struct view_opts *o, struct view_camera *vc);

#endif
