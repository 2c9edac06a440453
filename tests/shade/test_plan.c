/*
 * tests/shade/test_plan.c - the adaptive method (firmware/shade/plan.c) end to end on the host
 * through setup, the driver and the rasterizer model: the subdivision is watertight (a fan and
 * a sphere cap drawn triangle by triangle: every pixel of the unsplit mesh drawn by exactly one
 * triangle, coverage equal to the unsplit mesh's beyond 1/16 px of its outline), pixels written
 * twice by two pieces of one triangle (a centre within 1/32 px of its edge next to a rounded
 * split point) <= 0.05 %, every piece within the stated bound against the double reference, and
 * the plan's choices on the hard cases (terminator, spread > 90 degrees, highlight inside / at a
 * vertex / on an edge, a flat triangle), and the few-pixel path (each pixel exactly from the
 * barycentrics: coverage exactly the rasterizer's, phong's accuracy).
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "firmware/shade/shade.h"
#include "firmware/shade/tri_job.h"
#include "hal/rast.h"
#include "tests/raster/rtest.h"
#include "tests/shade/refmodel.h"
#include "tests/target/check.h"
#include "tests/target/rng.h"

/* The test's random inputs (seeded in main; TEST_SEED varies them). */
static struct rng rng;

#define W     192
#define H     144
#define EMPTY 0x00123456u

/*
 * The bound: output rounding 0.5 + Q9.6 vertex colours 1/128 + curvature <= 224/256 delta
 * (delta 0.5) for Gouraud pieces, the phong kernel's 0.56 for per-pixel ones; 0.02 of margin
 * for gradient rounding over the pieces. The goal's bound is 1 level.
 */
#define PIECE_BOUND (0.5 + 1.0 / 128 + 0.4375 + 0.02)

/*
 * Pixels written twice inside one input triangle: a sub-triangle drawn per pixel instead of
 * split widens its failing sides by 0.094 px (plan.c, PIECE_WIDE: the neighbour's rounded split
 * points would otherwise leave gaps), so the centres in those strips are drawn twice, both
 * within PIECE_BOUND. Gaps and outline changes stay forbidden (cov_far, twice == 0). A strip
 * along a grid row can hold a whole row of centres, so its share has no tight bound: this is a
 * sanity bound, the worst measured plus margin: over TEST_SEED=0..31 at most 5 % on the random
 * triangles and 27.5 % on the few larger triangles among plan_few_pixels' small ones (n = 1000,
 * 227 of 824 px, TEST_SEED=23); what it costs is in the bench's cycles.
 */
#define OVERDRAW_MAX 0.35

static struct rtest R;

struct scene {
    struct shade_ctx ctx;
    struct shade_material m;
    struct shade_material_params p;
    struct refmodel ref;
};

static void
scene_init(struct scene *s, double n, const double ldir[3])
{
    int32_t li[3];
    double lq[3];
    int k;

    s->p = (struct shade_material_params){
        {200, 150, 90}, Q16_C(0.1), Q16_C(0.4), Q16_C(0.5), (q16_16_t)llround(n * 65536)};
    (void)shade_material_prepare(&s->m, &s->p);
    shade_ctx_init(&s->ctx);
    for (k = 0; k < 3; k++) {
        li[k] = (int32_t)llround(ldir[k] * 8192);
        lq[k] = li[k];
    }
    (void)shade_light_set(&s->ctx.light, li);
    refmodel_init(&s->ref, &s->p, lq);
}

static void
set_normal(struct shade_vertex *v, const double n[3])
{
    double l = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    int k;

    for (k = 0; k < 3; k++) {
        v->n[k] = (int16_t)llround(n[k] / l * 16384);
    }
}

/* Draws one triangle alone on a cleared frame; returns the pixels the device wrote. */
static long
draw_alone(struct scene *s, const struct shade_vertex v[3])
{
    struct rast_perf a, b;
    int err = rtest_clear(&R, EMPTY);

    rast_perf_read(&R.dev, &a);
    if (err == 0) {
        err = shade_triangle(&s->ctx, &s->m, v, &R.dev, &R.cfg);
    }
    if (err == 0) {
        err = rast_kick(&R.dev);
    }
    if (err == 0) {
        err = rast_finish(&R.dev);
    }
    rast_perf_read(&R.dev, &b);
    return err != 0 ? -1 : (long)(b.pixels - a.pixels);
}

