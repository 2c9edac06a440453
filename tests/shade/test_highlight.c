/*
 * tests/shade/test_highlight.c - highlight-preserving Gouraud (firmware/shade/highlight.c) on
 * peaks that lie on or next to a shared edge (H15), end to end through the rasterizer model:
 * the per-triangle peak loss at n = 100 and 1000 over random triangle pairs against the double
 * reference (tests/shade/refmodel.h: per-pixel renormalized lerp of the same Q1.14 normals),
 * coverage (the pair and a mesh: every covered pixel written exactly once, nothing outside;
 * per triangle: only pixels within 1/32 px of an edge may change hands, the known limit of split
 * points rounded to 1/16 px), the seam error against plain Gouraud's, and the bench's H14 and
 * H15 geometries.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "firmware/shade/shade.h"
#include "hal/rast.h"
#include "tests/raster/rtest.h"
#include "tests/shade/refmodel.h"
#include "tests/target/check.h"
#include "tests/target/rng.h"

#define FW       160
#define FH       120
#define SENTINEL 0x00123456u
#define MAXT     64

static struct rtest R;
static struct rng G; /* the test's random stream (rng_init in main) */

struct scene {
    struct shade_ctx ctx;
    struct shade_material m;
    struct shade_material_params p;
    struct refmodel ref;
    struct shade_vertex v[3 * MAXT];
    int ntri;
};

/* What one drawing of a scene measured. */
struct result {
    double peak_loss;  /* max over triangles of (max ref - max drawn) over its covered pixels,
                        * those whose reference peak is below the clamp (255) */
    double plateau_loss; /* the same over the triangles whose reference reaches 255 */
    double seam;       /* largest error jump between 4-adjacent pixels of different triangles */
    int holes, extra;  /* covered but not written / written but not covered */
    int cracks;        /* of those, farther than 1/32 px from every unshared (outer) edge */
    int overdraw;      /* pixel writes beyond the pixels written (a pixel written twice) */
    unsigned pieces;   /* TRIs queued */
};

static void
cross(const double a[3], const double b[3], double out[3])
{
    out[0] = a[1] * b[2] - a[2] * b[1];
    out[1] = a[2] * b[0] - a[0] * b[2];
    out[2] = a[0] * b[1] - a[1] * b[0];
}

/* rgb, ka, kd, ks of the material; the light direction (toward the light). */
static void
scene_init(struct scene *s, const int rgb[3], double ka, double kd, double ks, double n,
           const double l[3])
{
    int32_t li[3];
    double lq[3];
    int k;

    memset(s, 0, sizeof(*s));
    s->p = (struct shade_material_params){{rgb[0], rgb[1], rgb[2]},
                                          (q16_16_t)llround(ka * 65536),
                                          (q16_16_t)llround(kd * 65536),
                                          (q16_16_t)llround(ks * 65536),
                                          (q16_16_t)llround(n * 65536)};
    shade_material_prepare(&s->m, &s->p);
    shade_ctx_init(&s->ctx);
    s->ctx.method = SHADE_HIGHLIGHT;
    for (k = 0; k < 3; k++) {
        li[k] = (int32_t)llround(l[k] * 16384);
        lq[k] = li[k];
    }
    shade_light_set(&s->ctx.light, li);
    refmodel_init(&s->ref, &s->p, lq);
}

/* Append a triangle: positions in pixels (-> Q12.4), unit normals (-> Q1.14). */
static void
scene_push(struct scene *s, const double p[3][2], const double n[3][3])
{
    int k, q;

    for (k = 0; k < 3; k++) {
        struct shade_vertex *v = &s->v[3 * s->ntri + k];

        v->x = (int32_t)llround(p[k][0] * 16);
        v->y = (int32_t)llround(p[k][1] * 16);
        v->z = 0;
        for (q = 0; q < 3; q++) {
            v->n[q] = (int16_t)llround(n[k][q] * 16384);
            v->rgb[q] = 0;
        }
    }
    s->ntri++;
}

