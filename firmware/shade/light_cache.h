/*
 * firmware/shade/light_cache.h - the gouraud method's lit vertex colours, kept per input normal
 * (issue 19: light a vertex once). In immediate mode the wire repeats every shared vertex with
 * its normal, so a mesh's vertex reaches the firmware once per triangle around it (about six
 * times); its colour is a function of the Q1.14 normal and of the shading state alone (a
 * directional light and viewer), so a direct-mapped table keyed on the normal's 48 bits lights
 * it once: a hit costs a lookup instead of fx_normalize3 and the lighting model. The table
 * remembers the state it was filled under (material pointer and parameters, BRDF, light) and
 * clears itself when a triangle comes with another. Colours are those of the uncached path, bit
 * for bit (the bench's frame CRCs; tests/shade/test_tri.c compares both paths).
 */
#ifndef FIRMWARE_SHADE_LIGHT_CACHE_H
#define FIRMWARE_SHADE_LIGHT_CACHE_H

#include <stdint.h>

#include "firmware/shade/eval.h"
#include "firmware/shade/shade.h"

#define LIGHT_CACHE_BITS 10 /* 1024 entries, 12 KiB: 71-87 % hits on the bench's meshes */

/* rgb[k]: the 8-bit lit colour of the normal v[k].n under env (as tri_unit_normals,
 * shade_eval_unit and tri_to_u8 give it), k = 0, 1, 2. */
void light_cache_rgb3(struct shade_env *env, const struct shade_vertex v[3], uint8_t rgb[3][3]);

/* Forget every entry (the next triangle lights its vertices again): O(1), a new generation. */
void light_cache_clear(void);

#endif /* FIRMWARE_SHADE_LIGHT_CACHE_H */