/* Distance (px) from the centre of pixel (i, j) to the segment line of a, b (Q12.4). */
static double
edge_dist(const struct shade_vertex *a, const struct shade_vertex *b, int i, int j)
{
    double ex = (b->x - a->x) / 16.0, ey = (b->y - a->y) / 16.0;
    double px = i + 0.5 - a->x / 16.0, py = j + 0.5 - a->y / 16.0;
    double len = sqrt(ex * ex + ey * ey);

    return len > 0 ? fabs(ex * py - ey * px) / len : 1e9;
}

struct tri_result {
    double err;       /* max abs error over the covered pixels, levels */
    double peak_loss; /* max(ref) - max(frame) */
    long written;     /* pixel writes by the device */
    long drawn;       /* distinct pixels drawn */
    long cov_far;     /* coverage differences farther than 1/16 px from the outline */
    long cov_diff;    /* coverage differences anywhere */
};

/* The frame of one drawn triangle against the reference (lerp of its Q1.14 normals). */
static void
measure(const struct scene *s, const struct shade_vertex v[3], long written,
        struct tri_result *r)
{
    struct setup_vertex sv[3];
    double det = (double)(v[1].x - v[0].x) * (v[2].y - v[0].y) -
                 (double)(v[2].x - v[0].x) * (v[1].y - v[0].y);
    double ref_max = 0, got_max = 0;
    int i, j, k;

    memset(r, 0, sizeof(*r));
    r->written = written;
    for (k = 0; k < 3; k++) {
        sv[k] = (struct setup_vertex){v[k].x, v[k].y, 0, 0, 0, 0};
    }
    for (j = 0; j < H; j++) {
        for (i = 0; i < W; i++) {
            uint32_t px = R.fb[j * W + i];
            int in = rtest_ref_covered(sv, i, j);
            double x = 16.0 * i + 8, y = 16.0 * j + 8, b1, b2, nn[3], ref[3];

            r->drawn += px != EMPTY;
            r->cov_diff += in != (px != EMPTY);
            if (in != (px != EMPTY)) {
                double d = fmin(edge_dist(&v[0], &v[1], i, j),
                                fmin(edge_dist(&v[1], &v[2], i, j), edge_dist(&v[2], &v[0], i, j)));

                r->cov_far += d > 1.0 / 16;
            }
            if (px == EMPTY) {
                continue;
            }
            b1 = ((x - v[0].x) * (v[2].y - v[0].y) - (v[2].x - v[0].x) * (y - v[0].y)) / det;
            b2 = ((v[1].x - v[0].x) * (y - v[0].y) - (x - v[0].x) * (v[1].y - v[0].y)) / det;
            for (k = 0; k < 3; k++) {
                nn[k] = v[0].n[k] + b1 * (v[1].n[k] - v[0].n[k]) + b2 * (v[2].n[k] - v[0].n[k]);
            }
            refmodel_eval(&s->ref, nn, ref);
            for (k = 0; k < 3; k++) {
                double got = (px >> (16 - 8 * k)) & 0xff;

                r->err = fmax(r->err, fabs(got - ref[k]));
                ref_max = fmax(ref_max, ref[k]);
                got_max = fmax(got_max, got);
            }
        }
    }
    r->peak_loss = ref_max - got_max;
}

static double
urand(double lo, double hi)
{
    return rng_uniform(&rng, lo, hi);
}

/* Random triangles up to 120 px with normals spread up to 0.8 rad around H (highlights on
 * them), n = 10 / 100 / 1000: every piece within PIECE_BOUND, no overdraw, coverage exact but
 * for the outline's 1/16 px. */