/* The peak loss over every triangle, plateau or not. */
static double
peak_any(const struct result *r)
{
    return fmax(r->peak_loss, r->plateau_loss);
}

static void
setup_xy(const struct shade_vertex *v, struct setup_vertex sv[3])
{
    int k;

    for (k = 0; k < 3; k++) {
        sv[k] = (struct setup_vertex){v[k].x, v[k].y, 0, 0, 0, 0};
    }
}

/* The reference at pixel (i, j) of triangle v (covered by it), levels per channel. */
static void
ref_at(const struct scene *s, const struct shade_vertex *v, int i, int j, double out[3])
{
    double x = 16.0 * i + 8, y = 16.0 * j + 8, nn[3], b1, b2;
    double det = (double)(v[1].x - v[0].x) * (v[2].y - v[0].y) -
                 (double)(v[2].x - v[0].x) * (v[1].y - v[0].y);
    int k;

    b1 = ((x - v[0].x) * (v[2].y - v[0].y) - (v[2].x - v[0].x) * (y - v[0].y)) / det;
    b2 = ((v[1].x - v[0].x) * (y - v[0].y) - (x - v[0].x) * (v[1].y - v[0].y)) / det;
    for (k = 0; k < 3; k++) {
        nn[k] = v[0].n[k] + b1 * (v[1].n[k] - v[0].n[k]) + b2 * (v[2].n[k] - v[0].n[k]);
    }
    refmodel_eval(&s->ref, nn, out);
}

/*
 * Distance (Q12.4 units) from the centre of pixel (i, j) to the nearest unshared edge of the
 * scene (one no other triangle has, in either order): where a split point rounded off the edge
 * may move a pixel across the scene's outline (1/32 px), not a crack.
 */
static double
outer_edge_dist(const struct scene *s, int i, int j)
{
    double x = 16.0 * i + 8, y = 16.0 * j + 8, best = 1e9;
    int t, k, u, q;

    for (t = 0; t < s->ntri; t++) {
        for (k = 0; k < 3; k++) {
            const struct shade_vertex *a = &s->v[3 * t + k], *b = &s->v[3 * t + (k + 1) % 3];
            double ex = b->x - a->x, ey = b->y - a->y, along, dist;
            int shared = 0;

            for (u = 0; u < s->ntri && !shared; u++) {
                for (q = 0; q < 3 && u != t; q++) {
                    const struct shade_vertex *c = &s->v[3 * u + q],
                                              *d = &s->v[3 * u + (q + 1) % 3];

                    shared |= c->x == b->x && c->y == b->y && d->x == a->x && d->y == a->y;
                }
            }
            if (shared) {
                continue;
            }
            along = fmin(1, fmax(0, ((x - a->x) * ex + (y - a->y) * ey) / (ex * ex + ey * ey)));
            dist = hypot(x - a->x - along * ex, y - a->y - along * ey);
            best = fmin(best, dist);
        }
    }
    return best;
}

