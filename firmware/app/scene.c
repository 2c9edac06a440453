/*
 * firmware/app/scene.c - defaults and validation of the scene state (see scene.h).
 */
#include "firmware/app/scene.h"

#include <string.h>

#include "firmware/link/wire.h"

void
scene_init(struct scene *s)
{
    memset(s, 0, sizeof(*s));
    /* Toward the viewer and up-left: (-1, -1, -2) / sqrt(6) in Q1.14. */
    s->light[0].dir[0] = -6689;
    s->light[0].dir[1] = -6689;
    s->light[0].dir[2] = -13377;
    s->n_lights = 1;
    for (unsigned i = 0; i < MSG_MAX_MATERIALS; i++) {
        s->material[i].index = (uint8_t)i;
        s->material[i].rgb[0] = s->material[i].rgb[1] = s->material[i].rgb[2] = 200;
        s->material[i].ka = 3277;  /* 0.1 in UQ1.15 */
        s->material[i].kd = 22938; /* 0.7 */
        s->material[i].ks = 6554;  /* 0.2 */
        s->material[i].shininess = 32;
    }
    s->width = 320;
    s->height = 240;
    s->method = MSG_SHADE_ADAPTIVE;
    s->brdf = MSG_BRDF_TABLE;
    s->clear_depth = 0xFFFFFFFFu;
}

int
scene_light_usable(const int16_t dir[3])
{
    return dir[0] != 0 || dir[1] != 0 || dir[2] < 0;
}

int
scene_apply(struct scene *s, const struct msg_state_item *it, uint16_t max_w, uint16_t max_h)
{
    switch (it->type) {
    case MSG_ST_LIGHT:
        if (it->u.light.index >= MSG_MAX_LIGHTS || !scene_light_usable(it->u.light.dir)) {
            return LINK_E_BAD_STATE;
        }
        s->light[it->u.light.index] = it->u.light;
        if (it->u.light.index >= s->n_lights) {
            s->n_lights = (uint8_t)(it->u.light.index + 1u);
        }
        return 0;
    case MSG_ST_MATERIAL:
        /* ka, kd, ks in [0, 2] (UQ1.15 up to 65535 ~ 2.0), shininess in [1, 1000]. */
        if (it->u.material.index >= MSG_MAX_MATERIALS || it->u.material.shininess < 1 ||
            it->u.material.shininess > 1000) {
            return LINK_E_BAD_STATE;
        }
        s->material[it->u.material.index] = it->u.material;
        return 0;
    case MSG_ST_VIEWPORT:
        if (it->u.viewport.w == 0 || it->u.viewport.h == 0 || it->u.viewport.w > max_w ||
            it->u.viewport.h > max_h) {
            return LINK_E_BAD_STATE;
        }
        s->width = it->u.viewport.w;
        s->height = it->u.viewport.h;
        return 0;
    case MSG_ST_SHADING:
        if (it->u.shading.method >= MSG_SHADE_COUNT || it->u.shading.brdf >= MSG_BRDF_COUNT) {
            return LINK_E_BAD_STATE;
        }
        s->method = it->u.shading.method;
        s->brdf = it->u.shading.brdf;
        return 0;
    case MSG_ST_CLEAR:
        memcpy(s->clear_rgb, it->u.clear.rgb, 3);
        s->clear_depth = it->u.clear.depth;
        return 0;
    default:
        return 0; /* unknown state items are ignored (a later minor version) */
    }
}
