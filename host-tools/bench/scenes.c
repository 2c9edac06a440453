/*
 * host-tools/bench/scenes.c - the bench's scenes and hard cases (see scenes.h).
 *
 * Screen-space scenes are written in pixels with unit normals in the screen-aligned axes of
 * docs/DESIGN.md 7 (x right, y down, z away from the viewer, V = (0, 0, -1)).
 */
#include "host-tools/bench/scenes.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "host-tools/tristream/mesh.h"
#include "host-tools/tristream/tool.h"
#include "host-tools/tristream/view.h"

#define COUNT(a) (sizeof(a) / sizeof((a)[0]))

/* ---- method sets ---- */

/* Every method and baseline with the default BRDF (table), then the Phong baseline with every
 * other specular function. */
static const char *const all_labels[] = {
    "flat",         "gouraud",     "gouraud-sw",     "highlight",    "phong",
    "bishop-weimer", "segments",   "bisection",      "slerp",        "adaptive",
    "phong+exact",  "phong+cosk",  "phong+schlick",  "phong+schlick-mod",
    "phong+poly2",  "phong+poly3", "phong+lyon",
};
static const struct bench_methods all_methods = {all_labels, COUNT(all_labels)};

static const char *const quick_labels[] = {"gouraud", "highlight", "phong", "slerp", "adaptive"};
static const struct bench_methods quick_methods = {quick_labels, COUNT(quick_labels)};

/* Methods that evaluate the model per pixel or per split point. */
static const char *const perpixel_labels[] = {"phong",     "phong+exact", "slerp",  "segments",
                                              "bisection", "highlight",   "adaptive"};
static const struct bench_methods perpixel_methods = {perpixel_labels, COUNT(perpixel_labels)};

static const char *const colour_labels[] = {"vertex"};
static const struct bench_methods colour_methods = {colour_labels, COUNT(colour_labels)};

static const char *const coverage_labels[] = {"vertex", "gouraud", "gouraud-sw", "phong",
                                              "slerp",  "segments", "adaptive"};
static const struct bench_methods coverage_methods = {coverage_labels, COUNT(coverage_labels)};

static const char *const brdf_labels[] = {"phong",          "phong+exact", "phong+cosk",
                                          "phong+schlick-mod", "phong+lyon", "phong+poly3"};
static const struct bench_methods brdf_methods = {brdf_labels, COUNT(brdf_labels)};

static const char *const highlight_labels[] = {"gouraud", "highlight", "adaptive", "phong"};
static const struct bench_methods highlight_methods = {highlight_labels,
                                                       COUNT(highlight_labels)};

static const char *const segment_labels[] = {"segments", "phong", "adaptive"};
static const struct bench_methods segment_methods = {segment_labels, COUNT(segment_labels)};

/* ---- geometry helpers ---- */

void
bench_light(struct screen_light *l)
{
    screen_light_default(l); /* direction (-1, -1, -2)/sqrt(6), colour (200, 150, 90) */
    l->ka = 0.1;
    l->kd = 0.4;
    l->ks = 0.5;
}

static void
unit(double v[3])
{
    double len = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);

    v[0] /= len;
    v[1] /= len;
    v[2] /= len;
}

/* The half vector of the bench light. */
static void
half_vector(double h[3])
{
    struct screen_light l;

    bench_light(&l);
    h[0] = l.dir[0];
    h[1] = l.dir[1];
    h[2] = l.dir[2] - 1.0;
    unit(h);
}

/* n rotated from h by angle a about the axis perpendicular to h in the plane of h and x. */
static void
tilt(const double h[3], double a, double n[3])
{
    double axis[3] = {h[2], 0.0, -h[0]}; /* perpendicular to h, in the xz plane */

    unit(axis);
    n[0] = cos(a) * h[0] + sin(a) * axis[0];
    n[1] = cos(a) * h[1] + sin(a) * axis[1];
    n[2] = cos(a) * h[2] + sin(a) * axis[2];
    unit(n);
}

