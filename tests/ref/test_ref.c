/*
 * tests/ref/test_ref.c - host tests of the reference renderer (host-tools/ref/ref.h).
 *
 * Coverage is checked against an independent brute force: instead of the top-left rule table,
 * a pixel centre p is covered when p + (e, e^2) (e an infinitesimal) is strictly inside the
 * triangle, evaluated exactly in 128-bit integers over the WHOLE framebuffer. The two
 * formulations agree exactly on the top-left rule (docs/METHODS.md §0), so a disagreement is a bug
 * in one of them. Shading is checked against closed forms computed here, not by the library.
 */
#include <errno.h>
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "host-tools/ref/ref.h"
#include "tests/target/check.h"
#include "tests/target/rng.h"

/* ---- helpers ---- */

/* Random triangles and meshes: fixed seeds, so every run draws the same ones. */
static struct rng rng;

/* Brute-force coverage by the perturbation formulation (see the file comment). With Q12.4
 * coordinates |d| < 2^18, shifting by (2^-20, 2^-40) changes E by less than 1 and breaks
 * every tie the way the top-left rule does. Scaled by 2^40 to stay in integers. */
static int
brute_covers(const int32_t x[3], const int32_t y[3], int i, int j)
{
    __int128 sx = (__int128)(16 * i + 8), sy = (__int128)(16 * j + 8);
    __int128 area = (__int128)(x[1] - x[0]) * (y[2] - y[0]) - (__int128)(y[1] - y[0]) * (x[2] - x[0]);
    int k, sign;

    if (area == 0) {
        return 0;
    }
    sign = area > 0 ? 1 : -1;
    for (k = 0; k < 3; k++) {
        int p = k, q = (k + 1) % 3;
        __int128 dx = x[q] - x[p], dy = y[q] - y[p];
        __int128 e = dx * (sy - y[p]) - dy * (sx - x[p]);
        /* E at (sx + 2^-20, sy + 2^-40), times 2^40. */
        __int128 es = e * ((__int128)1 << 40) - dy * ((__int128)1 << 20) + dx;

        if (!(sign * es > 0)) {
            return 0;
        }
    }
    return 1;
}

static const struct ref_material mat_default = {0.1, 0.5, 0.25, 2.0, {200, 100, 50}};

static void
scene_init(struct ref_scene *sc, int w, int h, const struct ref_tri *tris, size_t n,
           const struct ref_material *mats, size_t n_mat)
{
    memset(sc, 0, sizeof(*sc));
    sc->width = w;
    sc->height = h;
    sc->light[0] = 0.0;
    sc->light[1] = 0.0;
    sc->light[2] = -1.0;
    sc->tris = tris;
    sc->n_tris = n;
    sc->materials = mats;
    sc->n_materials = n_mat;
}

/* An unlit triangle in pixel coordinates (converted to Q12.4 exactly: multiples of 1/16). */
static void
tri_px(struct ref_tri *t, double x0, double y0, double x1, double y1, double x2, double y2)
{
    const double xy[6] = {x0, y0, x1, y1, x2, y2};
    int k;

    memset(t, 0, sizeof(*t));
    for (k = 0; k < 3; k++) {
        t->v[k].x = (int32_t)lround(xy[2 * k] * 16.0);
        t->v[k].y = (int32_t)lround(xy[2 * k + 1] * 16.0);
        t->v[k].rgb[0] = t->v[k].rgb[1] = t->v[k].rgb[2] = 255;
    }
}

static void
tri_xy(const struct ref_tri *t, int32_t x[3], int32_t y[3])
{
    int k;

    for (k = 0; k < 3; k++) {
        x[k] = t->v[k].x;
        y[k] = t->v[k].y;
    }
}

static size_t
count_mask(const struct ref_image *img)
{
    size_t n = 0, k;

    for (k = 0; k < (size_t)img->width * (size_t)img->height; k++) {
        n += img->mask[k];
    }
    return n;
}

/* Render one triangle and compare its coverage with the brute force on every pixel: 1 when the
 * render succeeds, ref_tri_coverage equals the rendered count and every pixel of the render and
 * of ref_covers agrees with the brute force; else 0, after printing the first disagreement. */
