/*
 * firmware/shade/tri.c - shade_triangle(): one screen-space triangle through the chosen method.
 *
 * Owns the dispatch by method, the vertex lighting of the Gouraud family (TRI commands: the
 * rasterizer interpolates), and the span loop of the CPU methods: the rasterizer's own coverage
 * (setup_span_next), the normal planes of setup (Q1.14 normals -> Q2.30 planes), spans cut into
 * chunks of at most SHADE_CHUNK pixels (slerp: whole spans) whose first normal comes from the
 * exact plane, a kernel of span.h per chunk, and PIXELS commands.
 */
#include "firmware/shade/shade.h"

#include <errno.h>
#include <stddef.h>

#include "firmware/fixed/fxmath.h"
#include "firmware/shade/span.h"
#include "firmware/shade/tri.h"

/* Chunk length of the CPU span loop: bounds the line buffer and the plane-increment drift
 * (<= 256 * 2^-30 per normal component). slerp takes whole spans (<= SHADE_SPAN_MAX px; its
 * normals n0 + j dn are the plane's at0 + dx i all the same, wrapping): a chunk would cost it a
 * bound set-up, an exact first end and a cut piece (~4 instructions per pixel on the bench's
 * 1248-px spans). */
#define SHADE_CHUNK 256

static uint8_t line_rgb[3 * SHADE_SPAN_MAX];

static void
to_setup_vertex(struct setup_vertex *sv, int32_t x, int32_t y, uint32_t z24, const uint8_t rgb[3])
{
    sv->x = x;
    sv->y = y;
    sv->z = z24;
    sv->r = rgb[0];
    sv->g = rgb[1];
    sv->b = rgb[2];
}

int
tri_emit_rgb(struct tri_job *j, const int32_t xy[3][2], const uint32_t z[3],
             const uint8_t rgb[3][3])
{
    struct setup_vertex sv[3];
    int err;
    int k;

    for (k = 0; k < 3; k++) {
        to_setup_vertex(&sv[k], xy[k][0], xy[k][1], z[k], rgb[k]);
    }
    err = setup_draw(j->dev, sv, j->cfg);
    if (err == SETUP_CULLED) {
        return 0;
    }
    if (err == 0) {
        j->st->pieces++;
    }
    return err;
}

static void
vertex_xyz(const struct tri_job *j, int32_t xy[3][2], uint32_t z[3])
{
    int k;

    for (k = 0; k < 3; k++) {
        xy[k][0] = j->v[k].x;
        xy[k][1] = j->v[k].y;
        z[k] = j->v[k].z >> 8;
    }
}

static void
to_u8(const q8_16_t v[3], uint8_t out[3])
{
    int c;

    for (c = 0; c < 3; c++) {
        out[c] = (uint8_t)q8_16_to_u8_sat(v[c]);
    }
}

/* vertex, flat and gouraud: one TRI with per-vertex colours. */
static int
draw_tri_colours(struct tri_job *j, enum shade_method m)
{
    int32_t xy[3][2];
    uint32_t z[3];
    uint8_t rgb[3][3];
    q8_16_t lit[3];
    int k;

    vertex_xyz(j, xy, z);
    if (m == SHADE_FLAT) {
        int32_t sum[3];
        int32_t n[3];

        for (k = 0; k < 3; k++) {
            sum[k] = (j->nu[0][k] >> 2) + (j->nu[1][k] >> 2) + (j->nu[2][k] >> 2);
        }
        if (fx_normalize3(sum, n) != 0) {
            n[0] = 0;
            n[1] = 0;
            n[2] = -Q30_ONE;
        }
        (void)shade_eval_unit(&j->env, n, lit);
        to_u8(lit, rgb[0]);
        for (k = 1; k < 3; k++) {
            rgb[k][0] = rgb[0][0];
            rgb[k][1] = rgb[0][1];
            rgb[k][2] = rgb[0][2];
        }
    } else {
        for (k = 0; k < 3; k++) {
            if (m == SHADE_VERTEX) {
                rgb[k][0] = j->v[k].rgb[0];
                rgb[k][1] = j->v[k].rgb[1];
                rgb[k][2] = j->v[k].rgb[2];
            } else {
                (void)shade_eval_unit(&j->env, j->nu[k], lit);
                to_u8(lit, rgb[k]);
            }
        }
    }
    return tri_emit_rgb(j, xy, z, rgb);
}

int
tri_setup_planes(struct tri_job *j, struct setup_vertex sv[3], struct setup_tri *t,
                 struct setup_plane pl[3], const uint8_t (*rgb)[3])
{
    static const uint8_t black[3] = {0, 0, 0};
    int err;
    int k;
    int c;

    for (k = 0; k < 3; k++) {
        to_setup_vertex(&sv[k], j->v[k].x, j->v[k].y, j->v[k].z >> 8, rgb ? rgb[k] : black);
    }
    err = setup_triangle(t, sv, j->cfg);
    if (err != 0) {
        return err == SETUP_CULLED ? 1 : err;
    }
    if (t->bx0 >= t->bx1 || t->by0 >= t->by1) {
        return 1;
    }
    j->t = t;
    for (c = 0; c < 3; c++) {
        int32_t a[3];

        for (k = 0; k < 3; k++) {
            a[k] = rgb ? rgb[k][c] : j->v[k].n[c];
        }
        setup_plane_orig(t, a, &pl[c]);
    }
    return 0;
}

