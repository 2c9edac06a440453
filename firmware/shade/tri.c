/*
 * firmware/shade/tri.c - shade_triangle(): one screen-space triangle through the chosen method.
 *
 * Owns only the choice: it checks the request, fills the job (tri_job.h), normalizes the vertex
 * normals for every method but adaptive, runs the method (methods.h) and sums its statistics.
 */
#include "firmware/shade/shade.h"

#include <errno.h>
#include <stddef.h>

#include "firmware/shade/colours.h"
#include "firmware/shade/methods.h"

static int
run_method(struct tri_job *j, enum shade_method m)
{
    j->st->method = (uint8_t)m;
    switch (m) {
    case SHADE_VERTEX:
    case SHADE_FLAT:
    case SHADE_GOURAUD:
        return colours_draw(j, m);
    case SHADE_HIGHLIGHT:
        return highlight_draw(j);
    case SHADE_BISHOP_WEIMER: {
        int err = bishop_weimer_draw(j);

        if (err == BW_FALLBACK) {
            j->st->method = SHADE_PHONG;
            return spans_draw(j, SHADE_PHONG);
        }
        return err;
    }
    case SHADE_SLERP:
        return spans_draw_slerp(j);
    case SHADE_GOURAUD_SW:
    case SHADE_PHONG:
    case SHADE_SEGMENTS:
    case SHADE_BISECTION:
        return spans_draw(j, m);
    case SHADE_ADAPTIVE:
        return plan_draw(j);
    default:
        return -EINVAL;
    }
}

int
shade_triangle(struct shade_ctx *ctx, const struct shade_material *mat,
               const struct shade_vertex v[3], struct rast_dev *dev, const struct setup_cfg *cfg)
{
    struct tri_job j;
    enum shade_method m = ctx->method;
    int err;

    if ((unsigned)ctx->method >= SHADE_METHOD_COUNT || (unsigned)ctx->brdf >= SHADE_BRDF_COUNT ||
        mat == NULL || v == NULL) {
        return -EINVAL;
    }
    ctx->last = (struct shade_tri_stats){0};
    j.env = (struct shade_env){mat, ctx->brdf, &ctx->light, ctx->delta, 0};
    j.v = v;
    j.dev = dev;
    j.cfg = cfg;
    j.st = &ctx->last;
    j.t = NULL;
    if (m != SHADE_ADAPTIVE) {
        tri_unit_normals(&j); /* plan_draw calls it once past its few-pixel case */
    }
    err = run_method(&j, m);
    ctx->last.exact_evals = j.env.exact_evals;
    ctx->last.culled = ctx->last.pieces == 0;
    ctx->total.triangles++;
    ctx->total.culled += ctx->last.culled;
    ctx->total.by_method[ctx->last.method]++;
    ctx->total.exact_evals += ctx->last.exact_evals;
    ctx->total.cpu_pixels += ctx->last.cpu_pixels;
    return err;
}