static int
coverage_agrees(const struct ref_tri *t, int w, int h)
{
    struct ref_scene sc;
    struct ref_image img;
    int32_t x[3], y[3];
    int i, j, ok = 1;

    scene_init(&sc, w, h, t, 1, NULL, 0);
    if (ref_render(&sc, &img) != 0) {
        printf("  ref_render failed\n");
        return 0;
    }
    if (ref_tri_coverage(t, w, h) != count_mask(&img)) {
        printf("  ref_tri_coverage %zu, rendered %zu\n", ref_tri_coverage(t, w, h),
               count_mask(&img));
        ok = 0;
    }
    tri_xy(t, x, y);
    for (j = 0; j < h && ok; j++) {
        for (i = 0; i < w && ok; i++) {
            int want = brute_covers(x, y, i, j);

            if (img.mask[(size_t)j * (size_t)w + (size_t)i] != want ||
                ref_covers(x, y, i, j) != want) {
                printf("  pixel (%d, %d): brute %d, render %d, ref_covers %d; tri (%d,%d) (%d,%d) "
                       "(%d,%d)\n",
                       i, j, want, img.mask[(size_t)j * (size_t)w + (size_t)i],
                       ref_covers(x, y, i, j), x[0], y[0], x[1], y[1], x[2], y[2]);
                ok = 0;
            }
        }
    }
    ref_image_free(&img);
    return ok;
}

/* ---- coverage ---- */

/* docs/METHODS.md H4: the diagonal through 8 pixel centres belongs to exactly one triangle. */
static void
test_coverage_h4_shared_diagonal(void)
{
    struct ref_tri t[2];
    struct ref_scene sc;
    struct ref_image img;
    int32_t x[3], y[3];
    int n0 = 0, n1 = 0, overlap = 0, i, j, k;

    tri_px(&t[0], 0, 0, 8, 8, 8, 0);
    tri_px(&t[1], 0, 0, 0, 8, 8, 8);
    scene_init(&sc, 16, 16, t, 2, NULL, 0);
    if (!CHECK(ref_render(&sc, &img) == 0,
               "coverage_h4_shared_diagonal: ref_render(&sc, &img) == 0")) {
        return;
    }
    for (k = 0; k < 16 * 16; k++) {
        n0 += img.tri_id[k] == 0;
        n1 += img.tri_id[k] == 1;
    }
    for (j = 0; j < 16; j++) {
        for (i = 0; i < 16; i++) {
            int hits = 0;

            for (k = 0; k < 2; k++) {
                tri_xy(&t[k], x, y);
                hits += ref_covers(x, y, i, j);
            }
            overlap += hits > 1;
        }
    }
    CHECK(n0 == 36, "coverage_h4_shared_diagonal: n0 == 36");
    CHECK(n1 == 28, "coverage_h4_shared_diagonal: n1 == 28");
    CHECK(count_mask(&img) == 64, "coverage_h4_shared_diagonal: count_mask(&img) == 64");
    CHECK(overlap == 0, "coverage_h4_shared_diagonal: overlap == 0");
    ref_image_free(&img);
}

/* Random triangles, with half of the coordinates snapped to pixel centres or pixel corners so
 * that centres on edges and vertices occur often; both windings. */
static void
test_coverage_random_vs_brute_force(void)
{
    struct ref_tri t;
    int n, bad = 0;

    rng_init(&rng, "coverage_random_vs_brute_force", 0x12345678u);
    for (n = 0; n < 400; n++) {
        int k;

        memset(&t, 0, sizeof(t));
        for (k = 0; k < 3; k++) {
            int32_t x = (int32_t)rng_below(&rng, 40 * 16) - 4 * 16;
            int32_t y = (int32_t)rng_below(&rng, 36 * 16) - 4 * 16;

            if (rng_next(&rng) & 1) {
                x &= ~7; /* multiples of 1/2 px: centres and corners */
                y &= ~7;
            }
            t.v[k].x = x;
            t.v[k].y = y;
        }
        bad += !coverage_agrees(&t, 32, 28);
    }
    CHECK(bad == 0, "400 random triangles: render, ref_tri_coverage and ref_covers agree with the "
                    "brute force on every pixel (%d disagree)", bad);
}

