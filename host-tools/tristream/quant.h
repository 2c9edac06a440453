/*
 * host-tools/tristream/quant.h - quantization of the screen-space scene to the TRILINK wire
 * records (firmware/link/msg.h) and back.
 *
 * x, y: Q12.4 pixels, rounded to nearest (the 1/16 px snap of docs/tri-format.md); z: Q0.32,
 * rounded, saturating at 0xFFFFFFFF; normals Q1.14, rounded, each component in [-1, 1];
 * colours rounded to 0-255. The light is Q1.14, the material coefficients UQ1.15.
 * quant_snap_light() gives the lighting exactly as the device receives it, for the reference.
 */
#ifndef TRISTREAM_QUANT_H
#define TRISTREAM_QUANT_H

#include "firmware/link/msg.h"
#include "host-tools/tristream/screen.h"

/* Wire record of triangle T (format LIT or RGB from its kind). */
void quant_tri(const struct screen_tri *t, struct msg_tri *out);

void quant_light(const struct screen_light *l, struct msg_light *out);
void quant_material(const struct screen_light *l, struct msg_material *out);

/* The light and material as the device sees them (for the reference). */
void quant_snap_light(struct screen_light *l);

#endif
