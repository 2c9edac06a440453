/*
 * host-tools/tristream/palette.h - the file's face colours as at most MSG_MAX_MATERIALS
 * device materials.
 *
 * The wire's lit record carries a normal per vertex and one material index per triangle; a
 * colour per vertex exists only in the unlit RGB record. So a lit mesh's colours reach the
 * device as materials: each triangle gets one colour (mesh.h: the mean of its vertex colours or
 * its material's diffuse colour), rounded to 8 bits. When the scene has at most MAX distinct
 * colours every triangle keeps its own exactly; otherwise they are reduced by a weighted
 * median cut (split the box with the widest channel range at its triangle-weighted median,
 * until MAX boxes) and each triangle takes its box's weighted mean colour.
 */
#ifndef TRISTREAM_PALETTE_H
#define TRISTREAM_PALETTE_H

#include <stddef.h>
#include <stdint.h>

/* Colours RGB[0..n) (0-255) to a palette of at most MAX (>= 1) entries. Writes the entries
 * to PAL (room for MAX), each colour's entry to INDEX[0..n), and returns the entry count
 * (0 only when n == 0). Deterministic: the same colours give the same palette. */
size_t palette_build(const double (*rgb)[3], size_t n, size_t max, uint8_t (*pal)[3],
                     uint16_t *index);

#endif
