/*
 * host-tools/ref/png_io.h - 8-bit RGB PNG files through libpng (host only).
 *
 * Owns reading and writing the frames, references and difference images the tools exchange.
 * Writes RGB8, non-interlaced. Reads any PNG libpng understands and converts it to RGB8
 * (palette and grey expanded, 16-bit stripped, alpha dropped).
 */
#ifndef HOST_TOOLS_REF_PNG_IO_H
#define HOST_TOOLS_REF_PNG_IO_H

#include <stdint.h>

/* Write width * height RGB8 pixels (row-major, top row first) to path.
 * Return 0, -EINVAL (size), -errno of the failed open/write, or -EIO (libpng error).
 * A failed write loses nothing: an existing regular file is replaced only by a complete
 * image (written beside it, then renamed) and otherwise keeps its bytes; a file this call
 * created is removed; other paths (a device node, a symlink, a FIFO) are written in place and
 * never removed. */
int ref_png_write(const char *path, const uint8_t *rgb, int width, int height);

/* Whether path can be written, before the work that produces the image: 0, or -errno
 * (-ENOENT: no such directory, -EACCES, -EROFS, -EISDIR, ...). Creates nothing that stays:
 * a path that did not exist is created and removed at once. */
int ref_png_probe(const char *path);

/* Read path into a malloc'd RGB8 buffer (*rgb, free() it) and its size.
 * Sides above max_dim are refused with -EFBIG (no allocation from an untrusted size).
 * Return 0, -errno of the failed open, -EIO (not a PNG, corrupt), -EFBIG, -ENOMEM.
 * On error *rgb is NULL. */
int ref_png_read(const char *path, uint8_t **rgb, int *width, int *height, int max_dim);

#endif /* HOST_TOOLS_REF_PNG_IO_H */