/* Draws the scene with method m (all triangles, one kick) and measures it. */
static int
measure(struct scene *s, enum shade_method m, struct result *r)
{
    static int owner[FW * FH];
    static double err[FW * FH];
    struct rast_perf p0, p1;
    int i, j, t, c, written = 0, e;

    memset(r, 0, sizeof(*r));
    s->ctx.method = m;
    e = rtest_clear(&R, SENTINEL);
    rast_perf_read(&R.dev, &p0);
    for (t = 0; t < s->ntri && e >= 0; t++) {
        e = shade_triangle(&s->ctx, &s->m, &s->v[3 * t], &R.dev, &R.cfg);
        r->pieces += s->ctx.last.pieces;
    }
    if (e >= 0) {
        e = rast_kick(&R.dev);
    }
    if (e >= 0) {
        e = rast_finish(&R.dev);
    }
    if (e < 0) {
        return e;
    }
    rast_perf_read(&R.dev, &p1);
    r->peak_loss = -999;
    r->plateau_loss = -999;
    for (j = 0; j < FH * FW; j++) {
        owner[j] = -1;
    }
    for (t = 0; t < s->ntri; t++) {
        struct setup_vertex sv[3];
        double ref_max = -1, got_max = -1;

        setup_xy(&s->v[3 * t], sv);
        for (j = 0; j < FH; j++) {
            for (i = 0; i < FW; i++) {
                uint32_t px = R.fb[j * FW + i];
                double ref[3];

                if (!rtest_ref_covered(sv, i, j)) {
                    continue;
                }
                owner[j * FW + i] = t;
                if (px == SENTINEL) {
                    continue;
                }
                ref_at(s, &s->v[3 * t], i, j, ref);
                err[j * FW + i] = 0;
                for (c = 0; c < 3; c++) {
                    double got = (px >> (16 - 8 * c)) & 0xff;

                    /* the error of the channel with the largest magnitude, signed */
                    if (fabs(got - ref[c]) > fabs(err[j * FW + i])) {
                        err[j * FW + i] = got - ref[c];
                    }
                    ref_max = fmax(ref_max, ref[c]);
                    got_max = fmax(got_max, got);
                }
            }
        }
        if (ref_max >= 255) {
            r->plateau_loss = fmax(r->plateau_loss, ref_max - got_max);
        } else if (ref_max >= 0) {
            r->peak_loss = fmax(r->peak_loss, ref_max - got_max);
        }
        if (getenv("SHADE_DEBUG") && m == SHADE_HIGHLIGHT && ref_max - got_max > 1.0) {
            printf("# %s triangle %d: ref max %.2f, drawn max %.2f\n", shade_method_name(m), t,
                   ref_max, got_max);
        }
    }
    for (j = 0; j < FH; j++) {
        for (i = 0; i < FW; i++) {
            int o = owner[j * FW + i];
            int w = R.fb[j * FW + i] != SENTINEL;

            written += w;
            r->holes += o >= 0 && !w;
            r->extra += o < 0 && w;
            r->cracks += (o >= 0) != w && outer_edge_dist(s, i, j) > 0.5;
            if (o < 0 || !w) {
                continue;
            }
            if (i + 1 < FW && owner[j * FW + i + 1] >= 0 && owner[j * FW + i + 1] != o &&
                R.fb[j * FW + i + 1] != SENTINEL) {
                r->seam = fmax(r->seam, fabs(err[j * FW + i] - err[j * FW + i + 1]));
            }
            if (j + 1 < FH && owner[(j + 1) * FW + i] >= 0 && owner[(j + 1) * FW + i] != o &&
                R.fb[(j + 1) * FW + i] != SENTINEL) {
                r->seam = fmax(r->seam, fabs(err[j * FW + i] - err[(j + 1) * FW + i]));
            }
        }
    }
    r->overdraw = (int)(p1.pixels - p0.pixels) - written;
    return 0;
}

/*
 * Per triangle alone: pixels whose coverage differs from the unsplit triangle. Each must have
 * its centre within 1/32 px (0.5 Q12.4 units) of an edge line (split points rounded to 1/16 px);
 * returns the number of differing pixels, *far the number of those farther away.
 */
static int
single_coverage(struct scene *s, int *far)
{
    int t, i, j, k, diff = 0;

    *far = 0;
    s->ctx.method = SHADE_HIGHLIGHT;
    for (t = 0; t < s->ntri; t++) {
        const struct shade_vertex *v = &s->v[3 * t];
        struct setup_vertex sv[3];
        int e = rtest_clear(&R, SENTINEL);

        if (e >= 0) {
            e = shade_triangle(&s->ctx, &s->m, v, &R.dev, &R.cfg);
        }
        if (e >= 0) {
            e = rast_kick(&R.dev);
        }
        if (e >= 0) {
            e = rast_finish(&R.dev);
        }
        if (e < 0) {
            *far += 1000;
            continue;
        }
        setup_xy(v, sv);
        for (j = 0; j < FH; j++) {
            for (i = 0; i < FW; i++) {
                double x = 16.0 * i + 8, y = 16.0 * j + 8, dmin = 1e9;

                if (rtest_ref_covered(sv, i, j) == (R.fb[j * FW + i] != SENTINEL)) {
                    continue;
                }
                diff++;
                for (k = 0; k < 3; k++) {
                    const struct shade_vertex *a = &v[k], *b = &v[(k + 1) % 3];
                    double ex = b->x - a->x, ey = b->y - a->y;

                    dmin = fmin(dmin, fabs(ex * (y - a->y) - ey * (x - a->x)) / hypot(ex, ey));
                }
                *far += dmin > 0.5;
            }
        }
    }
    return diff;
}

