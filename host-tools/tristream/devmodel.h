/*
 * host-tools/tristream/devmodel.h - `render --model`: the firmware's frame renderer
 * (firmware/app/frame.h), shading kernels and setup, with the rasterizer's C model behind the
 * MMIO seam, all compiled for the host. No device and no link: the same records and state
 * items the link would carry are applied directly, so the framebuffer CRC equals a device's.
 *
 * It also finds the triangles a frame needs (devmodel_prune): with the z test, a pixel's final
 * value comes from one fragment (the first of least depth, or the last of the equal least
 * ones), and a triangle's fragments do not depend on the other triangles, so keeping only the
 * triangles that wrote some pixel's final value (colour or depth) leaves every pixel as it
 * was. The owners are found by drawing the frame through the firmware's code one triangle at
 * a time (frame_sync after each) and diffing colour and z buffer around each triangle;
 * the claim is then checked, not trusted: the kept triangles are rendered again and their
 * framebuffer CRC must equal the whole frame's.
 */
#ifndef TRISTREAM_DEVMODEL_H
#define TRISTREAM_DEVMODEL_H

#include "host-tools/tristream/session.h"
#include "host-tools/tristream/stream.h"

/* Renders F into R (fr, fb, fb_* filled as a device would). Returns 0 or an EXIT_* code. */
int devmodel_render(const struct stream *f, struct session_result *r);

/* After devmodel_render: the frame's READBACK_RLE answer, as the device's code
 * (firmware/app/readback.c) makes it from the frame's region and the host's (rlerx.h) applies
 * it, without the link in between; it must give back R's framebuffer byte for byte
 * (EXIT_MISMATCH if not). Sets R's readback_bytes and readback_rle. */
int devmodel_readback(struct session_result *r);

/* KEPT: the triangles of F that own a pixel of its final frame (stream_subset), after
 * checking that they render to the same framebuffer CRC (*crc). Returns 0, or an EXIT_* code
 * after printing why (the model refused the frame, or the check failed: then send F whole). */
int devmodel_prune(const struct stream *f, struct stream *kept, uint32_t *crc);

#endif
