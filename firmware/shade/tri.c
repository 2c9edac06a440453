/*
 * firmware/shade/tri.c - shade_triangle(): one screen-space triangle through the chosen method.
 *
 * Owns only the choice: it checks the request, fills the job (tri_job.h), runs the method
 * (methods.h) and sums its statistics. A triangle the rasterizer would not draw (culled, or no
 * pixel centre in a bbox of up to SETUP_SCAN_BOX px: setup_draws_nothing) costs the other methods
 * no normal, light, plane or setup, the Gouraud family's hardware TRI included; adaptive sets up
 * first and stops there by itself, and normalizes only past its few-pixel case (plan.c).
 */
#include "firmware/shade/shade.h"

#include <errno.h>
#include <stddef.h>

#include "firmware/shade/colours.h"
#include "firmware/shade/methods.h"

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

/* setup_draws_nothing() on the job's vertices, centres scanned in boxes up to SETUP_SCAN_BOX */
static int
draws_nothing(const struct shade_vertex v[3], const struct setup_cfg *cfg)
{
    const int32_t x[3] = {v[0].x, v[1].x, v[2].x}, y[3] = {v[0].y, v[1].y, v[2].y};

    return setup_draws_nothing(x, y, cfg, SETUP_SCAN_BOX);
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
        /* the common case straight to plan_draw, which sets up first and stops at no pixel
         * centre: a scan here repeats setup's work for every drawn triangle (make bench: a 2-px
         * scan +1.3 % on wuson and tiny; a 32-px one listing the centres for the few-pixel
         * path +0.7-2 % on the meshes, -2 % on tiny) */
        err = run_method(&j, SHADE_ADAPTIVE);
    } else if (draws_nothing(v, cfg)) {
        /* culled or no pixel centre: no normal, light, plane or setup (exact: the rasterizer
         * would draw nothing of it) */
        ctx->last.method = (uint8_t)m;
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