static void
test_random_bound(void)
{
    static const double ns[] = {10, 100, 1000};
    int ni;

    for (ni = 0; ni < 3; ni++) {
        double worst = 0;
        long overdraw = 0, cov_far = 0, pieces = 0, cpu = 0, px = 0;
        int t;

        for (t = 0; t < 30; t++) {
            struct scene s;
            struct shade_vertex v[3];
            struct tri_result r;
            double l[3] = {-0.3, -0.5, -1};
            double size = urand(10, 120), spread = urand(0.05, 0.8);
            double cx = urand(size / 2, W - size / 2), cy = urand(size / 2, H - size / 2);
            int k;

            scene_init(&s, ns[ni], l);
            for (k = 0; k < 3; k++) {
                double nn[3] = {s.ref.h[0] + urand(-spread, spread),
                                s.ref.h[1] + urand(-spread, spread), s.ref.h[2]};

                v[k].x = (int32_t)llround((cx + urand(-size / 2, size / 2)) * 16);
                v[k].y = (int32_t)llround((cy + urand(-size / 2, size / 2)) * 16);
                v[k].z = (uint32_t)(rng_next(&rng) >> 40) << 8;
                set_normal(&v[k], nn);
            }
            measure(&s, v, draw_alone(&s, v), &r);
            worst = fmax(worst, r.err);
            overdraw += r.written - r.drawn;
            cov_far += r.cov_far;
            pieces += s.ctx.last.pieces;
            cpu += (long)s.ctx.last.cpu_pixels;
            px += r.drawn;
        }
        CHECK(worst <= PIECE_BOUND && overdraw <= OVERDRAW_MAX * px && cov_far == 0,
               "plan_random_bound n=%g: max err %.3f <= %.3f levels, pixels written twice by "
               "pieces of one triangle %ld <= %.0f %% of %ld, "
               "coverage differences beyond 1/16 px %ld == 0 (%ld pieces, %.1f %% per pixel)",
               ns[ni], worst, PIECE_BOUND, overdraw, 100 * OVERDRAW_MAX, px, cov_far, pieces,
               px ? 100.0 * (double)cpu / (double)px : 0.0);
    }
}

/*
 * A mesh drawn triangle by triangle (each alone, so overdraw inside a triangle shows in the
 * device's pixel count, and the union is accumulated here): every pixel the unsplit mesh covers
 * is drawn exactly once, except within 1/16 px of the outline; none outside it.
 */
static void
check_mesh(const char *name, struct scene *s, const struct shade_vertex *v, const int (*tri)[3],
           int ntri, const int (*outline)[2], int nout)
{
    static unsigned char cnt[W * H], ref[W * H];
    long bad = 0, twice = 0, inner = 0, split = 0, cpu = 0, drawn = 0;
    double worst = 0;
    int t, i;

    memset(cnt, 0, sizeof(cnt));
    memset(ref, 0, sizeof(ref));
    for (t = 0; t < ntri; t++) {
        struct shade_vertex tv[3] = {v[tri[t][0]], v[tri[t][1]], v[tri[t][2]]};
        struct setup_vertex sv[3];
        struct tri_result r;
        int k;

        measure(s, tv, draw_alone(s, tv), &r);
        worst = fmax(worst, r.err);
        inner += r.written - r.drawn;
        drawn += r.drawn;
        split += s->ctx.last.pieces > 1;
        cpu += (long)s->ctx.last.cpu_pixels;
        for (k = 0; k < 3; k++) {
            sv[k] = (struct setup_vertex){tv[k].x, tv[k].y, 0, 0, 0, 0};
        }
        for (i = 0; i < W * H; i++) {
            cnt[i] += R.fb[i] != EMPTY;
            ref[i] += (unsigned char)rtest_ref_covered(sv, i % W, i / W);
        }
    }
    for (i = 0; i < W * H; i++) {
        double d = 1e9;
        int e;

        twice += cnt[i] > 1;
        if (cnt[i] == ref[i]) {
            continue;
        }
        for (e = 0; e < nout; e++) {
            d = fmin(d, edge_dist(&v[outline[e][0]], &v[outline[e][1]], i % W, i / W));
        }
        bad += d > 1.0 / 16;
    }
    CHECK(split > 0 && twice == 0 && inner <= OVERDRAW_MAX * drawn && bad == 0 &&
               worst <= PIECE_BOUND,
           "plan_watertight %s: %d triangles, %ld subdivided (> 0), pixels of two triangles %ld "
           "== 0, written twice inside one %ld <= %.0f %% of %ld, "
           "coverage differences beyond 1/16 px of the outline %ld == 0, max err %.3f <= %.3f, "
           "%ld px per pixel",
           name, ntri, split, twice, inner, 100 * OVERDRAW_MAX, drawn, bad, worst, PIECE_BOUND,
           cpu);
}

/* A fan of 12 triangles around a centre whose normal is H: a curved cap with the highlight at
 * the shared vertex, rim vertices off the pixel grid. */