/* Triangles (a, b, c) and (b, a, d): edge ab shared in opposite orders, as a mesh does. */
static void
push_pair(struct scene *s, const double a[2], const double b[2], const double c[2],
          const double d[2], const double na[3], const double nb[3], const double nc[3],
          const double nd[3])
{
    const double p0[3][2] = {{a[0], a[1]}, {b[0], b[1]}, {c[0], c[1]}};
    const double n0[3][3] = {{na[0], na[1], na[2]}, {nb[0], nb[1], nb[2]}, {nc[0], nc[1], nc[2]}};
    const double p1[3][2] = {{b[0], b[1]}, {a[0], a[1]}, {d[0], d[1]}};
    const double n1[3][3] = {{nb[0], nb[1], nb[2]}, {na[0], na[1], na[2]}, {nd[0], nd[1], nd[2]}};

    scene_push(s, p0, n0);
    scene_push(s, p1, n1);
}

/* n(theta) = cos(theta) h + sin(theta) u + eps w: a great circle through h, eps off it. */
static void
arc_normal(const double h[3], const double u[3], const double w[3], double theta, double eps,
           double n[3])
{
    int k;

    for (k = 0; k < 3; k++) {
        n[k] = cos(theta) * h[k] + sin(theta) * u[k] + eps * w[k];
    }
    refmodel_unit(n);
}

/*
 * A random pair sharing edge AB (opposite vertex orders, as a mesh does) whose normal arc
 * N_A -> N_B passes through H (eps = 0: the peak exactly on the edge, H15) or eps rad beside it;
 * the third vertices' normals within 0.2 rad of H, on random sides.
 */
static void
random_pair(struct scene *s, double eps)
{
    const double *h = s->ref.h;
    double u[3] = {rng_uniform(&G, -1, 1), rng_uniform(&G, -1, 1), rng_uniform(&G, -1, 1)}, w[3];
    double na[3], nb[3], nc[3], nd[3], hu = 0;
    double ax, ay, ang, len, px, py, side_c, side_d, tc, td;
    int k;

    for (k = 0; k < 3; k++) {
        hu += h[k] * u[k];
    }
    for (k = 0; k < 3; k++) {
        u[k] -= hu * h[k];
    }
    refmodel_unit(u);
    cross(h, u, w);
    arc_normal(h, u, w, -rng_uniform(&G, 0.03, 0.2), eps, na);
    arc_normal(h, u, w, rng_uniform(&G, 0.03, 0.2), eps, nb);
    arc_normal(h, u, w, rng_uniform(&G, -0.2, 0.2), rng_uniform(&G, -0.2, 0.2), nc);
    arc_normal(h, u, w, rng_uniform(&G, -0.2, 0.2), rng_uniform(&G, -0.2, 0.2), nd);
    len = rng_uniform(&G, 15, 60);
    ang = rng_uniform(&G, 0, 2 * M_PI);
    ax = FW / 2 - len / 2 * cos(ang) + rng_uniform(&G, -10, 10);
    ay = FH / 2 - len / 2 * sin(ang) + rng_uniform(&G, -10, 10);
    side_c = rng_uniform(&G, 8, 35);
    side_d = rng_uniform(&G, 8, 35);
    tc = rng_uniform(&G, 0.1, 0.9);
    td = rng_uniform(&G, 0.1, 0.9);
    px = -sin(ang);
    py = cos(ang);
    {
        const double a[2] = {ax, ay}, b[2] = {ax + len * cos(ang), ay + len * sin(ang)};
        const double c[2] = {a[0] + tc * (b[0] - a[0]) + side_c * px,
                             a[1] + tc * (b[1] - a[1]) + side_c * py};
        const double d[2] = {a[0] + td * (b[0] - a[0]) - side_d * px,
                             a[1] + td * (b[1] - a[1]) - side_d * py};

        push_pair(s, a, b, c, d, na, nb, nc, nd);
    }
}