/* A rectangle cut into a grid of jittered quads, each split into two triangles along a random
 * diagonal: every pixel centre inside is owned by exactly one triangle, none is lost. */
static void
test_coverage_mesh_no_holes_no_doubles(void)
{
    enum { GX = 6, GY = 5, CELL = 10 * 16 };
    int32_t vx[GY + 1][GX + 1], vy[GY + 1][GX + 1];
    struct ref_tri tris[GX * GY * 2];
    int32_t x[3], y[3];
    size_t nt = 0;
    int i, j, k, bad = 0;

    rng_init(&rng, "coverage_mesh_no_holes_no_doubles", 0xdeadbeefu);
    for (j = 0; j <= GY; j++) {
        for (i = 0; i <= GX; i++) {
            int inner = i > 0 && i < GX && j > 0 && j < GY;
            int32_t jx = inner ? (int32_t)rng_below(&rng, 97) - 48 : 0;
            int32_t jy = inner ? (int32_t)rng_below(&rng, 97) - 48 : 0;

            vx[j][i] = i * CELL + ((rng_next(&rng) & 3) == 0 ? (jx & ~7) : jx);
            vy[j][i] = j * CELL + ((rng_next(&rng) & 3) == 0 ? (jy & ~7) : jy);
        }
    }
    for (j = 0; j < GY; j++) {
        for (i = 0; i < GX; i++) {
            int32_t qx[4] = {vx[j][i], vx[j][i + 1], vx[j + 1][i + 1], vx[j + 1][i]};
            int32_t qy[4] = {vy[j][i], vy[j][i + 1], vy[j + 1][i + 1], vy[j + 1][i]};
            static const int split[2][2][3] = {{{0, 1, 2}, {0, 2, 3}}, {{0, 1, 3}, {1, 2, 3}}};
            int d = (int)(rng_next(&rng) & 1), h;

            for (h = 0; h < 2; h++) {
                memset(&tris[nt], 0, sizeof(tris[nt]));
                for (k = 0; k < 3; k++) {
                    /* alternate windings too */
                    int v = split[d][h][(h == 1 && (i & 1)) ? 2 - k : k];

                    tris[nt].v[k].x = qx[v];
                    tris[nt].v[k].y = qy[v];
                }
                nt++;
            }
        }
    }
    for (j = 0; j < GY * 10; j++) {
        for (i = 0; i < GX * 10; i++) {
            int hits = 0;

            for (k = 0; k < (int)nt; k++) {
                tri_xy(&tris[k], x, y);
                hits += ref_covers(x, y, i, j);
            }
            if (hits != 1 && bad++ == 0) {
                printf("  pixel (%d, %d) covered %d times\n", i, j, hits);
            }
        }
    }
    CHECK(bad == 0, "mesh of %zu triangles: every pixel centre owned by exactly one (%d are not)",
          nt, bad);
}

/* docs/METHODS.md H1: collinear vertices cover nothing and are not an error. */
static void
test_coverage_h1_zero_area(void)
{
    struct ref_tri t[2];
    struct ref_scene sc;
    struct ref_image img;

    tri_px(&t[0], 10, 10, 20, 20, 30, 30);
    tri_px(&t[1], 10.5, 10.5, 10.5, 10.5, 10.5, 10.5);
    scene_init(&sc, 40, 40, t, 2, NULL, 0);
    if (!CHECK(ref_render(&sc, &img) == 0, "coverage_h1_zero_area: ref_render(&sc, &img) == 0")) {
        return;
    }
    CHECK(count_mask(&img) == 0, "coverage_h1_zero_area: count_mask(&img) == 0");
    ref_image_free(&img);
}

/* docs/METHODS.md H3: vertices at the Q12.4 limits (+-2047.9375 px) do not overflow. */
static void
test_coverage_h3_range_limits(void)
{
    struct ref_tri t;

    memset(&t, 0, sizeof(t));
    t.v[0].x = -32767;
    t.v[0].y = -32767;
    t.v[1].x = 32767;
    t.v[1].y = -32760;
    t.v[2].x = 40;
    t.v[2].y = 32767;
    CHECK(coverage_agrees(&t, 48, 40),
          "H3: a triangle at the Q12.4 limits agrees with the brute force");
    t.v[1].x = 32767;
    t.v[1].y = 32767;
    t.v[2].x = -32767;
    t.v[2].y = 32767;
    CHECK(coverage_agrees(&t, 48, 40),
          "H3: the second triangle at the limits agrees with the brute force");
}