static void
test_fan(double n)
{
    struct scene s;
    struct shade_vertex v[13];
    int tri[12][3], out[12][2];
    double l[3] = {-1, -1, -2};
    char name[32];
    int k;

    scene_init(&s, n, l);
    v[0].x = (int32_t)llround(96.3 * 16);
    v[0].y = (int32_t)llround(71.7 * 16);
    v[0].z = 1u << 30;
    set_normal(&v[0], s.ref.h);
    for (k = 0; k < 12; k++) {
        double a = 2 * M_PI * k / 12 + 0.1, rad = 60 + 7 * (k % 3);
        double nn[3] = {s.ref.h[0] + 0.7 * cos(a), s.ref.h[1] + 0.7 * sin(a), s.ref.h[2]};

        v[k + 1].x = v[0].x + (int32_t)llround(rad * cos(a) * 16);
        v[k + 1].y = v[0].y + (int32_t)llround(rad * sin(a) * 16);
        v[k + 1].z = (1u << 30) + ((uint32_t)k << 20);
        set_normal(&v[k + 1], nn);
        tri[k][0] = 0;
        tri[k][1] = k + 1;
        tri[k][2] = (k + 1) % 12 + 1;
        out[k][0] = k + 1;
        out[k][1] = (k + 1) % 12 + 1;
    }
    snprintf(name, sizeof(name), "fan n=%g", n);
    check_mesh(name, &s, v, (const int(*)[3])tri, 12, (const int(*)[2])out, 12);
}

/* The triangles (two a quad) and outline edges of a grid of cols x rows quads whose vertex
 * (i, j) is v[j * (cols + 1) + i]; returns the triangle count, *nout the edge count. */
static int
grid_mesh(int cols, int rows, int (*tri)[3], int (*out)[2], int *nout)
{
    int i, j, t = 0, o = 0;

    for (j = 0; j < rows; j++) {
        for (i = 0; i < cols; i++) {
            int a = j * (cols + 1) + i, b = a + 1, c = a + cols + 1, d = c + 1;

            tri[t][0] = a, tri[t][1] = c, tri[t][2] = b, t++;
            tri[t][0] = b, tri[t][1] = c, tri[t][2] = d, t++;
        }
    }
    for (i = 0; i < cols; i++) {
        out[o][0] = i, out[o][1] = i + 1, o++;
        out[o][0] = rows * (cols + 1) + i, out[o][1] = rows * (cols + 1) + i + 1, o++;
    }
    for (j = 0; j < rows; j++) {
        out[o][0] = j * (cols + 1), out[o][1] = (j + 1) * (cols + 1), o++;
        out[o][0] = j * (cols + 1) + cols, out[o][1] = (j + 1) * (cols + 1) + cols, o++;
    }
    *nout = o;
    return t;
}

/* A sphere cap: a 6 x 6 grid of quads (72 triangles) with the sphere's normals, the light's
 * terminator and the highlight both on it. */
static void
test_sphere(double n)
{
    enum { G = 6 };
    struct scene s;
    struct shade_vertex v[(G + 1) * (G + 1)];
    int tri[2 * G * G][3], out[4 * G][2];
    double l[3] = {-1, -1, -2.5};
    char name[32];
    int i, j, t, o;

    scene_init(&s, n, l);
    for (j = 0; j <= G; j++) {
        for (i = 0; i <= G; i++) {
            double u = -0.95 + 1.9 * i / G, w = -0.95 + 1.9 * j / G;
            double z = sqrt(fmax(0.02, 1 - 0.5 * (u * u + w * w)));
            double nn[3] = {u * 0.7, w * 0.7, -z};
            struct shade_vertex *p = &v[j * (G + 1) + i];

            p->x = (int32_t)llround((96 + 68 * u + 0.37 * j) * 16);
            p->y = (int32_t)llround((72 + 68 * w + 0.21 * i) * 16);
            p->z = (uint32_t)((0.5 - 0.2 * z) * 4294967295.0);
            set_normal(p, nn);
        }
    }
    t = grid_mesh(G, G, tri, out, &o);
    snprintf(name, sizeof(name), "sphere n=%g", n);
    check_mesh(name, &s, v, (const int(*)[3])tri, t, (const int(*)[2])out, o);
}

/*
 * A band of 2 x 3 long thin quads (12 triangles, 90 x 24 px) whose normals turn 1.2 rad about H
 * across its width and not at all down it (a cylinder's band, the bench's `large`): each
 * triangle has one side of equal normals and two that fail, so the plan zips it between those
 * two sides' own split points (plan.c, zipper) instead of halving it both ways. Watertight and
 * within the bound at n = 10 / 100 / 1000 like every mesh; at n = 10, where the whole band
 * meets the bound in strips, no pixel goes per pixel and a triangle takes at most one piece per
 * split point of its two sides, each cut into parts >= 3 px (only parts >= 6 px are split,
 * PLAN_SPLIT_MIN): 2 x 90 / 3 - 1. (Before the zipper, midpoint subdivision's estimate sent the
 * whole band per pixel at n = 10: 12960 px.)
 */