/* One line a pair, enough to replay it as a hard case: the light, then each vertex. */
static void
print_pair(const char *what, const struct scene *s, const double l[3], double value)
{
    int k;

    printf("# %s (%.2f): l {%.17g, %.17g, %.17g}", what, value, l[0], l[1], l[2]);
    for (k = 0; k < 3 * s->ntri; k++) {
        const struct shade_vertex *v = &s->v[k];

        printf(" {%d, %d, 0, {%d, %d, %d}}", v->x, v->y, v->n[0], v->n[1], v->n[2]);
    }
    printf("\n");
}

static const int test_rgb[3] = {230, 200, 160};

/* Seam error allowed above plain Gouraud's on the same triangles, n = 100 and 1000 (levels):
 * no claim of the method; the worst over TEST_SEED=0..31 (28.9, 47.1: one seed each, the rest
 * below 24) plus margin. The seam metric grows where one side of an edge gets its exact peak
 * pixel and the other keeps Gouraud's error. */
static const double seam_slack[] = {32, 52};

/*
 * Peak loss allowed on a triangle whose reference reaches 255 (diffuse + specular clamped over
 * a plateau): there the model is flat without being at the lobe's top, where highlight.c places
 * its fan centre, so the brightest covered centre keeps Gouraud's fall-off from the nearest
 * exactly lit point. No claim of the method; the worst over TEST_SEED=0..31 (3.0 levels at
 * n = 100, 2.0 at 1000; the mesh 2.8) plus 1 level. Below the clamp the claim is 1.0 (pairs).
 */
static const double plateau_bound = 4.0;

/* The mesh's peak loss below the clamp (test_mesh). */
static const double mesh_peak_bound = 4.9;

