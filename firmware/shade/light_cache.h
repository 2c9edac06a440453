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

/* The table (light_cache.c); the lookup is inline in the gouraud method, the rest out of line. */
struct light_cache_entry {
    uint32_t k0, k1; /* n[0] | n[1] << 16, n[2] | generation << 16 (each as uint16) */
    uint8_t rgb[4];
};

struct light_cache_state {
    const struct shade_material *m;
    enum shade_brdf brdf;
    struct shade_material_params p;
    struct shade_light lt;
};

struct light_cache {
    struct light_cache_state st; /* what the colours were computed under */
    uint32_t gen;                /* current generation << 16, never 0 */
    struct light_cache_entry e[1u << LIGHT_CACHE_BITS];
};

extern struct light_cache light_cache;

/* Out of line: a new state (the table cleared), and one entry lit (fx_normalize3 as
 * tri_unit_normals, shade_eval_unit, tri_to_u8). */
void light_cache_restart(const struct shade_env *env);
void light_cache_fill(struct shade_env *env, const q1_14_t n[3], uint32_t k0, uint32_t k1,
                      struct light_cache_entry *e);

/* Once per triangle: the table holds colours of env's state (material pointer and parameters,
 * BRDF, light: everything shade_eval_unit reads), field by field, no padding compared. */
static inline void
light_cache_check(const struct shade_env *env)
{
    const struct light_cache_state *s = &light_cache.st;
    const struct shade_material_params *p = &env->m->p;
    uint32_t diff = (uint32_t)(s->m != env->m) | (uint32_t)(s->brdf != env->brdf) |
                    (uint32_t)(s->p.rgb[0] ^ p->rgb[0]) | (uint32_t)(s->p.rgb[1] ^ p->rgb[1]) |
                    (uint32_t)(s->p.rgb[2] ^ p->rgb[2]) | (uint32_t)(s->p.ka ^ p->ka) |
                    (uint32_t)(s->p.kd ^ p->kd) | (uint32_t)(s->p.ks ^ p->ks) |
                    (uint32_t)(s->p.n ^ p->n);

    for (int c = 0; c < 3; c++) {
        diff |= (uint32_t)(s->lt.l[c] ^ env->lt->l[c]) | (uint32_t)(s->lt.h[c] ^ env->lt->h[c]);
    }
    if (diff != 0) {
        light_cache_restart(env);
    }
}

/* The 8-bit lit colour of the normal n under env (after light_cache_check) into rgb[0..2]. */
static inline void
light_cache_rgb(struct shade_env *env, const q1_14_t n[3], uint8_t *rgb)
{
    uint32_t k0 = (uint32_t)(uint16_t)n[0] | (uint32_t)(uint16_t)n[1] << 16;
    uint32_t k1 = (uint32_t)(uint16_t)n[2] | light_cache.gen;
    uint32_t h = k0 * 0x9e3779b1u ^ k1 * 0x85ebca6bu; /* a multiplicative hash, its top bits */
    struct light_cache_entry *e;

    h = (h ^ (h >> 15)) * 0x2c1b3c6du;
    e = &light_cache.e[h >> (32 - LIGHT_CACHE_BITS)];
    if (e->k0 != k0 || e->k1 != k1) {
        light_cache_fill(env, n, k0, k1, e);
    }
    rgb[0] = e->rgb[0];
    rgb[1] = e->rgb[1];
    rgb[2] = e->rgb[2];
}

/* Forget every entry (the next triangle lights its vertices again): O(1), a new generation. */
void light_cache_clear(void);

#endif /* FIRMWARE_SHADE_LIGHT_CACHE_H */