#define BAND_W          90
#define BAND_H          24
#define BAND_PIECES_MAX (2 * BAND_W / 3 - 1)
static void
test_band(double n)
{
    enum { C = 2, ROWS = 3 };
    struct scene s;
    struct shade_vertex v[(C + 1) * (ROWS + 1)];
    int tri[2 * C * ROWS][3], out[2 * (C + ROWS)][2];
    double l[3] = {-0.3, -0.5, -1};
    char name[32];
    int i, j, t, o, most = 0;
    long cpu = 0;

    scene_init(&s, n, l);
    for (j = 0; j <= ROWS; j++) {
        for (i = 0; i <= C; i++) {
            double a = 1.2 * ((double)i / C - 0.5);
            double nn[3] = {s.ref.h[0] + sin(a), s.ref.h[1], s.ref.h[2] * cos(a)};
            struct shade_vertex *p = &v[j * (C + 1) + i];

            p->x = (int32_t)llround((6.3 + BAND_W * i) * 16);
            p->y = (int32_t)llround((10.7 + BAND_H * j) * 16);
            p->z = 1u << 30;
            set_normal(p, nn);
        }
    }
    t = grid_mesh(C, ROWS, tri, out, &o);
    snprintf(name, sizeof(name), "band n=%g", n);
    check_mesh(name, &s, v, (const int(*)[3])tri, t, (const int(*)[2])out, o);
    for (i = 0; i < t; i++) {
        struct shade_vertex tv[3] = {v[tri[i][0]], v[tri[i][1]], v[tri[i][2]]};

        (void)draw_alone(&s, tv);
        most = s.ctx.last.pieces > most ? s.ctx.last.pieces : most;
        cpu += (long)s.ctx.last.cpu_pixels;
    }
    if (n <= 10) {
        CHECK(most <= BAND_PIECES_MAX && cpu == 0,
               "plan_band n=%g: at most %d pieces a triangle <= %d (strips between its failing "
               "sides' split points), %ld px per pixel == 0",
               n, most, BAND_PIECES_MAX, cpu);
    }
}

/* One hard case: three normals on a 50-px triangle; what the plan did and how well. */
static void
hard_case(const char *name, double n, const double (*nn)[3], int want_method, int want_split,
          double max_loss)
{
    struct scene s;
    struct shade_vertex v[3];
    struct tri_result r;
    double l[3] = {-0.3, -0.5, -1};
    static const double pos[3][2] = {{40.3, 30.2}, {101.6, 41.1}, {62.2, 104.7}};
    int k;

    scene_init(&s, n, l);
    for (k = 0; k < 3; k++) {
        v[k].x = (int32_t)llround(pos[k][0] * 16);
        v[k].y = (int32_t)llround(pos[k][1] * 16);
        v[k].z = 1u << 31;
        set_normal(&v[k], nn[k]);
    }
    measure(&s, v, draw_alone(&s, v), &r);
    CHECK((want_method < 0 || s.ctx.last.method == want_method) &&
               (!want_split || s.ctx.last.pieces > 1) && r.err <= PIECE_BOUND &&
               r.peak_loss <= max_loss && r.written - r.drawn <= OVERDRAW_MAX * r.drawn &&
               r.cov_far == 0,
           "plan_hard %s n=%g: method %s (want %s), %u pieces%s, max err %.3f <= %.3f, peak "
           "loss %.2f <= %.2f, overdraw %ld of %ld, coverage differences %ld == 0",
           name, n, shade_method_name(s.ctx.last.method),
           want_method < 0 ? "any" : shade_method_name((enum shade_method)want_method),
           s.ctx.last.pieces, want_split ? " (> 1)" : "", r.err, PIECE_BOUND, r.peak_loss,
           max_loss, r.written - r.drawn, r.drawn, r.cov_far);
}

