/*
 * firmware/shade/eval.h - the full lighting model at one normal, and the shading tail shared by
 * every per-pixel kernel (combine the diffuse and specular scalars with the material).
 *
 * Formats: N.L and spec as Q2.30 scalars (clamped to [0, 1] here), intensities Q8.16 per
 * channel (unclamped: clamped once, at the output, docs/METHODS.md 1 and H17). Rounding: each
 * product truncates (mulhu), the final level rounds half up.
 */
#ifndef FIRMWARE_SHADE_EVAL_H
#define FIRMWARE_SHADE_EVAL_H

#include <stdint.h>

#include "firmware/fixed/q.h"
#include "firmware/shade/brdf.h"
#include "firmware/shade/shade.h"

/* Everything a kernel needs besides its geometry. */
struct shade_env {
    const struct shade_material *m;
    enum shade_brdf brdf;
    const struct shade_light *lt;
    q8_16_t delta;        /* tolerance for adaptive kernels, levels Q8.16 */
    uint32_t exact_evals; /* incremented by kernels: full-model evaluations */
};

/* I_c = C_c ka + C_c kd d + 255 ks s, Q8.16 (d, s in [0, 1] Q2.30; negative d means 0). */
static inline void
shade_combine(const struct shade_material *m, q2_30_t d, q2_30_t s, q8_16_t out[3])
{
    uint32_t du = d > 0 ? (uint32_t)d << 1 : 0u;
    uint32_t su = s > 0 ? (uint32_t)s << 1 : 0u;
    q8_16_t sp = (q8_16_t)(q_mulhu(m->spec, su) >> 6);
    int c;

    for (c = 0; c < 3; c++) {
        out[c] = m->amb[c] + (q8_16_t)(q_mulhu(m->dif[c], du) >> 6) + sp;
    }
}

/*
 * The per-pixel shading tail with the material's constants copied into a local (so that the
 * byte stores of the output, which may alias anything, do not force reloads every pixel):
 * load it once per span with shade_tail_load(), then shade_tail_pixel() per pixel.
 */
struct shade_tail {
    q8_16_t amb0, amb1, amb2;
    uint32_t dif0, dif1, dif2;
    uint32_t spec;
    uint32_t pow_mult;
    const int32_t *lut;
    const struct shade_material *m;
    enum shade_brdf brdf;
};

static inline void
shade_tail_load(struct shade_tail *t, const struct shade_env *env)
{
    const struct shade_material *m = env->m;

    t->amb0 = m->amb[0];
    t->amb1 = m->amb[1];
    t->amb2 = m->amb[2];
    t->dif0 = m->dif[0];
    t->dif1 = m->dif[1];
    t->dif2 = m->dif[2];
    t->spec = m->spec;
    t->pow_mult = m->pow_mult;
    t->lut = m->pow_lut;
    t->m = m;
    t->brdf = env->brdf;
}

/* d = N.L and lambda (Q2.30) -> the three 8-bit levels lv[0..2] (R, G, B), for the BRDF brdf
 * (a constant in loops specialized for one). Same arithmetic as shade_combine. Always inlined:
 * it is the pixel loops' body (GCC's flatten missed it in two of them). */
static inline __attribute__((always_inline)) void
shade_tail_levels(const struct shade_tail *t, enum shade_brdf brdf, q2_30_t d, q2_30_t lambda,
                  uint32_t lv[3])
{
    q2_30_t s;
    uint32_t du = d > 0 ? (uint32_t)d << 1 : 0u;
    q8_16_t sp;

    if (brdf == SHADE_BRDF_TABLE) {
        if ((uint32_t)lambda >= (uint32_t)Q30_ONE) {
            s = lambda < 0 ? Q30_ONE : 0;
        } else {
            s = brdf_table_lookup(t->lut, t->pow_mult, lambda);
        }
    } else {
        s = brdf_spec_other(t->m, brdf, lambda);
    }
    sp = (q8_16_t)(q_mulhu(t->spec, s > 0 ? (uint32_t)s << 1 : 0u) >> 6);
    lv[0] = q8_16_to_u8_sat(t->amb0 + (q8_16_t)(q_mulhu(t->dif0, du) >> 6) + sp);
    lv[1] = q8_16_to_u8_sat(t->amb1 + (q8_16_t)(q_mulhu(t->dif1, du) >> 6) + sp);
    lv[2] = q8_16_to_u8_sat(t->amb2 + (q8_16_t)(q_mulhu(t->dif2, du) >> 6) + sp);
}

/* The same as three bytes at rgb, for the tail's own BRDF. */
static inline __attribute__((always_inline)) void
shade_tail_pixel(const struct shade_tail *t, q2_30_t d, q2_30_t lambda, uint8_t *rgb)
{
    uint32_t lv[3];

    shade_tail_levels(t, t->brdf, d, lambda, lv);
    rgb[0] = (uint8_t)lv[0];
    rgb[1] = (uint8_t)lv[1];
    rgb[2] = (uint8_t)lv[2];
}

/* lambda = |N - H|^2 / 2 for a unit N (Q2.30), in 64 bits. */
static inline q2_30_t
shade_lambda(const int32_t n[3], const int32_t h[3])
{
    int64_t a = n[0] - h[0];
    int64_t b = n[1] - h[1];
    int64_t c = n[2] - h[2];

    return (q2_30_t)((a * a + b * b + c * c + (1ll << 30)) >> 31);
}

/* The full model at a unit normal n (Q2.30): Q8.16 per channel. Counts one exact evaluation.
 * Returns N.L (Q2.30, before the max(0, .)), which callers use to find the terminator. */
q2_30_t shade_eval_unit(struct shade_env *env, const int32_t n[3], q8_16_t out[3]);

/* The same for any non-zero normal (normalized first, 2 Newton steps); a zero normal gives the
 * ambient term only. */
void shade_eval(struct shade_env *env, const int32_t n[3], q8_16_t out[3]);

#endif /* FIRMWARE_SHADE_EVAL_H */