/* A lit triangle at depth z; vertex colours follow the normals (for the vertex method). */
static void
push(struct screen *s, const double p[3][2], const double n[3][3], double z)
{
    struct screen_tri t;
    int k, c;

    memset(&t, 0, sizeof(t));
    t.kind = SCREEN_TRI_LIT;
    for (k = 0; k < 3; k++) {
        t.v[k].x = p[k][0];
        t.v[k].y = p[k][1];
        t.v[k].z = z;
        for (c = 0; c < 3; c++) {
            t.v[k].n[c] = n[k][c];
            t.v[k].rgb[c] = 127.5 * (1.0 - n[k][c]);
        }
        unit(t.v[k].n);
    }
    screen_push(s, &t);
}

/* A triangle with explicit vertex colours (grey levels i[k]) and a normal toward the viewer. */
static void
push_grey(struct screen *s, const double p[3][2], const double i[3])
{
    const double n[3][3] = {{0, 0, -1}, {0, 0, -1}, {0, 0, -1}};
    struct screen_tri t;
    int k, c;

    push(s, p, n, 0.5);
    t = s->tri[s->ntri - 1];
    for (k = 0; k < 3; k++) {
        for (c = 0; c < 3; c++) {
            t.v[k].rgb[c] = i[k];
        }
    }
    s->tri[s->ntri - 1] = t;
}

/* An axis-aligned quad [x0, x1] x [y0, y1] as two triangles; the left vertices get nl, the
 * right ones nr (the normal varies along x only). */
static void
push_quad(struct screen *s, double x0, double y0, double x1, double y1, const double nl[3],
          const double nr[3])
{
    const double p0[3][2] = {{x0, y0}, {x1, y0}, {x0, y1}};
    const double p1[3][2] = {{x1, y0}, {x1, y1}, {x0, y1}};
    double n0[3][3], n1[3][3];

    memcpy(n0[0], nl, sizeof(n0[0]));
    memcpy(n0[1], nr, sizeof(n0[1]));
    memcpy(n0[2], nl, sizeof(n0[2]));
    memcpy(n1[0], nr, sizeof(n1[0]));
    memcpy(n1[1], nr, sizeof(n1[1]));
    memcpy(n1[2], nl, sizeof(n1[2]));
    push(s, p0, n0, 0.5);
    push(s, p1, n1, 0.5);
}

/* A span of normals symmetric about the highlight: psi apart, H halfway (in angle). */
static void
push_psi_quad(struct screen *s, double x0, double y0, double x1, double y1, double psi)
{
    double h[3], nl[3], nr[3];

    half_vector(h);
    tilt(h, -psi / 2, nl);
    tilt(h, psi / 2, nr);
    push_quad(s, x0, y0, x1, y1, nl, nr);
}

/* ---- benchmark scenes built in screen space ---- */

/* Spans of 1248 px: two bands whose normals sweep 1.2 and 2.4 rad across the width, the
 * highlight well inside the span (far from every vertex, where Gouraud loses it). */
static void
build_large(struct screen *s)
{
    push_psi_quad(s, 16, 8, 1264, 88, 1.2);
    push_psi_quad(s, 16, 104, 1264, 184, 2.4);
}

/* ---- hard cases (docs/METHODS.md 14) ---- */

static void
build_h01(struct screen *s)
{
    const double a[3][2] = {{10, 10}, {20, 20}, {30, 30}};
    const double b[3][2] = {{5, 5}, {5 + 1.0 / 16, 5}, {5, 5 + 1.0 / 16}}; /* D = +1 */
    const double c[3][2] = {{5, 5}, {5, 5 + 1.0 / 16}, {5 + 1.0 / 16, 5}}; /* D = -1 */
    const double i[3] = {0, 128, 255};

    push_grey(s, a, i);
    push_grey(s, b, i);
    push_grey(s, c, i);
}

/* H2 (and H19): the sliver, I = 0, 255, 0; |dI/dy| ~ 2040 levels/px. */
static void
build_h02(struct screen *s)
{
    const double p[3][2] = {{0, 0}, {2000, 1}, {1000, 0.5 + 1.0 / 16}};
    const double i[3] = {0, 255, 0};

    push_grey(s, p, i);
}

/* H3: vertices at the Q12.4 limits around a small framebuffer. */
static void
build_h03(struct screen *s)
{
    const double m = 2047.9375;
    const double p[3][2] = {{-m, -m}, {m, -m + 0.0625}, {40, m}};
    const double q[3][2] = {{m, m}, {-m, m}, {m, -m}};
    const double i[3] = {10, 200, 90};

    push_grey(s, p, i);
    push_grey(s, q, i);
}