static size_t
count_covered(const struct ref_tri *t, int w, int h)
{
    int32_t x[3], y[3];
    size_t n = 0;
    int i, j;

    tri_xy(t, x, y);
    for (j = 0; j < h; j++) {
        for (i = 0; i < w; i++) {
            n += (size_t)ref_covers(x, y, i, j);
        }
    }
    return n;
}

/* The pixel counts docs/METHODS.md states for H2 (a sliver 2000 px long and 1/16 px thick: 111),
 * H5 (148) and H6 (149), and brute-force agreement on each. */
static void
test_coverage_h2_h5_h6_counts(void)
{
    struct ref_tri t;

    tri_px(&t, 0, 0, 2000, 1, 1000, 0.5 + 1.0 / 16);
    CHECK(coverage_agrees(&t, 2048, 2), "H2: the sliver agrees with the brute force");
    CHECK(count_covered(&t, 2048, 2) == 111,
          "coverage_h2_h5_h6_counts: count_covered(&t, 2048, 2) == 111");
    tri_px(&t, 0, 0, 16, 4, 6, 20);
    CHECK(coverage_agrees(&t, 24, 24), "H5: agrees with the brute force");
    CHECK(count_covered(&t, 24, 24) == 148,
          "coverage_h2_h5_h6_counts: count_covered(&t, 24, 24) == 148");
    tri_px(&t, 0, 0, 15, 3, 7, 21);
    CHECK(coverage_agrees(&t, 24, 24), "H6: agrees with the brute force");
    CHECK(count_covered(&t, 24, 24) == 149,
          "coverage_h2_h5_h6_counts: count_covered(&t, 24, 24) == 149");
}

/* ---- depth ---- */

static void
test_depth_nearer_wins_tie_keeps_first(void)
{
    struct ref_tri t[3];
    struct ref_scene sc;
    struct ref_image img;
    size_t k, bad = 0;

    /* Three full-screen-ish triangles: far (z 1000), near (z 10), and a tie with near (z 10). */
    tri_px(&t[0], 0, 0, 40, 0, 0, 40);
    tri_px(&t[1], 0, 0, 40, 0, 0, 40);
    tri_px(&t[2], 0, 0, 40, 0, 0, 40);
    for (k = 0; k < 3; k++) {
        t[0].v[k].z = 1000;
        t[1].v[k].z = 10;
        t[2].v[k].z = 10;
    }
    scene_init(&sc, 16, 16, t, 3, NULL, 0);
    if (!CHECK(ref_render(&sc, &img) == 0,
               "depth_nearer_wins_tie_keeps_first: ref_render(&sc, &img) == 0")) {
        return;
    }
    for (k = 0; k < 16 * 16; k++) {
        bad += img.tri_id[k] != 1;
    }
    CHECK(bad == 0, "depth: the near triangle owns all 256 pixels, the tie keeps the first (%zu "
                    "differ)", bad);
    ref_image_free(&img);
    /* Drawn in the other order the near one still wins: the test is on z, not on order. */
    for (k = 0; k < 3; k++) {
        t[0].v[k].z = 10;
        t[1].v[k].z = 1000;
        t[2].v[k].z = REF_Z_MAX;
    }
    if (!CHECK(ref_render(&sc, &img) == 0,
               "depth_nearer_wins_tie_keeps_first: ref_render(&sc, &img) == 0")) {
        return;
    }
    bad = 0;
    for (k = 0; k < 16 * 16; k++) {
        bad += img.tri_id[k] != 0;
    }
    CHECK(bad == 0, "depth: drawn first, the near triangle still owns all 256 pixels (%zu differ)",
          bad);
    ref_image_free(&img);
}