/* The CPU span loop shared by gouraud-sw and the per-pixel kernels, in chunks of at most
 * chunk px (a constant at each caller below, so each gets its own copy). */
static inline __attribute__((always_inline)) int
draw_spans_chunked(struct tri_job *j, enum shade_method m, int chunk)
{
    struct setup_vertex sv[3];
    struct setup_tri t;
    struct setup_plane pl[3];
    struct setup_span_iter it;
    struct setup_span sp;
    uint8_t lit_rgb[3][3];
    int seg_m = -1;
    int err;
    int k;
    int c;

    if (m == SHADE_GOURAUD_SW) {
        for (k = 0; k < 3; k++) {
            q8_16_t lit[3];

            (void)shade_eval_unit(&j->env, j->nu[k], lit);
            to_u8(lit, lit_rgb[k]);
        }
    }
    /* gouraud-sw: the TRI's colour planes; others: the Q1.14 normal planes (Q2.30) */
    err = tri_setup_planes(j, sv, &t, pl, m == SHADE_GOURAUD_SW ? lit_rgb : NULL);
    if (err != 0) {
        return err > 0 ? 0 : err;
    }
    if (m == SHADE_SEGMENTS) {
        /* one segment length for the whole triangle: omega from the x-gradient of the normal
         * plane, R = 1 if the highlight cap touches the triangle, else the vertices' max N.H */
        q2_30_t r2 = 0;

        if (plan_highlight_tests(j->nu, j->env.lt->h, j->env.m->cap_lambda) != 0) {
            r2 = Q30_ONE;
        } else {
            for (k = 0; k < 3; k++) {
                q2_30_t nh = q30_dot3(j->nu[k], j->env.lt->h);

                r2 = nh > 0 && q30_mul(nh, nh) > r2 ? q30_mul(nh, nh) : r2;
            }
        }
        seg_m = span_segments_m(&j->env, (q2_30_t[3]){pl[0].dx, pl[1].dx, pl[2].dx}, r2);
    }
    j->st->pieces = 1;
    setup_span_begin(&it, &t);
    while (setup_span_next(&it, &sp)) {
        int x;

        for (x = sp.x0; x < sp.x1; x += chunk) {
            int w = sp.x1 - x < chunk ? sp.x1 - x : chunk;
            int px = x - t.bx0;
            int py = sp.y - t.by0;

            if (m == SHADE_GOURAUD_SW) {
                q8_16_t i0[3];
                q8_16_t di[3];

                for (c = 0; c < 3; c++) {
                    i0[c] = q_add_wrap(setup_plane_at(&pl[c], px, py), 1 << 15);
                    di[c] = pl[c].dx;
                }
                span_gouraud(i0, di, w, line_rgb);
            } else {
                struct shade_span_in s;

                s.w = w;
                for (c = 0; c < 3; c++) {
                    s.n0[c] = setup_plane_at(&pl[c], px, py);
                    s.dn[c] = pl[c].dx;
                }
                switch (m) {
                case SHADE_PHONG:
                    span_phong(&j->env, &s, line_rgb);
                    break;
                case SHADE_SLERP:
                    span_slerp(&j->env, &s, line_rgb);
                    break;
                case SHADE_SEGMENTS:
                    span_segments_fixed(&j->env, &s, seg_m, line_rgb);
                    break;
                default:
                    span_bisection(&j->env, &s, line_rgb);
                    break;
                }
            }
            err = tri_emit_span(j, sp.y, x, w, line_rgb);
            if (err != 0) {
                return err;
            }
        }
    }
    return 0;
}

static int
draw_spans(struct tri_job *j, enum shade_method m)
{
    return draw_spans_chunked(j, m, SHADE_CHUNK);
}

/* noinline: inlined, its copy would change shade_triangle's code for every other method */
static __attribute__((noinline)) int
draw_slerp_spans(struct tri_job *j)
{
    return draw_spans_chunked(j, SHADE_SLERP, SHADE_SPAN_MAX);
}

static int
run_method(struct tri_job *j, enum shade_method m)
{
    j->st->method = (uint8_t)m;
    switch (m) {
    case SHADE_VERTEX:
    case SHADE_FLAT:
    case SHADE_GOURAUD:
        return draw_tri_colours(j, m);
    case SHADE_HIGHLIGHT:
        return highlight_draw(j);
    case SHADE_BISHOP_WEIMER: {
        int err = bishop_weimer_draw(j);

        if (err == BW_FALLBACK) {
            j->st->method = SHADE_PHONG;
            return draw_spans(j, SHADE_PHONG);
        }
        return err;
    }
    case SHADE_SLERP:
        return draw_slerp_spans(j);
    case SHADE_GOURAUD_SW:
    case SHADE_PHONG:
    case SHADE_SEGMENTS:
    case SHADE_BISECTION:
        return draw_spans(j, m);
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
    err = m == SHADE_ADAPTIVE ? plan_draw(&j) : run_method(&j, m);
    ctx->last.exact_evals = j.env.exact_evals;
    ctx->last.culled = ctx->last.pieces == 0;
    ctx->total.triangles++;
    ctx->total.culled += ctx->last.culled;
    ctx->total.by_method[ctx->last.method]++;
    ctx->total.exact_evals += ctx->last.exact_evals;
    ctx->total.cpu_pixels += ctx->last.cpu_pixels;
    return err;
}
