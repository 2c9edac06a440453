/*
 * firmware/shade/tri.c - shade_triangle(): one screen-space triangle through the chosen method.
 *
 * Owns only the choice: it checks the request, fills the job (tri_job.h), runs the method
 * (methods.h) and sums its statistics. A triangle the rasterizer would not draw (culled, or no
 * pixel centre) costs the CPU methods no normal, light or plane: setup_draws_nothing() here,
 * before their unit normals. Adaptive sets up first and stops there by itself.
 */
#include "firmware/shade/shade.h"

#include <errno.h>
#include <stddef.h>

#include "firmware/shade/colours.h"
#include "firmware/shade/methods.h"

/* The methods that get the early test (setup_draws_nothing) and their unit normals here: all
 * but adaptive, whose plan_draw sets up first and stops at no pixel centre (its unit normals
 * only past its few-pixel case), and the Gouraud family (colours.h), which lights its three
 * vertices for one TRI that setup_draw culls. */
#define TESTED_EARLY                                                                              \
    (1u << SHADE_GOURAUD_SW | 1u << SHADE_HIGHLIGHT | 1u << SHADE_PHONG |                         \
     1u << SHADE_BISHOP_WEIMER | 1u << SHADE_SEGMENTS | 1u << SHADE_BISECTION | 1u << SHADE_SLERP)

static inline int
tested_early(enum shade_method m)
{
    return (TESTED_EARLY >> m) & 1u;
}

static inline __attribute__((always_inline)) int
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
    if (m == SHADE_ADAPTIVE) {
        err = run_method(&j, SHADE_ADAPTIVE); /* the common case straight to plan_draw */
    } else if (tested_early(m) &&
               setup_draws_nothing(v[0].x, v[0].y, v[1].x, v[1].y, v[2].x, v[2].y, cfg)) {
        ctx->last.method = (uint8_t)m; /* culled or no pixel centre: no normal, light or plane */
        err = 0;
    } else {
        if (m != SHADE_GOURAUD) { /* gouraud: light_cache.h normalizes what it lights */
            tri_unit_normals(&j);
        }
        err = run_method(&j, m);
    }
    ctx->last.exact_evals = j.env.exact_evals;
    ctx->last.culled = ctx->last.pieces == 0;
    ctx->total.triangles++;
    ctx->total.culled += ctx->last.culled;
    ctx->total.by_method[ctx->last.method]++;
    ctx->total.exact_evals += ctx->last.exact_evals;
    ctx->total.cpu_pixels += ctx->last.cpu_pixels;
    return err;
}