/* Coplanar faces tie exactly: both triangles lie on z = 4000000 + 37 X + 101 Y (X, Y in Q12.4
 * units), so every vertex depth is an integer and the two faces have the same depth at every
 * pixel centre they share; the earlier must keep each one. With the depth in double the
 * barycentric sums differed by rounding (1e-18 relative) and the later face won some of them:
 * IFC/AC14-FZK-Haus.ifc, 37 levels on one pixel. Random pairs, so that many roundings are hit. */
static void
test_depth_coplanar_tie_exact(void)
{
    struct ref_tri t[2];
    struct ref_scene sc;
    struct ref_image img;
    size_t shared = 0, bad = 0;
    int pair, k, n;

    for (pair = 0; pair < 200; pair++) {
        for (n = 0; n < 2; n++) {
            for (k = 0; k < 3; k++) {
                struct ref_vertex *v = &t[n].v[k];

                memset(v, 0, sizeof(*v));
                v->x = (int32_t)rng_range(&rng, 0, 64 * 16);
                v->y = (int32_t)rng_range(&rng, 0, 64 * 16);
                v->z = (uint32_t)(4000000 + 37 * v->x + 101 * v->y);
            }
            t[n].lit = 0;
        }
        scene_init(&sc, 64, 64, t, 2, NULL, 0);
        if (ref_render(&sc, &img) != 0) {
            CHECK(0, "depth_coplanar_tie_exact: pair %d renders", pair);
            return;
        }
        for (k = 0; k < 64 * 64; k++) {
            int32_t x[3], y[3];
            int covered0;

            tri_xy(&t[0], x, y);
            covered0 = brute_covers(x, y, k % 64, k / 64);
            tri_xy(&t[1], x, y);
            if (covered0 && brute_covers(x, y, k % 64, k / 64)) {
                shared++;
                bad += img.tri_id[k] != 0;
            }
        }
        ref_image_free(&img);
    }
    CHECK(shared > 5000 && bad == 0,
          "depth: coplanar faces, the earlier keeps every shared pixel (%zu of %zu taken by the "
          "later)", bad, shared);
}

/* Depth interpolates linearly: z1 = 2000 - 2000 x / 64 (x in px) pierces the flat z0 = 1000
 * along x = 32 px; pixel centres are never on that line. */
static void
test_depth_interpolated(void)
{
    struct ref_tri t[2];
    struct ref_scene sc;
    struct ref_image img;
    int i, j, k, n1 = 0, bad = 0;

    tri_px(&t[0], 0, 0, 64, 0, 0, 64);
    tri_px(&t[1], 0, 0, 64, 0, 0, 64);
    for (k = 0; k < 3; k++) {
        t[0].v[k].z = 1000;
    }
    t[1].v[0].z = 2000;
    t[1].v[1].z = 0;
    t[1].v[2].z = 2000;
    scene_init(&sc, 64, 64, t, 2, NULL, 0);
    if (!CHECK(ref_render(&sc, &img) == 0, "depth_interpolated: ref_render(&sc, &img) == 0")) {
        return;
    }
    for (j = 0; j < 64; j++) {
        for (i = 0; i < 64; i++) {
            double z1 = 2000.0 - 2000.0 * (i + 0.5) / 64.0;

            if (!img.mask[j * 64 + i]) {
                continue;
            }
            bad += img.tri_id[j * 64 + i] != (z1 < 1000.0 ? 1 : 0);
            n1 += z1 < 1000.0;
        }
    }
    CHECK(bad == 0, "depth_interpolated: each covered pixel owned by the nearer plane (%d are not)",
          bad);
    CHECK(n1 > 100, "depth_interpolated: n1 > 100");
    ref_image_free(&img);
}

/* ---- shading ---- */

/* A flat lit triangle with a constant normal (0, 0.6, -0.8), L = V: N.L = N.H = 0.8, n = 2:
 * out = C (0.1 + 0.5 * 0.8) + 255 * 0.25 * 0.64 = C / 2 + 40.8 = 140.8, 90.8, 65.8. */