static void
test_pairs(void)
{
    static const double ns[] = {100, 1000};
    int ni;

    for (ni = 0; ni < 2; ni++) {
        double worst = -999, worst_plateau = -999, worst_g = -999, seam = 0, seam_g = 0;
        double seam_excess = -999;
        int pairs = 150, t, bad_cov = 0, far = 0, diff = 0, fails = 0, moved = 0;
        unsigned pieces = 0;

        for (t = 0; t < pairs; t++) {
            static struct scene s;
            struct result r, g;
            double l[3] = {rng_uniform(&G, -0.6, 0.6), rng_uniform(&G, -0.6, 0.6), -1};
            int f;

            refmodel_unit(l);
            scene_init(&s, test_rgb, 0.1, 0.5, 0.5, ns[ni], l);
            random_pair(&s, t % 3 == 0 ? 0 : rng_uniform(&G, -0.004, 0.004));
            if (measure(&s, SHADE_HIGHLIGHT, &r) != 0 || measure(&s, SHADE_GOURAUD, &g) != 0) {
                fails++;
                continue;
            }
            if (getenv("SHADE_DEBUG")) {
                printf("# n%g pair %d peak loss %.2f (gouraud %.2f) seam %.2f (%.2f) pieces %u "
                       "cov %d %d %d (gouraud %d %d %d)\n",
                       ns[ni], t, r.peak_loss, g.peak_loss, r.seam, g.seam, r.pieces, r.holes,
                       r.extra, r.overdraw, g.holes, g.extra, g.overdraw);
            }
            if (r.peak_loss > 1.0 || r.plateau_loss > plateau_bound) {
                print_pair("peak lost", &s, l, peak_any(&r));
            }
            worst = fmax(worst, r.peak_loss);
            worst_plateau = fmax(worst_plateau, r.plateau_loss);
            worst_g = fmax(worst_g, peak_any(&g));
            seam = fmax(seam, r.seam);
            seam_g = fmax(seam_g, g.seam);
            seam_excess = fmax(seam_excess, r.seam - g.seam);
            pieces += r.pieces;
            bad_cov += r.cracks != 0 || r.overdraw != 0;
            moved += r.holes + r.extra;
            diff += single_coverage(&s, &f);
            far += f;
            if (r.cracks != 0 || r.overdraw != 0 || f != 0) {
                print_pair("coverage", &s, l, f);
            }
        }
        /* bounds: the goal of issue 4 (<= 2 levels at n = 1000; the claim here is 1.0, the
         * output rounding 0.5 plus Q1.14 normals and 8-bit vertex colours); the control: plain
         * Gouraud loses far more on the same pairs */
        CHECK(fails == 0 && worst <= 1.0 && worst_plateau <= plateau_bound && worst_g > 5 * 1.0,
               "test_highlight_edge_peak_pairs_n%g peak loss %.2f <= 1.0 levels over %d pairs, "
               "on a plateau %.2f <= %.1f (gouraud %.2f; %u pieces)",
               ns[ni], worst, pairs, worst_plateau, plateau_bound, worst_g, pieces);
        CHECK(fails == 0 && bad_cov == 0 && far == 0,
               "test_highlight_edge_peak_pairs_n%g_coverage no crack, no pixel written twice "
               "(%d pairs off; %d px moved across the outline within 1/32 px); per triangle %d "
               "px changed hands, %d farther than 1/32 px from an edge",
               ns[ni], bad_cov, moved, diff, far);
        /* seam error (no claim of the method: Gouraud's own seams are 20-60 levels here): not
         * more than seam_slack[ni] above plain Gouraud's on the same pair, the worst seen plus
         * margin (the split-only highlight of 9f7258d: 13.9 and 36.7 levels) */
        CHECK(fails == 0 && seam_excess <= seam_slack[ni],
               "test_highlight_edge_peak_pairs_n%g_seam max %.2f (gouraud %.2f), worst excess "
               "over gouraud %.2f <= %.0f",
               ns[ni], seam, seam_g, seam_excess, seam_slack[ni]);
    }
}

/* A 6 x 4 grid of quads (48 triangles), normals of a bump field near H: a mesh full of edge
 * peaks. Every covered pixel written once, nothing else; the peak loss per triangle. */
