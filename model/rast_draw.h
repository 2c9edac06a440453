/*
 * model/rast_draw.h: internal interface between the model's command processor
 * (rast_model.c) and its pixel pipeline and traversal units (rast_draw.c, rast_tri.c).
 */
#ifndef MODEL_RAST_DRAW_H
#define MODEL_RAST_DRAW_H

#include <stdint.h>

#include "model/rast_model.h"

/* The pixel pipeline of one draw command: clip, z test, format conversion, counters. */
struct rast_draw {
    uint8_t *fb;
    uint32_t *zb;
    uint32_t stride, format, width, height;
    int cx0, cy0, cx1, cy1;       /* clip: scissor intersected with the framebuffer */
    uint32_t flags;               /* RAST_DRAW_ZTEST / ZWRITE */
    uint32_t pixels, zrejected;   /* counters of this command */
};

static inline int
imin(int a, int b)
{
    return a < b ? a : b;
}

static inline int
imax(int a, int b)
{
    return a > b ? a : b;
}

/* Negative model error codes are -(RAST_STATUS_ERROR_* value). */

/* Prepares d for a command drawing with flags; maps the buffers. 0 or -error code. */
int rast_draw_begin(struct rast_model *m, struct rast_draw *d, uint32_t flags);

/* Pixel (x, y), already known to be inside the clip, with attribute values v[R, G, B, Z]. */
void rast_draw_pixel(struct rast_draw *d, int x, int y, const uint32_t v[4]);

/* The z test and write of pixel (x, y) (inside the clip) for the plane value zv (Q24.7): 1 when
 * the pixel is to be drawn (always without a z buffer), 0 when rejected (counted). */
int rast_draw_ztest(struct rast_draw *d, int x, int y, uint32_t zv);

/* Colour pixel after its z test (PIXELS) or without one (CLEAR). */
void rast_draw_rgb(struct rast_draw *d, int x, int y, uint32_t rgb);

/* Executes a TRI (words[RAST_TRI_WORDS]); returns its cycles or -error code. */
int64_t rast_tri_exec(struct rast_model *m, struct rast_draw *d, const uint32_t *w);

/* Executes a TRI_V (words[RAST_TRI_V_WORDS]) through the setup unit; cycles or -error code. */
int64_t rast_setup_exec(struct rast_model *m, const uint32_t *w);

#endif /* MODEL_RAST_DRAW_H */