static void
test_shade_flat_closed_form(void)
{
    struct ref_tri t;
    struct ref_scene sc;
    struct ref_image img;
    const double want[3] = {140.8, 90.8, 65.8};
    const uint8_t want8[3] = {141, 91, 66};
    size_t p;
    int k, c, n = 0, bad_bg = 0, bad_exact = 0, bad8 = 0;

    tri_px(&t, 1, 1, 30, 3, 5, 28);
    t.lit = 1;
    for (k = 0; k < 3; k++) {
        t.v[k].n[0] = 0;
        t.v[k].n[1] = (int16_t)(6000 * (k + 1)); /* any length: normalized per vertex */
        t.v[k].n[2] = (int16_t)(-8000 * (k + 1));
    }
    scene_init(&sc, 32, 32, &t, 1, &mat_default, 1);
    if (!CHECK(ref_render(&sc, &img) == 0, "shade_flat_closed_form: ref_render(&sc, &img) == 0")) {
        return;
    }
    for (p = 0; p < 32 * 32; p++) {
        if (!img.mask[p]) {
            for (c = 0; c < 3; c++) {
                bad_bg += img.rgb[p * 3 + c] != 0;
            }
            continue;
        }
        n++;
        for (c = 0; c < 3; c++) {
            bad_exact += !(fabs(img.exact[p * 3 + c] - want[c]) < 1e-9);
            bad8 += img.rgb[p * 3 + c] != want8[c];
        }
    }
    CHECK(bad_bg == 0,
          "shade_flat: uncovered pixels are background 0 (%d samples are not)", bad_bg);
    CHECK(bad_exact == 0,
          "shade_flat: every covered sample within 1e-9 of 140.8, 90.8, 65.8 (%d are "
                          "not)", bad_exact);
    CHECK(bad8 == 0, "shade_flat: every covered sample rounds to 141, 91, 66 (%d do not)", bad8);
    CHECK(n > 300, "shade_flat_closed_form: n > 300");
    ref_image_free(&img);
}

/* Facing the viewer with L = V: out = C (ka + kd) + 255 ks, clamped at 255. */
static void
test_shade_normal_clamps(void)
{
    const struct ref_material m = {0.5, 0.5, 0.5, 10.0, {255, 0, 10}};
    const double l[3] = {0, 0, -3}, n[3] = {0, 0, -1};
    double out[3];

    CHECK(ref_shade_normal(l, &m, n, out) == 0,
          "shade_normal_clamps: ref_shade_normal(l, &m, n, out) == 0");
    CHECK(out[0] == 255.0, "shade_normal_clamps: out[0] == 255.0");
    CHECK(fabs(out[1] - 127.5) < 1e-12, "shade_normal_clamps: fabs(out[1] - 127.5) < 1e-12");
    CHECK(fabs(out[2] - 137.5) < 1e-12, "shade_normal_clamps: fabs(out[2] - 137.5) < 1e-12");
    /* round half up */
    CHECK(ref_round8(out[1]) == 128, "shade_normal_clamps: ref_round8(out[1]) == 128");
}

/* Renormalization: normals (3000, 0, -16000) at A = (0,0) and C = (0,64), (-3000, 0, -16000) at
 * B = (64, 0). The interpolated normal is ((1 - 2x/64) 3000, 0, -16000); L = V, so
 * N.L = N.H = 16000 / sqrt(((1 - 2x/64) 3000)^2 + 16000^2). With n = 1000 the peak at x = 32 is
 * 255 ks; checked at every covered pixel against this closed form. */
