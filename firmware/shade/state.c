/*
 * firmware/shade/state.c - light, material and context state of the shading kernels.
 *
 * Owns validation and the per-material preparation on the device (colour scales, the BRDF
 * constants and tables via brdf_prepare, the visible-highlight threshold used by the plans).
 * Integer only: log2/exp2 in fixed point where n is not an integer.
 */
#include "firmware/shade/shade.h"

#include <errno.h>
#include <string.h>

#include "firmware/fixed/fxmath.h"
#include "firmware/shade/brdf.h"

#define K_MAX (2 * Q16_ONE) /* ka, kd, ks in [0, 2] */
#define N_MIN Q16_ONE
#define N_MAX (1000 * Q16_ONE)

/* lambda at which 255 ks (1 - lambda)^n falls to 1/4 level: 1 - eps^(1/n), eps = 1/(1020 ks) */
static q2_30_t
cap_lambda(q16_16_t ks, q16_16_t n)
{
    uint64_t eps;
    uint64_t v;

    if (ks <= 0) {
        return 0;
    }
    eps = ((uint64_t)1 << 46) / ((uint64_t)1020 * (uint32_t)ks); /* Q2.30 */
    if (eps >= (uint64_t)Q30_ONE) {
        return 0; /* never visible */
    }
    /* eps^(1/n) = 2^(-(-log2 eps) / n) */
    v = ((uint64_t)fx_neglog2_q30((q2_30_t)eps) << 16) / (uint32_t)n;
    return Q30_ONE - fx_exp2neg_q30(v >= (31ull << 27) ? (31u << 27) : (uint32_t)v);
}

int
shade_material_prepare(struct shade_material *m, const struct shade_material_params *p)
{
    int c;

    if (m == NULL || p == NULL || p->ka < 0 || p->ka > K_MAX || p->kd < 0 || p->kd > K_MAX ||
        p->ks < 0 || p->ks > K_MAX || p->n < N_MIN || p->n > N_MAX) {
        return -EINVAL;
    }
    memset(m, 0, sizeof(*m));
    /* field by field: the caller's padding byte after rgb stays zero here, so a memcmp of two
     * prepared materials' p (plan_table.h's cache) compares only values */
    memcpy(m->p.rgb, p->rgb, sizeof(m->p.rgb));
    m->p.ka = p->ka;
    m->p.kd = p->kd;
    m->p.ks = p->ks;
    m->p.n = p->n;
    for (c = 0; c < 3; c++) {
        m->amb[c] = (q8_16_t)((uint32_t)p->rgb[c] * (uint32_t)p->ka);
        m->dif[c] = ((uint32_t)p->rgb[c] * (uint32_t)p->kd) << 7;
    }
    m->spec = (255u * (uint32_t)p->ks) << 7;
    brdf_prepare(m);
    m->cap_lambda = cap_lambda(p->ks, p->n);
    return 0;
}

int
shade_light_set(struct shade_light *lt, const int32_t dir[3])
{
    int32_t l[3];
    int32_t h[3];

    if (lt == NULL || fx_normalize3(dir, l) != 0) {
        return -EINVAL;
    }
    /* H = normalize(L + V), V = (0, 0, -1); L + V = 0 only for L = (0, 0, 1). */
    h[0] = l[0];
    h[1] = l[1];
    h[2] = l[2] - Q30_ONE;
    if (fx_normalize3(h, lt->h) != 0) {
        return -EINVAL;
    }
    memcpy(lt->l, l, sizeof(l));
    return 0;
}

void
shade_stats_reset(struct shade_ctx *ctx)
{
    memset(&ctx->total, 0, sizeof(ctx->total));
    memset(&ctx->last, 0, sizeof(ctx->last));
}

void
shade_ctx_init(struct shade_ctx *ctx)
{
    static const int32_t toward_viewer[3] = {0, 0, -Q30_ONE};

    memset(ctx, 0, sizeof(*ctx));
    ctx->method = SHADE_ADAPTIVE;
    ctx->brdf = SHADE_BRDF_TABLE;
    ctx->delta = 1 << 15;
    (void)shade_light_set(&ctx->light, toward_viewer);
}