static void
test_mesh(void)
{
    static struct scene s;
    struct result r, g;
    double l[3] = {-0.3, -0.5, -1}, grid_n[5][7][3], grid_p[5][7][2];
    int i, j, k;

    refmodel_unit(l);
    scene_init(&s, test_rgb, 0.1, 0.5, 0.5, 1000, l);
    for (j = 0; j < 5; j++) {
        for (i = 0; i < 7; i++) {
            double n[3];

            grid_p[j][i][0] = 6 + i * 24 + rng_uniform(&G, -5, 5);
            grid_p[j][i][1] = 6 + j * 27 + rng_uniform(&G, -5, 5);
            for (k = 0; k < 3; k++) {
                n[k] = s.ref.h[k] + rng_uniform(&G, -0.12, 0.12);
            }
            refmodel_unit(n);
            memcpy(grid_n[j][i], n, sizeof(n));
        }
    }
    for (j = 0; j < 4; j++) {
        for (i = 0; i < 6; i++) {
            const int q[4][2] = {{j, i}, {j, i + 1}, {j + 1, i + 1}, {j + 1, i}};
            const int tri[2][3] = {{0, 1, 2}, {0, 2, 3}};
            int t;

            for (t = 0; t < 2; t++) {
                double p[3][2], n[3][3];

                for (k = 0; k < 3; k++) {
                    const int *c = q[tri[t][k]];

                    memcpy(p[k], grid_p[c[0]][c[1]], sizeof(p[k]));
                    memcpy(n[k], grid_n[c[0]][c[1]], sizeof(n[k]));
                }
                scene_push(&s, p, n);
            }
        }
    }
    if (measure(&s, SHADE_HIGHLIGHT, &r) != 0 || measure(&s, SHADE_GOURAUD, &g) != 0) {
        CHECK(0, "test_highlight_mesh draws");
        return;
    }
    /* peak loss per triangle: issue 4's goal is 2 levels; triangles whose brightest vertex is
     * on the flank of the lobe keep plain Gouraud, which loses up to 3.9 levels on 4 of
     * TEST_SEED=0..31 (an open finding: the fan centre is placed only at the lobe's top), so
     * the bound is that plus 1 */
    CHECK(r.cracks == 0 && r.overdraw == 0 && r.peak_loss <= mesh_peak_bound &&
              r.plateau_loss <= plateau_bound && r.seam <= g.seam + 1.0,
           "test_highlight_mesh_48_tris n1000: %d cracks (%d holes, %d extra on the outline), "
           "%d written twice; peak loss %.2f <= %.1f, on a plateau %.2f <= %.1f (gouraud %.2f); "
           "seam %.2f <= gouraud %.2f + 1; %u pieces",
           r.cracks, r.holes, r.extra, r.overdraw, r.peak_loss, mesh_peak_bound, r.plateau_loss,
           plateau_bound,
           peak_any(&g), r.seam, g.seam, r.pieces);
}

/* The bench's light, half vector and tilt (host-tools/bench/scenes.c), for H14 and H15. */
static void
bench_init(struct scene *s, double n, double h[3])
{
    static const int rgb[3] = {200, 150, 90};
    double l[3] = {-1, -1, -2};

    refmodel_unit(l);
    scene_init(s, rgb, 0.1, 0.4, 0.5, n, l);
    memcpy(h, s->ref.h, 3 * sizeof(double));
}

static void
tilt(const double h[3], double a, double n[3])
{
    double axis[3] = {h[2], 0.0, -h[0]};
    int k;

    refmodel_unit(axis);
    for (k = 0; k < 3; k++) {
        n[k] = cos(a) * h[k] + sin(a) * axis[k];
    }
    refmodel_unit(n);
}

/* H15 (bench scene h15-edge-highlight: H = normalize(N_A + N_B) on the shared edge) and H14
 * (h14-vertex-highlight: N_A = H) at n = 100 and 1000: peak loss <= 1.0 level, coverage exact
 * (no pixel moves: the split points' slivers hold no centre), seam within the pairs' slack of
 * Gouraud's. */
