/*
 * host-tools/tristream/fb.h - the device's framebuffer bytes (READBACK, or the model's
 * framebuffer) to 8-bit RGB, per the rasterizer's FB_FORMAT (hal/gen/rast_regs.h):
 * XRGB8888 is a little-endian 32-bit 0x00RRGGBB per pixel, RGB565 a little-endian 16-bit
 * R 15:11, G 10:5, B 4:0, expanded by bit replication.
 */
#ifndef TRISTREAM_FB_H
#define TRISTREAM_FB_H

#include <stddef.h>
#include <stdint.h>

/* Converts w x h pixels of src (len bytes, rows top to bottom, w * bpp bytes each) into rgb
 * (w * h * 3 bytes). Returns 0, or EXIT_DEVICE after printing why (unknown format, size). */
int fb_to_rgb(const uint8_t *src, size_t len, int w, int h, int bpp, int format, uint8_t *rgb);

#endif
