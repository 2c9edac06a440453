/*
 * firmware/shade/eval.c - the full lighting model at one normal (vertices, split points,
 * segment ends, span seeds). See eval.h for formats.
 */
#include "firmware/shade/eval.h"

#include "firmware/fixed/fxmath.h"
#include "firmware/shade/span.h"

q2_30_t
shade_eval_unit(struct shade_env *env, const int32_t n[3], q8_16_t out[3])
{
    q2_30_t d = q30_dot3(n, env->lt->l);
    q2_30_t s = brdf_spec(env->m, env->brdf, shade_lambda(n, env->lt->h));

    env->exact_evals++;
    shade_combine(env->m, d, s, out);
    return d;
}

void
shade_eval(struct shade_env *env, const int32_t n[3], q8_16_t out[3])
{
    int32_t u[3];

    if (fx_normalize3(n, u) != 0) {
        shade_combine(env->m, 0, 0, out);
        env->exact_evals++;
        return;
    }
    shade_eval_unit(env, u, out);
}

void
span_unit_normal(const struct shade_span_in *s, int j, int32_t out[3])
{
    int32_t n[3];
    int c;

    for (c = 0; c < 3; c++) {
        n[c] = q_add_wrap(s->n0[c], (int32_t)((uint32_t)s->dn[c] * (uint32_t)j));
    }
    if (fx_normalize3(n, out) != 0) {
        /* A zero interpolated normal (antiparallel vertex normals): no lighting direction;
         * use -V so only the ambient and whatever faces the viewer remain, never a NaN. */
        out[0] = 0;
        out[1] = 0;
        out[2] = -Q30_ONE;
    }
}