/* H4: two triangles sharing a diagonal through 8 pixel centres. */
static void
build_h04(struct screen *s)
{
    const double a[3][2] = {{0, 0}, {8, 8}, {8, 0}};
    const double b[3][2] = {{0, 0}, {0, 8}, {8, 8}};
    const double i[3] = {50, 150, 250};

    push_grey(s, a, i);
    push_grey(s, b, i);
}

/* H5 / H6: even and odd edge vectors (Sierpinski traversal). */
static void
build_h05(struct screen *s)
{
    const double a[3][2] = {{0, 0}, {16, 4}, {6, 20}};
    const double b[3][2] = {{20, 0}, {35, 3}, {27, 21}};
    const double i[3] = {0, 255, 128};

    push_grey(s, a, i);
    push_grey(s, b, i);
}

/* H7: rows of 0, 1, 2 and 3 covered pixels. */
static void
build_h07(struct screen *s)
{
    double h[3], n[3][3];
    int k, w;

    half_vector(h);
    for (k = 0; k < 3; k++) {
        tilt(h, 0.05 * (k - 1), n[k]);
    }
    for (w = 0; w < 4; w++) {
        const double p[3][2] = {{4 + 8 * w, 2}, {4 + 8 * w + w, 2}, {4 + 8 * w, 14}};

        push(s, p, n, 0.5);
    }
    {
        const double p[3][2] = {{1, 20}, {4.5, 20.2}, {1.2, 20.9}};

        push(s, p, n, 0.5);
    }
}

/* H8: spans of 2047 px, normals psi = 0.1, 1.0, 3.0 rad apart (4096 px does not fit the
 * device's +-2048 px Q12.4 range; the kernels' own tests cover it). */
static void
build_h08(struct screen *s)
{
    push_psi_quad(s, 0.5, 0, 2047.5, 2, 0.1);
    push_psi_quad(s, 0.5, 2, 2047.5, 4, 1.0);
    push_psi_quad(s, 0.5, 4, 2047.5, 6, 3.0);
}

/* H9: nearly parallel normals, psi = 1e-2, 1e-4, 1e-6 (Q1.14 cannot represent the last two
 * apart from zero: they test the psi -> 0 paths). */
static void
build_h09(struct screen *s)
{
    push_psi_quad(s, 2, 2, 60, 18, 1e-2);
    push_psi_quad(s, 2, 22, 60, 38, 1e-4);
    push_psi_quad(s, 2, 42, 60, 58, 1e-6);
}

/* H10: nearly antiparallel normals, psi = pi - 1e-2, pi - 1e-4, pi. */
static void
build_h10(struct screen *s)
{
    push_psi_quad(s, 2, 2, 60, 18, M_PI - 1e-2);
    push_psi_quad(s, 2, 22, 60, 38, M_PI - 1e-4);
    push_psi_quad(s, 2, 42, 60, 58, M_PI);
}

/* H11: a normal spread above 90 degrees inside one triangle, highlight inside. */
static void
build_h11(struct screen *s)
{
    const double p[3][2] = {{4, 4}, {60, 8}, {20, 60}};
    double h[3], n[3][3];

    half_vector(h);
    tilt(h, -1.0, n[0]);
    tilt(h, 0.9, n[1]);
    n[2][0] = h[0];
    n[2][1] = h[1] + 0.9;
    n[2][2] = h[2];
    unit(n[2]);
    push(s, p, n, 0.5);
}

/* H12: at n = 1000 the lobe is 0.037 rad wide: normals within 0.01-0.05 rad of H, narrow
 * highlights. */
static void
build_h12(struct screen *s)
{
    static const double g[4] = {0.01, 0.02, 0.03, 0.05};
    int k;

    for (k = 0; k < 4; k++) {
        push_psi_quad(s, 2, 2 + 15 * k, 62, 14 + 15 * k, 2 * g[k] + 0.04 * k);
    }
}

/* H13: low and non-integer n on a broad lobe (run at n = 1, 1.5, 2.5). */
static void
build_h13(struct screen *s)
{
    push_psi_quad(s, 2, 2, 62, 30, 1.5);
    push_psi_quad(s, 2, 34, 62, 62, 0.5);
}

