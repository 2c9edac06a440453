/*
 * host-tools/tristream/trifile.h - the raw screen-space triangle list (.tri text, docs/DESIGN.md
 * section 10), for exact tests:
 *
 *   # comment
 *   size W H                                        (optional; before the first triangle)
 *   tri  x y z r g b  x y z r g b  x y z r g b      (vertex colours, Gouraud, no lighting)
 *   trin x y z nx ny nz  x y z nx ny nz  x y z nx ny nz   (lit)
 *
 * Pixels, y down, origin top-left, pixel centres at +0.5; z in [0, 1]; colours 0-255; normals
 * of any non-zero length (normalized here). Positions must lie within VIEW_GUARD pixels of the
 * framebuffer; they are snapped to 1/16 px later, by quant.h.
 */
#ifndef TRISTREAM_TRIFILE_H
#define TRISTREAM_TRIFILE_H

#include "host-tools/tristream/screen.h"

/* Returns 1 if PATH ends in ".tri". */
int trifile_match(const char *path);

/* Reads PATH into S. The framebuffer size is WIDTH x HEIGHT when FORCE_SIZE is set (the command
 * line said so), else the file's `size` line, else WIDTH x HEIGHT. Returns 0, or EXIT_INPUT after
 * printing "PATH:LINE: what is wrong". */
int trifile_load(const char *path, int width, int height, int force_size, struct screen *s);

#endif
