/*
 * host-tools/tristream/spin.h - `tristream spin`: a mesh uploaded once (retained mode,
 * retained.h) and turned a step a frame about the vertical axis, one DRAW a frame, on a device
 * that offers FEATURES MESH or on the host model (--model: the same fixed-point vertex stage and
 * renderer, so the framebuffers are bit-identical). One line a frame (device cycles, frames/s at
 * the boards' clocks, wall frames/s, link bytes) or one JSON object a frame; with --out-dir each
 * frame (read back) as a PNG and a contact sheet.
 */
#ifndef TRISTREAM_SPIN_H
#define TRISTREAM_SPIN_H

#include "host-tools/tristream/mesh.h"
#include "host-tools/tristream/port.h"
#include "host-tools/tristream/screen.h"
#include "host-tools/tristream/session.h"
#include "host-tools/tristream/view.h"

#define SPIN_DEFAULT_FRAMES 36u
#define SPIN_DEFAULT_STEP   10.0
#define SPIN_SHEET_MAX      64u /* frames on the contact sheet at most */

struct spin_opts {
    const char *scene, *port, *out_dir;
    struct port_opts po;
    struct session_opts so;
    int model, json;
    unsigned frames;
    double step;            /* degrees about the vertical axis a frame */
    struct mesh_opts mo;
    struct view_opts view;  /* the rotation given is frame 0's; the camera is the sphere fit */
    struct screen_light light;
    int method, brdf;
};

/* Runs the command. Returns 0 or an EXIT_* code (reported). */
int spin_run(const struct spin_opts *o);

#endif