static void
test_shade_renormalized_closed_form(void)
{
    const struct ref_material m = {0.0, 0.4, 0.5, 1000.0, {100, 200, 250}};
    struct ref_tri t;
    struct ref_scene sc;
    struct ref_image img;
    int i, j, c, n = 0, bad = 0;
    double peak = 0.0;

    tri_px(&t, 0, 0, 64, 0, 0, 64);
    t.lit = 1;
    t.v[0].n[0] = 3000;
    t.v[1].n[0] = -3000;
    t.v[2].n[0] = 3000;
    for (i = 0; i < 3; i++) {
        t.v[i].n[2] = -16000;
    }
    scene_init(&sc, 64, 64, &t, 1, &m, 1);
    if (!CHECK(ref_render(&sc, &img) == 0,
               "shade_renormalized_closed_form: ref_render(&sc, &img) == 0")) {
        return;
    }
    for (j = 0; j < 64; j++) {
        for (i = 0; i < 64; i++) {
            size_t p = (size_t)j * 64 + (size_t)i;
            double s = (1.0 - 2.0 * (i + 0.5) / 64.0) * 3000.0;
            double cosv = 16000.0 / sqrt(s * s + 16000.0 * 16000.0);

            if (!img.mask[p]) {
                continue;
            }
            n++;
            for (c = 0; c < 3; c++) {
                double want = m.rgb[c] * m.kd * cosv + 255.0 * m.ks * pow(cosv, m.n);

                want = want > 255.0 ? 255.0 : want;
                if (fabs(img.exact[p * 3 + c] - want) > 1e-9 && bad++ == 0) {
                    printf("  pixel (%d, %d) channel %d: %.12f, want %.12f\n", i, j, c,
                           img.exact[p * 3 + c], want);
                }
                peak = img.exact[p * 3 + c] > peak ? img.exact[p * 3 + c] : peak;
            }
        }
    }
    CHECK(bad == 0, "shade_renormalized: every covered sample within 1e-9 of the closed form (%d "
                    "are not)", bad);
    CHECK(n > 2000, "shade_renormalized_closed_form: n > 2000");
    /* Near x = 32 the highlight adds about 255 * 0.5 to the blue channel's 100 levels. */
    CHECK(peak > 200.0, "shade_renormalized_closed_form: peak > 200.0");
    ref_image_free(&img);
}

/* Antiparallel vertex normals (docs/METHODS.md H10): where they cancel, ambient only, never NaN. */
static void
test_shade_antiparallel_no_nan(void)
{
    const struct ref_material m = {0.2, 0.5, 0.5, 10.0, {100, 100, 100}};
    struct ref_tri t;
    struct ref_scene sc;
    struct ref_image img;
    size_t p, nan = 0, out = 0;

    /* A = (0, 0) and C = (0, 32) have n = +z, B = (32, 0) has -z: they cancel at x = 16 px. */
    tri_px(&t, 0, 0, 32, 0, 0, 32);
    t.lit = 1;
    t.v[0].n[2] = 16384;
    t.v[1].n[2] = -16384;
    t.v[2].n[2] = 16384;
    scene_init(&sc, 32, 32, &t, 1, &m, 1);
    if (!CHECK(ref_render(&sc, &img) == 0,
               "shade_antiparallel_no_nan: ref_render(&sc, &img) == 0")) {
        return;
    }
    for (p = 0; p < 32 * 32 * 3; p++) {
        nan += !isfinite(img.exact[p]);
        out += !(img.exact[p] >= 0.0 && img.exact[p] <= 255.0);
    }
    CHECK(nan == 0, "H10: every sample finite where the normals cancel (%zu are not)", nan);
    CHECK(out == 0, "H10: every sample in [0, 255] (%zu are not)", out);
    ref_image_free(&img);
}

/* `tri` records: colour = w0 C0 + w1 C1 + w2 C2. With A = (0, 0), B = (64, 0), C = (0, 64) the
 * weights are 1 - x/64 - y/64, x/64, y/64, so the closed form is evaluated here directly. */
static void
test_vertex_colours_gouraud(void)
{
    static const uint8_t col[3][3] = {{255, 0, 10}, {0, 255, 20}, {0, 0, 250}};
    struct ref_tri t;
    struct ref_scene sc;
    struct ref_image img;
    int i, j, c, k, bad_exact = 0, bad8 = 0;

    tri_px(&t, 0, 0, 64, 0, 0, 64);
    for (k = 0; k < 3; k++) {
        memcpy(t.v[k].rgb, col[k], 3);
    }
    scene_init(&sc, 64, 64, &t, 1, NULL, 0);
    if (!CHECK(ref_render(&sc, &img) == 0, "vertex_colours_gouraud: ref_render(&sc, &img) == 0")) {
        return;
    }
    for (j = 0; j < 64; j++) {
        for (i = 0; i < 64; i++) {
            size_t p = (size_t)j * 64 + (size_t)i;
            double wb = (i + 0.5) / 64.0, wc = (j + 0.5) / 64.0, wa = 1.0 - wb - wc;

            if (!img.mask[p]) {
                continue;
            }
            for (c = 0; c < 3; c++) {
                double want = wa * col[0][c] + wb * col[1][c] + wc * col[2][c];

                bad_exact += !(fabs(img.exact[p * 3 + c] - want) < 1e-9);
                bad8 += img.rgb[p * 3 + c] != (int)floor(want + 0.5);
            }
        }
    }
    CHECK(bad_exact == 0, "vertex colours: every covered sample within 1e-9 of the barycentric "
                          "blend (%d are not)", bad_exact);
    CHECK(bad8 == 0, "vertex colours: every covered sample rounds half up (%d do not)", bad8);
    ref_image_free(&img);
}