/* H14: the highlight exactly at a vertex (N_A = H). */
static void
build_h14(struct screen *s)
{
    const double p[3][2] = {{8, 8}, {56, 12}, {16, 56}};
    double h[3], n[3][3];

    half_vector(h);
    memcpy(n[0], h, sizeof(n[0]));
    tilt(h, 0.4, n[1]);
    tilt(h, -0.3, n[2]);
    n[2][1] += 0.2;
    unit(n[2]);
    push(s, p, n, 0.5);
}

/* H15: the highlight exactly on a shared edge: H = normalize(N_A + N_B) on edge AB. */
static void
build_h15(struct screen *s)
{
    const double a[2] = {10, 6}, b[2] = {50, 58}, c[2] = {56, 10}, d[2] = {6, 50};
    double h[3], na[3], nb[3], nc[3], nd[3];

    half_vector(h);
    tilt(h, -0.3, na);
    tilt(h, 0.3, nb); /* na + nb is parallel to h */
    memcpy(nc, h, sizeof(nc));
    nc[1] += 0.5;
    unit(nc);
    memcpy(nd, h, sizeof(nd));
    nd[1] -= 0.5;
    unit(nd);
    {
        const double p0[3][2] = {{a[0], a[1]}, {b[0], b[1]}, {c[0], c[1]}};
        const double n0[3][3] = {{na[0], na[1], na[2]}, {nb[0], nb[1], nb[2]},
                                 {nc[0], nc[1], nc[2]}};
        const double p1[3][2] = {{b[0], b[1]}, {a[0], a[1]}, {d[0], d[1]}};
        const double n1[3][3] = {{nb[0], nb[1], nb[2]}, {na[0], na[1], na[2]},
                                 {nd[0], nd[1], nd[2]}};

        push(s, p0, n0, 0.5);
        push(s, p1, n1, 0.5);
    }
}

/* H16: normals of length slightly below 1 after quantization (|N|^2 < 1 in Q1.14), near H. */
static void
build_h16(struct screen *s)
{
    const double p[3][2] = {{2, 2}, {62, 4}, {6, 62}};
    double h[3], n[3][3];
    int k;

    half_vector(h);
    for (k = 0; k < 3; k++) {
        tilt(h, 0.02 * (k - 1), n[k]);
        n[k][0] *= 1.0 - 1.5 / 16384;
        n[k][1] *= 1.0 - 1.5 / 16384;
        n[k][2] *= 1.0 - 1.5 / 16384;
    }
    /* push() renormalizes; quantization to Q1.14 then leaves |N| just below 1. */
    push(s, p, n, 0.5);
}

/* Normals for which N.L runs from +0.8 (nl) to -0.2 (nr): the terminator between them. */
static void
terminator_normals(double nl[3], double nr[3])
{
    struct screen_light l;
    double perp[3], a0 = acos(0.8), a1 = acos(-0.2);
    int c;

    bench_light(&l);
    perp[0] = -l.dir[2];
    perp[1] = 0.0;
    perp[2] = l.dir[0];
    unit(perp);
    for (c = 0; c < 3; c++) {
        nl[c] = cos(a0) * l.dir[c] + sin(a0) * perp[c];
        nr[c] = cos(a1) * l.dir[c] + sin(a1) * perp[c];
    }
}

/* H17: the terminator (N.L from +0.8 to -0.2) inside triangles, and sliver edges whose centres
 * lie outside the ideal triangle. */
static void
build_h17(struct screen *s)
{
    double nl[3], nr[3];

    terminator_normals(nl, nr);
    push_quad(s, 2, 2, 62, 40, nl, nr);
    {
        const double p[3][2] = {{2, 44}, {62, 45}, {2, 45.1}};
        const double n[3][3] = {{nl[0], nl[1], nl[2]}, {nr[0], nr[1], nr[2]},
                                {nl[0], nl[1], nl[2]}};

        push(s, p, n, 0.5);
    }
}

/* H18: the terminator inside one 256-px segment span. */
static void
build_h18(struct screen *s)
{
    double nl[3], nr[3];

    terminator_normals(nl, nr);
    push_quad(s, 0.5, 1, 256.5, 9, nl, nr);
}

/* H20: N = H exactly at every vertex (the power-LUT index at x = 1.0). */
static void
build_h20(struct screen *s)
{
    const double p[3][2] = {{4, 4}, {60, 6}, {8, 60}};
    double h[3], n[3][3];
    int k;

    half_vector(h);
    for (k = 0; k < 3; k++) {
        memcpy(n[k], h, sizeof(n[k]));
    }
    push(s, p, n, 0.5);
}

