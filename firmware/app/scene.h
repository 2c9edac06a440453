/*
 * firmware/app/scene.h - the device's scene state, set by SET_STATE (absolute values).
 *
 * Owns the validation and storage of lights, materials, viewport, shading method and clear
 * values as they arrive from the link (firmware/link/msg.h). No link and no hardware here, so
 * it builds for the host too (tristream's `render --model` path).
 */
#ifndef FIRMWARE_APP_SCENE_H
#define FIRMWARE_APP_SCENE_H

#include <stdint.h>

#include "firmware/link/msg.h"

/* Defaults (firmware/link/PROTOCOL.md section 6): one light toward the viewer and up-left, a grey
 * material ka=0.1 kd=0.7 ks=0.2 n=32, 320x240, adaptive shading, exact BRDF, black clear. */
struct scene {
    struct msg_light light[MSG_MAX_LIGHTS];
    uint8_t n_lights;                  /* lights with index < n_lights are on */
    struct msg_material material[MSG_MAX_MATERIALS];
    uint16_t width, height;            /* viewport = framebuffer size in pixels */
    uint8_t method, brdf;              /* MSG_SHADE_*, MSG_BRDF_* */
    uint8_t clear_rgb[3];
    uint32_t clear_depth;              /* Q0.32 */
};

void scene_init(struct scene *s);

/* Apply one SET_STATE item. Returns 0 or a positive LINK_E_* code (the item is then not
 * applied): LINK_E_BAD_STATE for out-of-range values (index >= max, zero/huge viewport,
 * unknown method), nothing for unknown item types (ignored, returns 0). The viewport is
 * bounded by max_w x max_h (the framebuffer the device has). */
int scene_apply(struct scene *s, const struct msg_state_item *it, uint16_t max_w,
                uint16_t max_h);

#endif /* FIRMWARE_APP_SCENE_H */