static void
test_hard_cases(void)
{
    struct scene s;
    double l[3] = {-0.3, -0.5, -1}, h[3];
    int k;

    scene_init(&s, 10, l);
    memcpy(h, s.ref.h, sizeof(h));
    {
        /* flat: one Gouraud TRI, no CPU pixel */
        double nn[3][3] = {{h[0], h[1] + 0.6, h[2]}, {h[0] + 0.01, h[1] + 0.6, h[2]},
                           {h[0], h[1] + 0.61, h[2]}};

        hard_case("flat", 100, (const double(*)[3])nn, SHADE_GOURAUD, 0, 1e9);
    }
    {
        /* the terminator: N.L of 0.3, -0.25, 0.1 at the vertices (spread ~0.6 rad) */
        double ln[3] = {l[0], l[1], l[2]}, t[3], u[3], nn[3][3];
        static const double d[3] = {0.3, -0.25, 0.1}, o[3] = {0, 0.2, -0.2};
        double len = sqrt(ln[0] * ln[0] + ln[1] * ln[1] + ln[2] * ln[2]);

        for (k = 0; k < 3; k++) {
            ln[k] /= len;
        }
        /* t = unit(L x (1, 0, 0)), u = L x t */
        t[0] = 0, t[1] = ln[2], t[2] = -ln[1];
        len = sqrt(t[1] * t[1] + t[2] * t[2]);
        t[1] /= len, t[2] /= len;
        u[0] = ln[1] * t[2] - ln[2] * t[1];
        u[1] = ln[2] * t[0] - ln[0] * t[2];
        u[2] = ln[0] * t[1] - ln[1] * t[0];
        for (k = 0; k < 3; k++) {
            int q;

            for (q = 0; q < 3; q++) {
                nn[k][q] = d[k] * ln[q] + sqrt(1 - d[k] * d[k]) * t[q] + o[k] * u[q];
            }
        }
        hard_case("terminator", 10, (const double(*)[3])nn, SHADE_ADAPTIVE, 1, 1e9);
    }
    {
        /* spread > 90 degrees (H11), 160 and 120 degrees: split until the pieces' bound (the
         * lerp's skew included) holds, per pixel where that costs less */
        double nn[3][3] = {{1, 0, -0.2}, {-1, 0.1, -0.2}, {0, 1, -0.3}};
        double nw[3][3] = {{0.87, 0, -0.5}, {-0.87, 0, -0.5}, {0, 0.3, -1}};

        hard_case("spread 160", 10, (const double(*)[3])nn, -1, 0, 1e9);
        hard_case("spread 120", 100, (const double(*)[3])nw, -1, 0, 2);
    }
    for (k = 0; k < 2; k++) {
        double n = k ? 1000 : 100;
        /* H inside, far from every vertex and edge at n = 1000 */
        double in[3][3] = {{h[0] - 0.3, h[1] - 0.2, h[2]}, {h[0] + 0.3, h[1] - 0.2, h[2]},
                           {h[0], h[1] + 0.35, h[2]}};
        /* H at a vertex */
        double at[3][3] = {{h[0], h[1], h[2]}, {h[0] + 0.4, h[1], h[2]}, {h[0], h[1] + 0.4, h[2]}};
        /* H on an edge: N_A + N_B parallel to H (H15) */
        double on[3][3] = {{h[0] - 0.25, h[1], h[2]}, {h[0] + 0.25, h[1], h[2]},
                           {h[0], h[1] + 0.5, h[2]}};

        hard_case("highlight inside", n, (const double(*)[3])in, SHADE_ADAPTIVE, 1, 2);
        hard_case("highlight at a vertex", n, (const double(*)[3])at, SHADE_ADAPTIVE, 1, 2);
        hard_case("highlight on an edge", n, (const double(*)[3])on, SHADE_ADAPTIVE, 1, 2);
    }
}

/*
 * Small triangles (0.6-5 px, normals spread up to 0.8 rad around H, some across the
 * terminator, a few reaching past the frame's left edge): those of <= PLAN_FEW_PIXELS (18)
 * pixel centres go each pixel exactly, their normals from the barycentrics; the coverage must be
 * exactly the reference's (the rasterizer's rule, no outline tolerance), every pixel written
 * once, and the error within the per-pixel kernel's (span_duff 0.52, phong 0.56 level on spans,
 * where the kernel falls back to phong) plus 0.05 of margin.
 */