/* H21: a field of tiny triangles, most covering 0 or 1 pixel centre. */
static void
build_h21(struct screen *s)
{
    double h[3], n[3][3];
    int i, j, k;

    half_vector(h);
    for (k = 0; k < 3; k++) {
        tilt(h, 0.1 * (k - 1), n[k]);
    }
    for (j = 0; j < 16; j++) {
        for (i = 0; i < 16; i++) {
            double x = 2 + 3.7 * i + 0.13 * j, y = 2 + 3.7 * j + 0.07 * i;
            double sz = 0.4 + 0.1 * ((i + 2 * j) % 9);
            const double p[3][2] = {{x, y}, {x + sz, y + 0.3 * sz}, {x + 0.2 * sz, y + sz}};

            push(s, p, n, 0.5);
        }
    }
}

/* ---- the table ---- */

static const struct bench_scene scenes[] = {
    /* benchmark scenes */
    {.name = "sphere-coarse", .mesh = "sphere:12", .width = 320, .height = 240,
     .methods = &all_methods, .ns = {10, 100, 1000}},
    {.name = "sphere-fine", .mesh = "sphere:64", .width = 320, .height = 240,
     .methods = &all_methods, .ns = {10, 100, 1000}},
    {.name = "torus", .mesh = "torus:48", .width = 320, .height = 240, .methods = &all_methods,
     .ns = {10, 100, 1000}, .rotate = {60, 0, 0}},
    {.name = "wuson", .mesh = "/usr/share/assimp/models/OFF/Wuson.off", .width = 320,
     .height = 240, .methods = &all_methods, .ns = {10, 100, 1000}, .rotate = {0, -90, 0}},
    {.name = "large", .width = 1280, .height = 192, .build = build_large, .methods = &all_methods,
     .ns = {10, 100, 1000}},
    {.name = "tiny", .mesh = "sphere:160", .width = 160, .height = 120, .methods = &all_methods,
     .ns = {10, 100, 1000}},
    /* the reduced set run by `make test` */
    {.name = "quick-sphere", .mesh = "sphere:10", .width = 96, .height = 72,
     .methods = &quick_methods, .ns = {100, 1000}, .quick = 2},
    /* hard cases (docs/METHODS.md 14) */
    {.name = "h01-zero-area", .width = 40, .height = 40, .build = build_h01,
     .methods = &coverage_methods, .ns = {100}, .hard = 1},
    {.name = "h02-sliver", .width = 2048, .height = 2, .build = build_h02,
     .methods = &colour_methods, .ns = {100}, .hard = 2},
    {.name = "h03-range", .width = 48, .height = 40, .build = build_h03,
     .methods = &colour_methods, .ns = {100}, .hard = 3},
    {.name = "h04-shared-edge", .width = 16, .height = 16, .build = build_h04,
     .methods = &coverage_methods, .ns = {100}, .quick = 1, .hard = 4},
    {.name = "h05-sierpinski", .width = 40, .height = 24, .build = build_h05,
     .methods = &colour_methods, .ns = {100}, .modes = 0x6, .hard = 5},
    {.name = "h07-short-spans", .width = 40, .height = 24, .build = build_h07,
     .methods = &perpixel_methods, .ns = {100}, .hard = 7},
    {.name = "h08-long-spans", .width = 2048, .height = 6, .build = build_h08,
     .methods = &perpixel_methods, .ns = {10, 1000}, .hard = 8},
    {.name = "h09-parallel", .width = 64, .height = 60, .build = build_h09,
     .methods = &perpixel_methods, .ns = {1000}, .hard = 9},
    {.name = "h10-antiparallel", .width = 64, .height = 60, .build = build_h10,
     .methods = &perpixel_methods, .ns = {10}, .hard = 10},
    {.name = "h11-wide-spread", .width = 64, .height = 64, .build = build_h11,
     .methods = &perpixel_methods, .ns = {100}, .hard = 11},
    {.name = "h12-n1000", .width = 64, .height = 64, .build = build_h12,
     .methods = &perpixel_methods, .ns = {1000}, .hard = 12},
    {.name = "h13-low-n", .width = 64, .height = 64, .build = build_h13, .methods = &brdf_methods,
     .ns = {1, 1.5, 2.5}, .hard = 13},
    {.name = "h14-vertex-highlight", .width = 64, .height = 64, .build = build_h14,
     .methods = &highlight_methods, .ns = {100, 1000}, .hard = 14},
    {.name = "h15-edge-highlight", .width = 64, .height = 64, .build = build_h15,
     .methods = &highlight_methods, .ns = {100, 1000}, .hard = 15},
    {.name = "h16-short-normals", .width = 64, .height = 64, .build = build_h16,
     .methods = &perpixel_methods, .ns = {1000}, .hard = 16},
    {.name = "h17-terminator", .width = 64, .height = 48, .build = build_h17,
     .methods = &perpixel_methods, .ns = {10}, .hard = 17},
    {.name = "h18-segment-terminator", .width = 258, .height = 10, .build = build_h18,
     .methods = &segment_methods, .ns = {10}, .hard = 18},
    {.name = "h20-peak-at-one", .width = 64, .height = 64, .build = build_h20,
     .methods = &perpixel_methods, .ns = {10, 1000}, .hard = 20},
    {.name = "h21-tiny", .width = 64, .height = 64, .build = build_h21,
     .methods = &coverage_methods, .ns = {100}, .hard = 21},
    {.name = "h22-bit-exact", .mesh = "sphere:16", .width = 96, .height = 72,
     .methods = &colour_methods, .ns = {100}, .modes = 0x6, .hard = 22},
};

