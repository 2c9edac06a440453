/*
 * model/rast_draw.c: the model's pixel pipeline: framebuffer and z-buffer mapping and
 * checks, the clip rectangle (scissor within the framebuffer), the z test (LESS) and the
 * conversion of interpolated values to the framebuffer format.
 */
#include "model/rast_draw.h"

#include <stddef.h>

#include "hal/bits.h"
#include "hal/gen/rast_regs.h"
#include "hal/rast_cmd.h"

#define REG(m, name) ((m)->regs[RAST_##name / 4u])

int
rast_draw_begin(struct rast_model *m, struct rast_draw *d, uint32_t flags)
{
    uint32_t bpp;

    d->width = REG(m, FB_WIDTH);
    d->height = REG(m, FB_HEIGHT);
    d->stride = REG(m, FB_STRIDE);
    d->format = REG(m, FB_FORMAT);
    d->flags = flags;
    d->pixels = 0;
    d->zrejected = 0;
    if (d->format == RAST_FB_FORMAT_FMT_XRGB8888) {
        bpp = 4;
    } else if (d->format == RAST_FB_FORMAT_FMT_RGB565) {
        bpp = 2;
    } else {
        return -(int)RAST_STATUS_ERROR_BAD_CONFIG;
    }
    if (d->width == 0 || d->width > 4096 || d->height == 0 || d->height > 4096 ||
        d->stride < d->width * bpp) {
        return -(int)RAST_STATUS_ERROR_BAD_CONFIG;
    }
    d->fb = m->map(REG(m, FB_BASE), d->stride * d->height);
    if (d->fb == NULL) {
        return -(int)RAST_STATUS_ERROR_DMA;
    }
    d->zb = NULL;
    if (flags & (RAST_DRAW_ZTEST | RAST_DRAW_ZWRITE)) {
        d->zb = m->map(REG(m, ZB_BASE), d->width * d->height * 4u);
        if (d->zb == NULL) {
            return -(int)RAST_STATUS_ERROR_DMA;
        }
    }
    d->cx0 = (int)FIELD_GET(RAST_SCISSOR_X_X0, REG(m, SCISSOR_X));
    d->cx1 = imin((int)FIELD_GET(RAST_SCISSOR_X_X1, REG(m, SCISSOR_X)), (int)d->width);
    d->cy0 = (int)FIELD_GET(RAST_SCISSOR_Y_Y0, REG(m, SCISSOR_Y));
    d->cy1 = imin((int)FIELD_GET(RAST_SCISSOR_Y_Y1, REG(m, SCISSOR_Y)), (int)d->height);
    d->cx0 = imax(0, imin(d->cx0, d->cx1));
    d->cy0 = imax(0, imin(d->cy0, d->cy1));
    return 0;
}

/* clamp(v >> frac, 0, max), v a wrapped int32 plane value */
static uint32_t
clamp_out(uint32_t v, unsigned frac, uint32_t max)
{
    int32_t s = (int32_t)v >> frac;

    if (s < 0) {
        return 0;
    }
    return (uint32_t)s > max ? max : (uint32_t)s;
}

void
rast_draw_rgb(struct rast_draw *d, int x, int y, uint32_t rgb)
{
    uint8_t *row = d->fb + (uint32_t)y * d->stride;

    if (d->format == RAST_FB_FORMAT_FMT_XRGB8888) {
        ((uint32_t *)row)[x] = rgb & 0xffffffu;
    } else {
        uint32_t r = (rgb >> 16) & 0xffu, g = (rgb >> 8) & 0xffu, b = rgb & 0xffu;

        ((uint16_t *)row)[x] = (uint16_t)(((r >> 3) << 11) | ((g >> 2) << 5) | (b >> 3));
    }
    d->pixels++;
}

int
rast_draw_ztest(struct rast_draw *d, int x, int y, uint32_t zv)
{
    if (d->zb != NULL) {
        uint32_t *zp = &d->zb[(uint32_t)y * d->width + (uint32_t)x];
        uint32_t z = clamp_out(zv, RAST_Z_FRAC, RAST_Z_MAX);

        if ((d->flags & RAST_DRAW_ZTEST) && !(z < (*zp & RAST_Z_MAX))) {
            d->zrejected++;
            return 0;
        }
        if (d->flags & RAST_DRAW_ZWRITE) {
            *zp = z;
        }
    }
    return 1;
}

void
rast_draw_pixel(struct rast_draw *d, int x, int y, const uint32_t v[4])
{
    uint32_t rgb;

    if (!rast_draw_ztest(d, x, y, v[RAST_ATTR_Z])) {
        return;
    }
    rgb = clamp_out(v[RAST_ATTR_R], RAST_COLOR_FRAC, 255) << 16 |
          clamp_out(v[RAST_ATTR_G], RAST_COLOR_FRAC, 255) << 8 |
          clamp_out(v[RAST_ATTR_B], RAST_COLOR_FRAC, 255);
    rast_draw_rgb(d, x, y, rgb);
}