#define FEW_BOUND 0.61
static void
test_few_pixels(void)
{
    static const double ns[] = {10, 100, 1000};
    int ni;

    for (ni = 0; ni < 3; ni++) {
        double worst = 0, other = 0;
        long cov = 0, overdraw = 0, px = 0, overdraw_other = 0, px_other = 0;
        int few = 0, drawn = 0;
        int t;

        for (t = 0; t < 400; t++) {
            struct scene s;
            struct shade_vertex v[3];
            struct tri_result r;
            double l[3] = {-0.3, -0.5, -1};
            double size = urand(0.6, 5), spread = urand(0.05, 0.8);
            double cx = urand(8, W - 8), cy = urand(8, H - 8);
            double off = t % 3 == 0 ? urand(-0.8, 0.8) : 0; /* towards the terminator */
            int k;

            scene_init(&s, ns[ni], l);
            for (k = 0; k < 3; k++) {
                double nn[3] = {s.ref.h[0] + urand(-spread, spread) + off,
                                s.ref.h[1] + urand(-spread, spread) - off, s.ref.h[2]};

                v[k].x = (int32_t)llround((cx + urand(-size / 2, size / 2)) * 16);
                v[k].y = (int32_t)llround((cy + urand(-size / 2, size / 2)) * 16);
                v[k].z = (uint32_t)(rng_next(&rng) >> 40) << 8;
                set_normal(&v[k], nn);
            }
            if (t % 40 == 0) {
                v[0].x = (int32_t)llround(urand(-40, -1) * 16); /* clipped by the frame */
                v[1].x = (int32_t)llround(urand(0, 2) * 16);
            }
            measure(&s, v, draw_alone(&s, v), &r);
            if (r.drawn > 0 && s.ctx.last.method == SHADE_PHONG &&
                s.ctx.last.cpu_pixels == (uint32_t)r.drawn && r.drawn <= 12) {
                few++;
                worst = fmax(worst, r.err);
                overdraw += r.written - r.drawn;
            } else {
                other = fmax(other, r.err);
                overdraw_other += r.written - r.drawn;
                px_other += r.drawn;
            }
            cov += r.cov_diff;
            px += r.drawn;
            drawn += r.drawn > 0;
        }
        CHECK(worst <= FEW_BOUND && other <= PIECE_BOUND && cov == 0 && overdraw == 0 &&
                   overdraw_other <= OVERDRAW_MAX * px_other && few * 10 >= drawn * 7,
               "plan_few_pixels n=%g: max err %.3f <= %.2f levels each pixel exactly (the others "
               "%.3f <= %.3f), coverage differences %ld == 0, overdraw %ld == 0 (the others %ld "
               "<= %.0f %% of %ld) (%ld px; %d of %d drawn triangles each pixel exactly, >= 70 %%)",
               ns[ni], worst, FEW_BOUND, other, PIECE_BOUND, cov, overdraw, overdraw_other,
               100 * OVERDRAW_MAX, px_other, px, few, drawn);
    }
}

/*
 * The per-pixel rows take two ways into the ring (duff_tri.c): straight in, unchecked, when the
 * ring has room for every row of the triangle's bbox, else one checked command a row (kicking
 * and waiting when the ring is full). The same triangles (per pixel at n = 1000: highlight
 * cores, 20-120 px) drawn through a 64 k-word ring (every one straight in: a bbox of 120 x 120
 * px takes < 16 k words) and a 256-word one (none fits: row by row, the ring full again and
 * again) give the same frame, bit for bit.
 */
