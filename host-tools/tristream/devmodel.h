/*
 * host-tools/tristream/devmodel.h - `render --model`: the firmware's frame renderer
 * (firmware/app/frame.h), shading kernels and setup, with the rasterizer's C model behind the
 * MMIO seam, all compiled for the host. No device and no link: the same records and state
 * items the link would carry are applied directly, so the framebuffer CRC equals a device's.
 */
#ifndef TRISTREAM_DEVMODEL_H
#define TRISTREAM_DEVMODEL_H

#include "host-tools/tristream/session.h"
#include "host-tools/tristream/stream.h"

/* Renders F into R (fr, fb, fb_* filled as a device would). Returns 0 or an EXIT_* code. */
int devmodel_render(const struct stream *f, struct session_result *r);

#endif