static void
test_h14_h15(void)
{
    static const double ns[] = {100, 1000};
    int ni;

    for (ni = 0; ni < 2; ni++) {
        static struct scene s;
        struct result r, g;
        double h[3], na[3], nb[3], nc[3], nd[3];

        bench_init(&s, ns[ni], h);
        tilt(h, -0.3, na);
        tilt(h, 0.3, nb);
        memcpy(nc, h, sizeof(nc));
        nc[1] += 0.5;
        refmodel_unit(nc);
        memcpy(nd, h, sizeof(nd));
        nd[1] -= 0.5;
        refmodel_unit(nd);
        {
            const double a[2] = {10, 6}, b[2] = {50, 58}, c[2] = {56, 10}, d[2] = {6, 50};

            push_pair(&s, a, b, c, d, na, nb, nc, nd);
        }
        if (measure(&s, SHADE_HIGHLIGHT, &r) != 0 || measure(&s, SHADE_GOURAUD, &g) != 0) {
            r.peak_loss = 999;
        }
        CHECK(peak_any(&r) <= 1.0 && r.holes == 0 && r.extra == 0 && r.overdraw == 0 &&
                   r.seam <= g.seam + seam_slack[ni],
               "test_highlight_h15_n%g peak loss %.2f <= 1.0 (gouraud %.2f), %d holes %d extra "
               "%d twice, seam %.2f (gouraud %.2f), %u pieces",
               ns[ni], peak_any(&r), peak_any(&g), r.holes, r.extra, r.overdraw, r.seam, g.seam,
               r.pieces);

        bench_init(&s, ns[ni], h);
        memcpy(na, h, sizeof(na));
        tilt(h, 0.4, nb);
        tilt(h, -0.3, nc);
        nc[1] += 0.2;
        refmodel_unit(nc);
        {
            const double p[3][2] = {{8, 8}, {56, 12}, {16, 56}};
            const double n[3][3] = {{na[0], na[1], na[2]}, {nb[0], nb[1], nb[2]},
                                    {nc[0], nc[1], nc[2]}};

            scene_push(&s, p, n);
        }
        if (measure(&s, SHADE_HIGHLIGHT, &r) != 0) {
            r.peak_loss = 999;
        }
        CHECK(peak_any(&r) <= 1.0 && r.holes == 0 && r.extra == 0 && r.overdraw == 0,
               "test_highlight_h14_n%g peak loss %.2f <= 1.0, %d holes %d extra %d twice, %u "
               "pieces",
               ns[ni], peak_any(&r), r.holes, r.extra, r.overdraw, r.pieces);
    }
}

/*
 * Two pairs reduced from test_pairs at n = 1000 (TEST_SEED=3, and one of 0..31): the peak lies
 * in one triangle right at the shared edge, where the field falls off across the edge faster
 * than the 4 x 4 centres around the peak point sample; the brightest covered centre lies 2-3 px
 * along the edge (8 and 5 levels lost before firmware/shade/highlight.c searched from the edge).
 */
static void
test_reduced_pairs(void)
{
    static const double l[2][3] = {
        {0.38855845316087362, -0.40898728215855834, -0.82568258520437809},
        {0.48710883087158202, 0.23685248978089515, -0.84061042402025421}};
    static const int16_t v[2][6][5] = {
        {{934, 961, 3842, -4057, -15402}, {1696, 805, 1583, -1623, -16226},
         {1161, 1066, 3625, -6920, -14402}, {1696, 805, 1583, -1623, -16226},
         {934, 961, 3842, -4057, -15402}, {920, 466, 4214, -2649, -15610}},
        {{850, 1035, 6197, 3482, -14762}, {1617, 1045, 3702, 1699, -15870},
         {1515, 1298, 2502, 500, -16184}, {1617, 1045, 3702, 1699, -15870},
         {850, 1035, 6197, 3482, -14762}, {1078, 874, 3381, -1354, -15974}}};
    double loss[2];
    int p, k, q;

    for (p = 0; p < 2; p++) {
        static struct scene s;
        struct result r;

        scene_init(&s, test_rgb, 0.1, 0.5, 0.5, 1000, l[p]);
        for (k = 0; k < 6; k++) {
            s.v[k] = (struct shade_vertex){v[p][k][0], v[p][k][1], 0, {0}, {0}};
            for (q = 0; q < 3; q++) {
                s.v[k].n[q] = v[p][k][2 + q];
            }
        }
        s.ntri = 2;
        loss[p] = measure(&s, SHADE_HIGHLIGHT, &r) != 0 ? 999 : peak_any(&r);
    }
    CHECK(loss[0] <= 1.0 && loss[1] <= 1.0,
          "test_highlight_edge_peak_pair_keeps_its_peak (peak loss %.2f and %.2f <= 1.0)",
          loss[0], loss[1]);
}

int
main(void)
{
    if (rtest_open(&R, FW, FH, 1u << 16) != 0) {
        CHECK(0, "rtest_open");
        return check_done();
    }
    rng_init(&G, "test_highlight", 0x5ade0003u);
    test_pairs();
    test_mesh();
    test_h14_h15();
    test_reduced_pairs();
    return check_done();
}
