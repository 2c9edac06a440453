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

/* Whether a light direction (Q1.14, toward the light) can be shaded: not zero, and not
 * straight behind the scene (0, 0, +z), where the half vector H = normalize(L + V), V = (0, 0,
 * -1), is undefined (firmware/shade's shade_light_set fails for some such z and rounds its way
 * to an arbitrary H for others; the reference fails for all). The one rule for lights:
 * SET_STATE refuses what it refuses (BAD_STATE), and the host tool checks its quantized
 * --light with it (tests/tristream/test_scene.c holds it against shade_light_set and the
 * reference, ref_shade_normal). */
int scene_light_usable(const int16_t dir[3]);

/* Apply one SET_STATE item. Returns 0 or a positive LINK_E_* code (the item is then not
 * applied): LINK_E_BAD_STATE for out-of-range values (index >= max, a light that is not
 * scene_light_usable, zero/huge viewport, unknown method), nothing for unknown item types
 * (ignored, returns 0). The viewport is bounded by max_w x max_h (the framebuffer the device
 * has). */
int scene_apply(struct scene *s, const struct msg_state_item *it, uint16_t max_w,
                uint16_t max_h);

#endif /* FIRMWARE_APP_SCENE_H */
