/*
 * firmware/shade/light_cache.c - the gouraud method's table of lit vertex colours
 * (light_cache.h): the table, its clear, its restart on a new state and the fill of an entry.
 */
#include "firmware/shade/light_cache.h"

#include "firmware/shade/tri_job.h"

/* k1 carries the generation in its top half: light_cache_clear() moves to the next one, so the
 * entries of an older one never match (the whole table is wiped only when the 16-bit
 * generation wraps; 0 is never current, and zeroed entries are empty). The zeroed state's
 * material pointer is NULL, never a caller's: the first triangle restarts. */
struct light_cache light_cache = {.gen = 1u << 16};

void
light_cache_clear(void)
{
    light_cache.gen += 1u << 16;
    if (light_cache.gen == 0) {
        for (uint32_t i = 0; i < (1u << LIGHT_CACHE_BITS); i++) {
            light_cache.e[i].k1 = 0;
        }
        light_cache.gen = 1u << 16;
    }
}

void
light_cache_restart(const struct shade_env *env)
{
    light_cache.st.m = env->m;
    light_cache.st.brdf = env->brdf;
    light_cache.st.p = env->m->p;
    light_cache.st.lt = *env->lt;
    light_cache_clear();
}

void
light_cache_fill(struct shade_env *env, const q1_14_t n16[3], uint32_t k0, uint32_t k1,
                 struct light_cache_entry *e)
{
    int32_t n[3] = {n16[0], n16[1], n16[2]};
    int32_t nu[3];
    q8_16_t lit[3];

    if (fx_normalize3(n, nu) != 0) {
        nu[0] = 0;
        nu[1] = 0;
        nu[2] = -Q30_ONE; /* a zero normal faces the viewer, as tri_unit_normals */
    }
    (void)shade_eval_unit(env, nu, lit);
    tri_to_u8(lit, e->rgb);
    e->k0 = k0;
    e->k1 = k1;
}