/* ---- bad input ---- */

static void
test_bad_input_rejected(void)
{
    struct ref_tri t;
    struct ref_scene sc;
    struct ref_image img;
    struct ref_material bad = mat_default;

    tri_px(&t, 0, 0, 8, 0, 0, 8);
    t.lit = 1;
    t.v[0].n[2] = t.v[1].n[2] = t.v[2].n[2] = -16384;
    scene_init(&sc, 16, 16, &t, 1, &mat_default, 1);
    if (!CHECK(ref_render(&sc, &img) == 0, "bad_input_rejected: ref_render(&sc, &img) == 0")) {
        return;
    }
    ref_image_free(&img);

    t.material = 1; /* only one material */
    CHECK(ref_render(&sc, &img) == -EINVAL, "bad_input_rejected: ref_render(&sc, &img) == -EINVAL");
    CHECK(img.rgb == NULL, "bad_input_rejected: img.rgb == NULL");
    t.material = 0;

    t.v[1].z = REF_Z_MAX + 1;
    CHECK(ref_render(&sc, &img) == -EINVAL, "bad_input_rejected: ref_render(&sc, &img) == -EINVAL");
    t.v[1].z = 0;

    t.v[2].n[2] = 0; /* zero vertex normal */
    CHECK(ref_render(&sc, &img) == -EINVAL, "bad_input_rejected: ref_render(&sc, &img) == -EINVAL");
    t.v[2].n[2] = -16384;

    sc.light[2] = 1.0; /* L = -V: no half vector */
    CHECK(ref_render(&sc, &img) == -EINVAL, "bad_input_rejected: ref_render(&sc, &img) == -EINVAL");
    sc.light[2] = NAN;
    CHECK(ref_render(&sc, &img) == -EINVAL, "bad_input_rejected: ref_render(&sc, &img) == -EINVAL");
    sc.light[2] = -1.0;

    sc.width = 0;
    CHECK(ref_render(&sc, &img) == -EINVAL, "bad_input_rejected: ref_render(&sc, &img) == -EINVAL");
    sc.width = REF_MAX_DIM + 1;
    CHECK(ref_render(&sc, &img) == -EINVAL, "bad_input_rejected: ref_render(&sc, &img) == -EINVAL");
    sc.width = 16;

    bad.n = 1001.0;
    sc.materials = &bad;
    CHECK(ref_render(&sc, &img) == -EINVAL, "bad_input_rejected: ref_render(&sc, &img) == -EINVAL");
    bad.n = 0.5;
    CHECK(ref_render(&sc, &img) == -EINVAL, "bad_input_rejected: ref_render(&sc, &img) == -EINVAL");
    bad.n = 10.0;
    bad.ks = -0.1;
    CHECK(ref_render(&sc, &img) == -EINVAL, "bad_input_rejected: ref_render(&sc, &img) == -EINVAL");
    CHECK(img.rgb == NULL, "bad_input_rejected: img.rgb == NULL");
}

int
main(void)
{
    test_coverage_h4_shared_diagonal();
    test_coverage_random_vs_brute_force();
    test_coverage_mesh_no_holes_no_doubles();
    test_coverage_h1_zero_area();
    test_coverage_h3_range_limits();
    test_coverage_h2_h5_h6_counts();
    test_depth_nearer_wins_tie_keeps_first();
    test_depth_coplanar_tie_exact();
    test_depth_interpolated();
    test_shade_flat_closed_form();
    test_shade_normal_clamps();
    test_shade_renormalized_closed_form();
    test_shade_antiparallel_no_nan();
    test_vertex_colours_gouraud();
    test_bad_input_rejected();
    return check_done();
}