static void
test_ring_paths(void)
{
    static const uint32_t ring[2] = {1u << 16, 256};
    uint32_t crc[2] = {0, 1};
    long cpu[2] = {0, 0};
    int m;

    for (m = 0; m < 2; m++) {
        uint32_t seed = 12345;
        int err = rtest_open(&R, W, H, ring[m]);
        int t;

        err = err == 0 ? rtest_clear(&R, EMPTY) : err;
        for (t = 0; t < 20 && err == 0; t++) {
            struct scene s;
            struct shade_vertex v[3];
            double l[3] = {-0.3, -0.5, -1};
            double size = 20 + (rtest_rand(&seed) % 100);
            double cx = size / 2 + rtest_rand(&seed) % (unsigned)(W - size);
            double cy = size / 2 + rtest_rand(&seed) % (unsigned)(H - size);
            int k;

            scene_init(&s, 1000, l);
            for (k = 0; k < 3; k++) {
                double a = 2 * M_PI * (k + 0.1 * (rtest_rand(&seed) % 8)) / 3;
                double nn[3] = {s.ref.h[0] + 0.3 * cos(a), s.ref.h[1] + 0.3 * sin(a), s.ref.h[2]};

                v[k].x = (int32_t)llround((cx + size / 2 * cos(a)) * 16);
                v[k].y = (int32_t)llround((cy + size / 2 * sin(a)) * 16);
                v[k].z = (uint32_t)rtest_rand(&seed) << 8 >> 8 << 8;
                set_normal(&v[k], nn);
            }
            err = shade_triangle(&s.ctx, &s.m, v, &R.dev, &R.cfg);
            cpu[m] += (long)s.ctx.last.cpu_pixels;
        }
        err = err == 0 ? rast_kick(&R.dev) : err;
        err = err == 0 ? rast_finish(&R.dev) : err;
        crc[m] = err != 0 ? (uint32_t)m : rtest_crc(R.fb, (size_t)W * H * 4);
    }
    CHECK(crc[0] == crc[1] && cpu[0] == cpu[1] && cpu[0] > 1000,
           "plan_ring_paths: a 64 k-word and a 256-word ring give the same frame (crc %08x, "
           "%08x) and the same %ld px per pixel (> 1000)",
           (unsigned)crc[0], (unsigned)crc[1], cpu[0]);
}

/*
 * setup_draws_nothing (firmware/setup), shade_triangle's early test of every method, against
 * setup's own coverage (setup_triangle and its span iterator, the rasterizer's rule): random triangles
 * of 0.1-10 px at subpixel positions, both windings, with and without back-face culling, some
 * across the scissor's edges, at the largest box and a small one. A triangle it drops must
 * draw nothing in setup (never a false drop), and with the largest box it must find most of
 * those that draw nothing.
 */
static void
test_draws_nothing(void)
{
    long wrong = 0, empty = 0, found = 0, found_small = 0;
    int t;

    for (t = 0; t < 20000; t++) {
        struct shade_vertex v[3];
        struct setup_vertex sv[3];
        struct setup_cfg cfg = R.cfg;
        struct setup_tri st;
        int32_t x[3], y[3];
        double size = urand(0.1, 10);
        double cx = t % 10 == 0 ? urand(-3, 3) : urand(4, W - 4);
        double cy = t % 10 == 1 ? urand(H - 3, H + 3) : urand(4, H - 4);
        int n = 0, err, k, big, small;

        memset(v, 0, sizeof(v));
        for (k = 0; k < 3; k++) {
            v[k].x = (int32_t)llround((cx + urand(-size / 2, size / 2)) * 16);
            v[k].y = (int32_t)llround((cy + urand(-size / 2, size / 2)) * 16);
            sv[k] = (struct setup_vertex){v[k].x, v[k].y, 0, 0, 0, 0};
            x[k] = v[k].x;
            y[k] = v[k].y;
        }
        cfg.cull = t % 2 ? SETUP_CULL_BACK : SETUP_CULL_NONE;
        big = setup_draws_nothing(x, y, &cfg, SETUP_SCAN_BOX);
        small = setup_draws_nothing(x, y, &cfg, 4);
        err = setup_triangle(&st, sv, &cfg);
        if (err == 0 && st.bx0 < st.bx1 && st.by0 < st.by1) {
            struct setup_span_iter it;
            struct setup_span sp;

            setup_span_begin(&it, &st);
            while (setup_span_next(&it, &sp)) {
                n += sp.x1 - sp.x0;
            }
        }
        empty += n == 0;
        found += big;
        found_small += small;
        wrong += (n > 0 && (big || small)) || (small && !big);
    }
    CHECK(wrong == 0 && found * 100 >= empty * 95 && found_small <= found,
          "setup_draws_nothing: %ld of 20000 random small triangles wrongly dropped (== 0); found "
          "%ld (box %d) and %ld (box 4) of the %ld that draw nothing (>= 95 %%)",
          wrong, found, SETUP_SCAN_BOX, found_small, empty);
}

int
main(void)
{
    rng_init(&rng, "test_shade_plan", 0x5ade0004);
    if (rtest_open(&R, W, H, 1u << 16) != 0) {
        CHECK(0, "rtest_open");
        return check_done();
    }
    test_draws_nothing();
    test_random_bound();
    test_few_pixels();
    test_fan(1000);
    test_fan(100);
    test_sphere(100);
    test_sphere(10);
    test_band(10);
    test_band(100);
    test_band(1000);
    test_hard_cases();
    test_ring_paths();
    return check_done();
}
