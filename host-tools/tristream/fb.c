/*
 * host-tools/tristream/fb.c - framebuffer format conversion (see fb.h).
 */
#include "host-tools/tristream/fb.h"

#include "hal/gen/rast_regs.h"
#include "host-tools/tristream/tool.h"

int
fb_to_rgb(const uint8_t *src, size_t len, int w, int h, int bpp, int format, uint8_t *rgb)
{
    size_t i, n = (size_t)w * (size_t)h;

    if ((format == RAST_FB_FORMAT_FMT_XRGB8888 && bpp != 4) ||
        (format == RAST_FB_FORMAT_FMT_RGB565 && bpp != 2) ||
        (format != RAST_FB_FORMAT_FMT_XRGB8888 && format != RAST_FB_FORMAT_FMT_RGB565)) {
        return tool_error(EXIT_DEVICE, "unknown framebuffer format %d with %d bytes per pixel",
                          format, bpp);
    }
    if (len != n * (size_t)bpp) {
        return tool_error(EXIT_DEVICE, "framebuffer of %zu bytes for %dx%d pixels of %d bytes",
                          len, w, h, bpp);
    }
    for (i = 0; i < n; i++) {
        if (bpp == 4) {
            /* 0x00RRGGBB little-endian: B, G, R, X in memory. */
            rgb[3 * i + 0] = src[4 * i + 2];
            rgb[3 * i + 1] = src[4 * i + 1];
            rgb[3 * i + 2] = src[4 * i + 0];
        } else {
            unsigned v = (unsigned)src[2 * i] | ((unsigned)src[2 * i + 1] << 8);
            unsigned r = (v >> 11) & 31u, g = (v >> 5) & 63u, b = v & 31u;

            rgb[3 * i + 0] = (uint8_t)((r << 3) | (r >> 2));
            rgb[3 * i + 1] = (uint8_t)((g << 2) | (g >> 4));
            rgb[3 * i + 2] = (uint8_t)((b << 3) | (b >> 2));
        }
    }
    return 0;
}