const struct bench_scene *
bench_scenes(size_t *count)
{
    *count = COUNT(scenes);
    return scenes;
}

const struct bench_scene *
bench_scene_find(const char *name)
{
    size_t k;

    for (k = 0; k < COUNT(scenes); k++) {
        if (strcmp(scenes[k].name, name) == 0) {
            return &scenes[k];
        }
    }
    return NULL;
}

/* Far to near by centroid depth, ties by index (deterministic): see bench_scene_screen. */
struct depth_key {
    double z;
    size_t index;
};

static int
far_first(const void *a, const void *b)
{
    const struct depth_key *p = a, *q = b;

    if (p->z != q->z) {
        return p->z < q->z ? 1 : -1;
    }
    return p->index < q->index ? -1 : (p->index > q->index);
}

static void
sort_far_to_near(struct screen *s)
{
    struct depth_key *key = tool_calloc(s->ntri ? s->ntri : 1, sizeof(*key));
    struct screen_tri *sorted = tool_calloc(s->ntri ? s->ntri : 1, sizeof(*sorted));
    size_t k;

    for (k = 0; k < s->ntri; k++) {
        key[k].z = s->tri[k].v[0].z + s->tri[k].v[1].z + s->tri[k].v[2].z;
        key[k].index = k;
    }
    qsort(key, s->ntri, sizeof(*key), far_first);
    for (k = 0; k < s->ntri; k++) {
        sorted[k] = s->tri[key[k].index];
    }
    memcpy(s->tri, sorted, s->ntri * sizeof(*sorted));
    free(sorted);
    free(key);
}

int
bench_scene_screen(const struct bench_scene *sc, struct screen *s)
{
    struct view_opts o;
    struct mesh m;
    int err;

    if (sc->mesh == NULL) {
        screen_init(s, sc->width, sc->height);
        sc->build(s);
        return 0;
    }
    memset(&m, 0, sizeof(m));
    err = mesh_load(sc->mesh, &m);
    if (err != 0) {
        return err;
    }
    view_opts_default(&o);
    o.width = sc->width;
    o.height = sc->height;
    /* The bench's cameras, kept so results stay comparable with earlier runs. */
    o.fit = VIEW_FIT_SPHERE;
    o.have_rotate = 1;
    memcpy(o.rotate, sc->rotate, sizeof(o.rotate));
    err = view_project(&m, &o, s);
    mesh_free(&m);
    if (err == 0) {
        sort_far_to_near(s);
        size_t k;
        int v, c;

        /* Vertex colours (the vertex method) follow the normals, as in push(). */
        for (k = 0; k < s->ntri; k++) {
            for (v = 0; v < 3; v++) {
                for (c = 0; c < 3; c++) {
                    s->tri[k].v[v].rgb[c] = 127.5 * (1.0 - s->tri[k].v[v].n[c]);
                }
            }
        }
    }
    return err;
}
