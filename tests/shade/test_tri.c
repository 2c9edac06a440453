/*
 * tests/shade/test_tri.c - shade_triangle() end to end on the host: firmware/shade + setup +
 * driver + the rasterizer model (HAL_MMIO_MODEL). Every method on random lit triangles against
 * the double reference (screen-space lerp of the same Q1.14 normals, renormalized per pixel,
 * coverage by tests/raster's independent top-left reference), with a stated max-error bound; the
 * highlight peak loss at n = 1000 (goal <= 2 levels where Gouraud loses > 100); gouraud and
 * gouraud-sw bit-identical; H14/H15 highlight splits without cracks; names <-> ids.
 */
#include <errno.h>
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

static struct rtest R;
static struct rng G; /* the test's random stream (rng_init in main) */

struct case_ {
    struct shade_ctx ctx;
    struct shade_material m;
    struct shade_material_params p;
    struct refmodel ref;
};

static void
case_init(struct case_ *c, double n, const double l[3], enum shade_method meth)
{
    int32_t li[3];
    int k;

    c->p = (struct shade_material_params){
        {230, 200, 160}, Q16_C(0.1), Q16_C(0.5), Q16_C(0.5), (q16_16_t)llround(n * 65536)};
    shade_material_prepare(&c->m, &c->p);
    shade_ctx_init(&c->ctx);
    c->ctx.method = meth;
    for (k = 0; k < 3; k++) {
        li[k] = (int32_t)llround(l[k] * 16384);
    }
    shade_light_set(&c->ctx.light, li);
    {
        double lq[3] = {li[0], li[1], li[2]};

        refmodel_init(&c->ref, &c->p, lq);
    }
}

/* A random triangle of extent <= size px inside the framebuffer, normals within spread of a
 * direction near H (so highlights are present). */
static void
random_tri(struct shade_vertex v[3], const struct case_ *c, double size, double spread)
{
    double cx = rng_uniform(&G, size / 2, FW - size / 2),
           cy = rng_uniform(&G, size / 2, FH - size / 2);
    double base[3] = {c->ref.h[0] + rng_uniform(&G, -0.1, 0.1),
                      c->ref.h[1] + rng_uniform(&G, -0.1, 0.1), c->ref.h[2]};
    int k, q;

    refmodel_unit(base);
    for (k = 0; k < 3; k++) {
        double nn[3];

        v[k].x = (int32_t)llround((cx + rng_uniform(&G, -size / 2, size / 2)) * 16);
        v[k].y = (int32_t)llround((cy + rng_uniform(&G, -size / 2, size / 2)) * 16);
        v[k].z = (uint32_t)(rng_next(&G) >> 40) << 8;
        for (q = 0; q < 3; q++) {
            nn[q] = base[q] + rng_uniform(&G, -spread, spread);
        }
        refmodel_unit(nn);
        for (q = 0; q < 3; q++) {
            v[k].n[q] = (int16_t)llround(nn[q] * 16384);
            v[k].rgb[q] = (uint8_t)(rng_next(&G) >> 56);
        }
    }
}

/* One line a triangle, enough to replay it as a hard case. */
static void
print_tri(const char *what, const struct shade_vertex v[3], double e)
{
    int k;

    printf("# %s (%.2f):", what, e);
    for (k = 0; k < 3; k++) {
        printf(" {%d, %d, %u, {%d, %d, %d}}", v[k].x, v[k].y, v[k].z, v[k].n[0], v[k].n[1],
               v[k].n[2]);
    }
    printf("\n");
}

static int
draw(struct case_ *c, const struct shade_vertex *v, int count)
{
    int err = rtest_clear(&R, SENTINEL);
    int i;

    for (i = 0; i < count && err == 0; i++) {
        err = shade_triangle(&c->ctx, &c->m, &v[3 * i], &R.dev, &R.cfg);
    }
    if (err == 0) {
        err = rast_kick(&R.dev);
    }
    return err < 0 ? err : rast_finish(&R.dev);
}

/*
 * Bishop-Weimer's own error bound at one pixel (docs/METHODS.md 12). The method replaces
 * f(N) = V.N / |N| (V = L, H) by its 2nd-order Taylor polynomial about the centroid's normal C,
 * so its error is the remainder: with rho = |N - C| / |C| the normal's displacement from C,
 * |R| <= rho^3 / 2 for rho <= 0.35 and V within 60 deg of C (the sup of |R| / rho^3 over random
 * directions in double: 0.49). In levels that is C_c kd R through N.L and, since
 * |a^n - b^n| <= n max(a, b)^(n - 1) |a - b|, 255 ks n min(1, x + R)^(n - 1) R through the power
 * (the diffuse term taken at C_c = 255),
 * plus 1 level for the output's rounding and the fixed point (what phong scores here: 0.54).
 * Not small: at n = 1000 a 0.2 rad displacement allows ~500 levels beside the peak. nn: the lerp
 * normal at the pixel, cn: at the centroid (both unnormalized).
 */
static double
bw_bound(const struct case_ *c, const double nn[3], const double cn[3])
{
    double d2 = 0, c2 = 0, x = 0, rho, r, spec;
    int k;

    for (k = 0; k < 3; k++) {
        d2 += (nn[k] - cn[k]) * (nn[k] - cn[k]);
        c2 += cn[k] * cn[k];
        x += nn[k] * c->ref.h[k];
    }
    rho = sqrt(d2 / c2);
    r = rho * rho * rho / 2;
    x = fmax(0, x / sqrt(nn[0] * nn[0] + nn[1] * nn[1] + nn[2] * nn[2]));
    spec = 255 * c->ref.ks * c->ref.n * pow(fmin(1, x + r), c->ref.n - 1) * r;
    return 1.0 + 255 * c->ref.kd * r + spec;
}

/*
 * Max abs error and peak loss of one drawn triangle against the reference; -1 on a coverage
 * error. *over: the largest excess of a pixel's error over its bishop-weimer bound (bw_bound;
 * -1 for the other methods). cov_slack: pixels allowed to differ in coverage (highlight: split
 * points are rounded to 1/16 px, so the split polyline may leave the parent edge by <= 1/32 px;
 * neighbours share it, see the H15 test, so the mesh stays watertight).
 */
static double
tri_error_over(const struct case_ *c, const struct shade_vertex v[3], double *peak_loss,
               int cov_slack, double *over)
{
    struct setup_vertex sv[3];
    double det, worst = 0, ref_max = 0, got_max = 0, cn[3];
    int bw = c->ctx.method == SHADE_BISHOP_WEIMER;
    int i, j, k;

    *over = -1;
    for (k = 0; k < 3; k++) {
        sv[k] = (struct setup_vertex){v[k].x, v[k].y, 0, 0, 0, 0};
        cn[k] = (v[0].n[k] + v[1].n[k] + v[2].n[k]) / 3.0;
    }
    det = (double)(v[1].x - v[0].x) * (v[2].y - v[0].y) -
          (double)(v[2].x - v[0].x) * (v[1].y - v[0].y);
    for (j = 0; j < FH; j++) {
        for (i = 0; i < FW; i++) {
            uint32_t px = R.fb[j * FW + i];
            double x = 16.0 * i + 8, y = 16.0 * j + 8, b1, b2, nn[3], ref[3];

            if (!rtest_ref_covered(sv, i, j) || px == SENTINEL) {
                if (rtest_ref_covered(sv, i, j) != (px == SENTINEL ? 0 : 1) && cov_slack-- <= 0) {
                    return -1;
                }
                continue;
            }
            b1 = ((x - v[0].x) * (v[2].y - v[0].y) - (v[2].x - v[0].x) * (y - v[0].y)) / det;
            b2 = ((v[1].x - v[0].x) * (y - v[0].y) - (x - v[0].x) * (v[1].y - v[0].y)) / det;
            for (k = 0; k < 3; k++) {
                nn[k] = v[0].n[k] + b1 * (v[1].n[k] - v[0].n[k]) + b2 * (v[2].n[k] - v[0].n[k]);
            }
            refmodel_eval(&c->ref, nn, ref);
            for (k = 0; k < 3; k++) {
                double got = (px >> (16 - 8 * k)) & 0xff;

                worst = fmax(worst, fabs(got - ref[k]));
                ref_max = fmax(ref_max, ref[k]);
                got_max = fmax(got_max, got);
                if (bw) {
                    *over = fmax(*over, fabs(got - ref[k]) - bw_bound(c, nn, cn));
                }
            }
        }
    }
    *peak_loss = ref_max - got_max;
    return worst;
}

static double
tri_error(const struct case_ *c, const struct shade_vertex v[3], double *peak_loss, int cov_slack)
{
    double over;

    return tri_error_over(c, v, peak_loss, cov_slack, &over);
}

/*
 * The Gouraud family's bound (gouraud; highlight: Gouraud between exactly lit points of the
 * triangle): each pixel is a convex combination of lit points of the triangle, so its error is
 * at most the range of the model over the triangle, channel by channel, plus 1 level (8-bit
 * vertex colours, the output rounding). The range is sampled on a barycentric grid of 1/64
 * (vertices and edges included). A random 40 px triangle at n = 1000 may hold the whole lobe:
 * the bound is then ~130 levels, what Gouraud legitimately loses (no max-error claim: its claim
 * is the peak, test_peak_loss). lo, hi: the model's least and largest level per channel.
 */
static void
model_range(const struct case_ *c, const struct shade_vertex v[3], double lo[3], double hi[3])
{
    int a, b, k, q;

    for (k = 0; k < 3; k++) {
        lo[k] = 1e9;
        hi[k] = -1e9;
    }
    for (a = 0; a <= 64; a++) {
        for (b = 0; a + b <= 64; b++) {
            double w[3] = {a / 64.0, b / 64.0, (64 - a - b) / 64.0}, nn[3] = {0, 0, 0}, ref[3];

            for (q = 0; q < 3; q++) {
                for (k = 0; k < 3; k++) {
                    nn[k] += w[q] * v[q].n[k];
                }
            }
            refmodel_eval(&c->ref, nn, ref);
            for (k = 0; k < 3; k++) {
                lo[k] = fmin(lo[k], ref[k]);
                hi[k] = fmax(hi[k], ref[k]);
            }
        }
    }
}

static void
test_methods(void)
{
    static const double ns[] = {10, 100, 1000};
    /* max abs error bounds (levels) per method and n; NAN: the bound is per pixel or per
     * triangle, from the method's error analysis: bishop-weimer its Taylor remainder (bw_bound),
     * gouraud and highlight the model's range over the triangle (model_range) */
    static const struct {
        enum shade_method m;
        double bound[3];
    } cases[] = {
        {SHADE_PHONG, {1.0, 1.0, 1.0}},
        {SHADE_SEGMENTS, {1.0, 1.0, 1.0}},
        {SHADE_SLERP, {1.0, 1.5, 2.0}},
        {SHADE_BISECTION, {1.5, 1.5, 1.5}},
        {SHADE_ADAPTIVE, {1.0, 1.0, 1.0}},
        {SHADE_BISHOP_WEIMER, {NAN, NAN, NAN}},
        {SHADE_HIGHLIGHT, {NAN, NAN, NAN}},
        {SHADE_GOURAUD, {NAN, NAN, NAN}},
    };
    unsigned ci;
    int ni, t;

    for (ci = 0; ci < sizeof(cases) / sizeof(cases[0]); ci++) {
        for (ni = 0; ni < 3; ni++) {
            const double bound = cases[ci].bound[ni];
            const int hull = cases[ci].m == SHADE_GOURAUD || cases[ci].m == SHADE_HIGHLIGHT;
            double worst = 0, worst_peak = -999, excess = -999;
            int bad_cov = 0;
            unsigned long evals = 0, cpu = 0;

            for (t = 0; t < 12; t++) {
                struct case_ c;
                struct shade_vertex v[3];
                double l[3] = {-0.3, -0.5, -1}, peak, e, over;

                refmodel_unit(l);
                case_init(&c, ns[ni], l, cases[ci].m);
                random_tri(v, &c, 40, 0.15);
                if (draw(&c, v, 1) != 0) {
                    bad_cov++;
                    continue;
                }
                e = tri_error_over(&c, v, &peak, cases[ci].m == SHADE_HIGHLIGHT ? 3 : 0, &over);
                if (e < 0) {
                    print_tri("coverage error", v, e);
                    bad_cov++;
                    continue;
                }
                if (hull) {
                    double lo[3], hi[3];

                    model_range(&c, v, lo, hi);
                    /* e is the worst channel's: at most the widest channel range + 1 */
                    over = e - fmax(hi[0] - lo[0], fmax(hi[1] - lo[1], hi[2] - lo[2])) - 1.0;
                }
                if (isnan(bound) ? over > 0 : e > bound) {
                    print_tri("over the bound", v, e);
                }
                worst = fmax(worst, e);
                excess = fmax(excess, over);
                worst_peak = fmax(worst_peak, peak);
                evals += c.ctx.total.exact_evals;
                cpu += c.ctx.total.cpu_pixels;
            }
            if (isnan(bound)) {
                CHECK(bad_cov == 0 && excess <= 0,
                       "test_tri_%s_n%g max err %.2f, within its %s bound (worst excess %.2f "
                       "<= 0), peak loss %.2f, exact evals %lu, cpu px %lu (coverage errors %d)",
                       shade_method_name(cases[ci].m), ns[ni], worst,
                       hull ? "model-range" : "Taylor-remainder", excess, worst_peak, evals, cpu,
                       bad_cov);
            } else {
                CHECK(bad_cov == 0 && worst <= bound,
                       "test_tri_%s_n%g max err %.2f <= %.1f levels, peak loss %.2f, exact evals "
                       "%lu, cpu px %lu (coverage errors %d)",
                       shade_method_name(cases[ci].m), ns[ni], worst, bound, worst_peak, evals,
                       cpu, bad_cov);
            }
        }
    }
}

/* The largest angle between two vertex normals of v (rad). */
static double
normal_spread(const struct shade_vertex v[3])
{
    double worst = 0;
    int a, k;

    for (a = 0; a < 3; a++) {
        const struct shade_vertex *p = &v[a], *q = &v[(a + 1) % 3];
        double d = 0, lp = 0, lq = 0;

        for (k = 0; k < 3; k++) {
            d += (double)p->n[k] * q->n[k];
            lp += (double)p->n[k] * p->n[k];
            lq += (double)q->n[k] * q->n[k];
        }
        worst = fmax(worst, acos(fmin(1, d / sqrt(lp * lq))));
    }
    return worst;
}

/*
 * A 60 px triangle whose vertex normals lie 0.2 rad from H, 120 degrees apart around it: the
 * peak is inside, and at n = 1000 the vertices light no highlight ((cos 0.2)^1000 ~ 2e-9), so
 * a vertex-lit Gouraud loses the whole lobe (~127 levels). The premise of the gouraud control.
 */
static void
lobe_inside_tri(const struct case_ *c, struct shade_vertex v[3])
{
    const double *h = c->ref.h;
    double u[3] = {1, 0, 0}, w[3], hu = h[0];
    int k, q;

    for (q = 0; q < 3; q++) {
        u[q] -= hu * h[q];
    }
    refmodel_unit(u);
    w[0] = h[1] * u[2] - h[2] * u[1];
    w[1] = h[2] * u[0] - h[0] * u[2];
    w[2] = h[0] * u[1] - h[1] * u[0];
    for (k = 0; k < 3; k++) {
        double a = 2 * M_PI * k / 3, nn[3];

        v[k].x = (int32_t)llround((FW / 2 + 30 * cos(a)) * 16);
        v[k].y = (int32_t)llround((FH / 2 + 30 * sin(a)) * 16);
        v[k].z = 0;
        for (q = 0; q < 3; q++) {
            nn[q] = cos(0.2) * h[q] + sin(0.2) * (cos(a) * u[q] + sin(a) * w[q]);
        }
        refmodel_unit(nn);
        for (q = 0; q < 3; q++) {
            v[k].n[q] = (int16_t)llround(nn[q] * 16384);
            v[k].rgb[q] = 0;
        }
    }
}

/*
 * docs/METHODS.md 12 goal: highlight and adaptive keep the peak at n = 1000 (<= 2 levels),
 * where plain Gouraud loses more than 100: lobe_inside_tri, then 10 random 60 px triangles
 * with a highlight near (spread 0.25). Highlight forms the specular peak only; a maximum of the
 * diffuse term inside a triangle it interpolates like Gouraud, which loses at most
 * C kd (1 - cos(psi / 2)) <= 255 kd psi^2 / 8 there (psi the widest angle between two vertex
 * normals, docs/METHODS.md 4's skip rule): its bound is 2 levels plus that.
 */
static void
test_peak_loss(void)
{
    static const enum shade_method ms[] = {SHADE_GOURAUD, SHADE_HIGHLIGHT, SHADE_ADAPTIVE};
    unsigned mi;

    for (mi = 0; mi < 3; mi++) {
        double worst_peak = -999, worst_excess = -999;
        int t;

        for (t = -1; t < 10; t++) {
            struct case_ c;
            struct shade_vertex v[3];
            double l[3] = {-0.3, -0.5, -1}, peak, allowed = 2.0;

            refmodel_unit(l);
            case_init(&c, 1000, l, ms[mi]);
            if (t < 0) {
                lobe_inside_tri(&c, v);
            } else {
                random_tri(v, &c, 60, 0.25);
            }
            if (draw(&c, v, 1) != 0 ||
                tri_error(&c, v, &peak, ms[mi] == SHADE_HIGHLIGHT ? 3 : 0) < 0) {
                peak = 999;
            }
            if (ms[mi] == SHADE_HIGHLIGHT) {
                allowed += 255 * c.ref.kd * pow(normal_spread(v), 2) / 8;
            }
            if (ms[mi] != SHADE_GOURAUD && peak > allowed) {
                print_tri("peak lost", v, peak);
            }
            worst_peak = fmax(worst_peak, t < 0 || ms[mi] != SHADE_GOURAUD ? peak : -999);
            worst_excess = fmax(worst_excess, peak - allowed);
        }
        if (ms[mi] == SHADE_GOURAUD) {
            CHECK(worst_peak > 100,
                  "test_tri_gouraud_loses_the_n1000_peak (%.1f > 100 levels, lobe_inside_tri)",
                  worst_peak);
        } else {
            CHECK(worst_excess <= 0,
                  "test_tri_%s_keeps_the_n1000_peak (loss %.2f, over its bound by %.2f <= 0)",
                  shade_method_name(ms[mi]), worst_peak, worst_excess);
        }
    }
}

/* gouraud (TRI, the rasterizer interpolates) == gouraud-sw (CPU PIXELS), bit for bit; also flat
 * and vertex reproduce their definition. */
static void
test_gouraud_sw_identical(void)
{
    struct shade_vertex v[3 * 20];
    struct case_ c;
    uint32_t crc_hw, crc_sw;
    double l[3] = {0.2, -0.4, -1};
    int i;

    refmodel_unit(l);
    case_init(&c, 30, l, SHADE_GOURAUD);
    for (i = 0; i < 20; i++) {
        random_tri(&v[3 * i], &c, 50, 0.4);
    }
    draw(&c, v, 20);
    crc_hw = rtest_crc(R.fb, FW * FH * 4);
    c.ctx.method = SHADE_GOURAUD_SW;
    draw(&c, v, 20);
    crc_sw = rtest_crc(R.fb, FW * FH * 4);
    CHECK(crc_hw == crc_sw && c.ctx.total.cpu_pixels > 0,
           "test_tri_gouraud_sw_equals_gouraud_bit_for_bit (crc %08x / %08x)", crc_hw, crc_sw);
    /* vertex: exactly the rasterizer's Gouraud of the raw vertex colours */
    c.ctx.method = SHADE_VERTEX;
    draw(&c, v, 20);
    crc_sw = rtest_crc(R.fb, FW * FH * 4);
    {
        int err = rtest_clear(&R, SENTINEL);

        for (i = 0; i < 20 && err >= 0; i++) {
            struct setup_vertex sv[3];
            int k;

            for (k = 0; k < 3; k++) {
                const struct shade_vertex *q = &v[3 * i + k];

                sv[k] =
                    (struct setup_vertex){q->x, q->y, q->z >> 8, q->rgb[0], q->rgb[1], q->rgb[2]};
            }
            err = setup_draw(&R.dev, sv, &R.cfg);
        }
        if (err >= 0) {
            err = rast_kick(&R.dev);
        }
        if (err >= 0) {
            err = rast_finish(&R.dev);
        }
        crc_hw = err < 0 ? 0 : rtest_crc(R.fb, FW * FH * 4);
    }
    CHECK(crc_hw == crc_sw, "test_tri_vertex_is_gouraud_of_vertex_colours (crc %08x / %08x)",
           crc_hw, crc_sw);
    /* flat: one colour over the whole triangle (the first of them that covers a pixel centre:
     * a random 50 px triangle may be a sliver between the centres) */
    c.ctx.method = SHADE_FLAT;
    {
        uint32_t first = SENTINEL;
        int same = 1, n = 0, t;

        for (t = 0; t < 20 && n == 0; t++) {
            draw(&c, &v[3 * t], 1);
            for (i = 0; i < FW * FH; i++) {
                if (R.fb[i] != SENTINEL) {
                    first = first == SENTINEL ? R.fb[i] : first;
                    same &= R.fb[i] == first;
                    n++;
                }
            }
        }
        CHECK(same && n > 0 && c.ctx.last.exact_evals == 1,
               "test_tri_flat_one_colour_one_evaluation (%d px)", n);
    }
}

/* H15: H = normalize(N_A + N_B) on a shared edge: both triangles split it at the same point,
 * no crack (every covered pixel written, nothing else). H14: N_A = H, no interior split. */
static void
test_highlight_shared_edge(void)
{
    struct case_ c;
    struct shade_vertex v[6];
    double l[3] = {0, 0, -1}, na[3], nb[3];
    struct setup_vertex s1[3], s2[3];
    int i, j, k, holes = 0, extra = 0;
    unsigned pieces = 0;

    case_init(&c, 1000, l, SHADE_HIGHLIGHT);
    /* H = (0, 0, -1); N_A and N_B symmetric about it */
    na[0] = sin(0.08);
    na[1] = 0;
    na[2] = -cos(0.08);
    nb[0] = -sin(0.08);
    nb[1] = 0;
    nb[2] = -cos(0.08);
    {
        const int32_t xy[4][2] = {
            {20 * 16, 10 * 16}, {140 * 16, 100 * 16}, {130 * 16, 15 * 16}, {25 * 16, 110 * 16}};
        const double *nn[4] = {na, nb, na, nb};
        const int tri_idx[6] = {0, 1, 2, 1, 0, 3}; /* edge 0-1 shared, opposite order */

        for (i = 0; i < 6; i++) {
            const int q = tri_idx[i];

            v[i].x = xy[q][0];
            v[i].y = xy[q][1];
            v[i].z = 0;
            for (k = 0; k < 3; k++) {
                v[i].n[k] = (int16_t)llround(nn[q][k] * 16384);
                v[i].rgb[k] = 0;
            }
        }
    }
    rtest_clear(&R, SENTINEL);
    for (i = 0; i < 2; i++) {
        shade_triangle(&c.ctx, &c.m, &v[3 * i], &R.dev, &R.cfg);
        pieces += c.ctx.last.pieces;
    }
    if (rast_kick(&R.dev) < 0 || rast_finish(&R.dev) < 0) {
        holes = -1;
    }
    for (k = 0; k < 3; k++) {
        s1[k] = (struct setup_vertex){v[k].x, v[k].y, 0, 0, 0, 0};
        s2[k] = (struct setup_vertex){v[3 + k].x, v[3 + k].y, 0, 0, 0, 0};
    }
    for (j = 0; j < FH; j++) {
        for (i = 0; i < FW; i++) {
            int cov = rtest_ref_covered(s1, i, j) || rtest_ref_covered(s2, i, j);

            holes += cov && R.fb[j * FW + i] == SENTINEL;
            extra += !cov && R.fb[j * FW + i] != SENTINEL;
        }
    }
    /* each triangle has two na-nb edges, each split at its middle: 3 pieces each, or 5 when
     * its brightest pixel next to the split becomes a fan centre (highlight.c) */
    CHECK(pieces >= 6 && pieces <= 10 && holes == 0 && extra == 0,
           "test_tri_highlight_h15_shared_edge_split_identically (%u pieces, %d holes, %d extra)",
           pieces, holes, extra);
    /* H14: a vertex normal equal to H: t = 0 on its edges, and the other two normals lie on one
     * side (0.08 and 0.16 rad away along x): no split at all */
    for (k = 0; k < 3; k++) {
        v[0].n[k] = (int16_t)(k == 2 ? -16384 : 0);
    }
    v[1].n[0] = (int16_t)llround(sin(0.08) * 16384);
    v[1].n[1] = 0;
    v[1].n[2] = (int16_t)llround(-cos(0.08) * 16384);
    v[2].n[0] = (int16_t)llround(sin(0.16) * 16384);
    v[2].n[1] = 0;
    v[2].n[2] = (int16_t)llround(-cos(0.16) * 16384);
    (void)rtest_clear(&R, SENTINEL);
    (void)shade_triangle(&c.ctx, &c.m, v, &R.dev, &R.cfg);
    CHECK(c.ctx.last.pieces == 1 && c.ctx.last.method == SHADE_HIGHLIGHT,
           "test_tri_highlight_h14_vertex_at_h_no_split (%u pieces)", c.ctx.last.pieces);
}

/* H1: zero area is culled; bad ids are refused. Names round-trip. */
static void
test_edges_and_names(void)
{
    struct case_ c;
    struct shade_vertex v[3] = {{160, 160, 0, {0, 0, -16384}, {0}},
                                {320, 320, 0, {0, 0, -16384}, {0}},
                                {480, 480, 0, {0, 0, -16384}, {0}}};
    double l[3] = {0, 0, -1};
    int m, ok = 1;

    case_init(&c, 10, l, SHADE_PHONG);
    CHECK(shade_triangle(&c.ctx, &c.m, v, &R.dev, &R.cfg) == 0 && c.ctx.last.culled,
           "test_tri_h1_collinear_is_culled");
    c.ctx.method = (enum shade_method)99;
    CHECK(shade_triangle(&c.ctx, &c.m, v, &R.dev, &R.cfg) == -EINVAL,
           "test_tri_bad_method_einval");
    for (m = 0; m < SHADE_METHOD_COUNT; m++) {
        ok &= shade_method_from_name(shade_method_name(m)) == m;
    }
    for (m = 0; m < SHADE_BRDF_COUNT; m++) {
        ok &= shade_brdf_from_name(shade_brdf_name(m)) == m;
    }
    ok &=
        shade_method_from_name("Phong") == -EINVAL && shade_method_name(SHADE_METHOD_COUNT) == NULL;
    ok &= strcmp(shade_method_name(SHADE_GOURAUD_SW), "gouraud-sw") == 0 &&
          strcmp(shade_brdf_name(SHADE_BRDF_SCHLICK_MOD), "schlick-mod") == 0;
    CHECK(ok, "test_tri_names_round_trip");
}

/* The early reject (setup_draws_nothing in shade_triangle): a back face under SETUP_CULL_BACK,
 * a zero-area triangle and a sliver whose bbox holds one pixel centre it does not cover are
 * dropped by every method but the Gouraud family with nothing queued and no lighting evaluated;
 * the same triangles with the other facing / a covered centre are drawn. */
static void
test_early_reject(void)
{
    /* front (D < 0) and its back face (v1, v2 swapped), ~10 px */
    static const struct shade_vertex front[3] = {{160, 160, 0, {0, 0, -16384}, {0}},
                                                 {160, 320, 0, {0, 0, -16384}, {0}},
                                                 {320, 160, 0, {0, 0, -16384}, {0}}};
    /* bbox = pixel (2, 2), centre (40, 40) subpixels; covers y in [40.5, 41] at x = 40 */
    static const struct shade_vertex sliver[3] = {{33, 34, 0, {0, 0, -16384}, {0}},
                                                  {47, 48, 0, {0, 0, -16384}, {0}},
                                                  {47, 47, 0, {0, 0, -16384}, {0}}};
    static const struct shade_vertex line[3] = {{160, 160, 0, {0, 0, -16384}, {0}},
                                                {320, 320, 0, {0, 0, -16384}, {0}},
                                                {400, 400, 0, {0, 0, -16384}, {0}}};
    struct setup_cfg back = R.cfg;
    struct shade_vertex bf[3] = {front[0], front[2], front[1]};
    struct shade_vertex hit[3] = {sliver[0], sliver[1], sliver[2]};
    double l[3] = {0, 0, -1};
    int m, ok_rej = 1, ok_draw = 1;

    back.cull = SETUP_CULL_BACK;
    hit[2].y = 44; /* widened to y in [39, 41] at x = 40: the centre is covered */
    for (m = 0; m < SHADE_METHOD_COUNT; m++) {
        const struct {
            const struct shade_vertex *v;
            const struct setup_cfg *cfg;
        } rej[3] = {{bf, &back}, {line, &R.cfg}, {sliver, &R.cfg}},
          drawn[2] = {{front, &back}, {hit, &R.cfg}};
        struct case_ c;
        int k;

        case_init(&c, 10, l, (enum shade_method)m);
        for (k = 0; k < 3; k++) {
            uint32_t tail = R.dev.tail;

            if (m == SHADE_VERTEX || m == SHADE_FLAT || m == SHADE_GOURAUD) {
                break; /* they light their vertices before setup_draw culls */
            }
            int err = shade_triangle(&c.ctx, &c.m, rej[k].v, &R.dev, rej[k].cfg);

            if (err != 0 || !c.ctx.last.culled || c.ctx.last.exact_evals != 0 ||
                R.dev.tail != tail) {
                printf("# %s: case %d not rejected early (err %d culled %d evals %u)\n",
                       shade_method_name(m), k, err, c.ctx.last.culled, c.ctx.last.exact_evals);
                ok_rej = 0;
            }
        }
        for (k = 0; k < 2; k++) {
            uint32_t tail = R.dev.tail;
            int err = shade_triangle(&c.ctx, &c.m, drawn[k].v, &R.dev, drawn[k].cfg);

            if (err != 0 || c.ctx.last.culled || R.dev.tail == tail) {
                printf("# %s: case %d not drawn (err %d)\n", shade_method_name(m), k, err);
                ok_draw = 0;
            }
        }
        CHECK(rast_finish(&R.dev) == 0, "test_tri_early_reject_finish (%s)", shade_method_name(m));
    }
    CHECK(ok_rej, "test_tri_early_reject_culled_and_no_centre_queue_nothing");
    CHECK(ok_draw, "test_tri_early_reject_keeps_front_faces_and_covered_centres");
}

/* H2 / H19: the sliver (0, 0), (2000, 1), (1000, 0.5 + 1/16) with vertex intensities 0, 255, 0:
 * huge gradients, wrapping Q8.16 accumulators; gouraud-sw equals the rasterizer's gouraud bit
 * for bit and each covered pixel is hit once (the coverage reference). H11: normal spread
 * > 90 degrees makes the adaptive plan use phong. H17: normals facing away from the light give
 * the ambient term, never a negative or wrapped value. */
/* The adaptive plan across the terminator: small-spread normals around N.L = 0 (light from
 * the side) have Gouraud's diffuse bound below delta, but max(0, N.L) kinks there (~6 levels
 * lost by the old plan on the bench's torus). Bound: 1.0 level. */
static void
test_adaptive_terminator(void)
{
    struct case_ c;
    const double l[3] = {1, 0, 0};
    double worst = 0, pl;
    int i, k, q, gouraud = 0;

    for (i = 0; i < 40; i++) {
        struct shade_vertex t[3];

        case_init(&c, 1000, l, SHADE_ADAPTIVE); /* n = 1000: the highlight (45 deg) is away */
        random_tri(t, &c, 30, 0);
        for (k = 0; k < 3; k++) {
            double nn[3] = {rng_uniform(&G, -0.06, 0.06), rng_uniform(&G, -0.06, 0.06), -1};

            refmodel_unit(nn);
            for (q = 0; q < 3; q++) {
                t[k].n[q] = (int16_t)llround(nn[q] * 16384);
            }
        }
        if (draw(&c, t, 1) != 0) {
            worst = 1e9;
            break;
        }
        gouraud += c.ctx.last.method == SHADE_GOURAUD;
        pl = tri_error(&c, t, &pl, 0);
        worst = fmax(worst, pl < 0 ? 1e9 : pl);
    }
    CHECK(worst <= 1.0,
           "test_tri_adaptive_terminator max err %.2f <= 1.0 levels (gouraud on %d of 40, the "
           "one-sided ones; the plan without the terminator test: 3.00)",
           worst, gouraud);
}

/*
 * Reduced from the random triangles (tests/target/rng.h seeds 0x5ade0005 + TEST_SEED):
 * bishop-weimer on a 1.3 px^2 sliver (TEST_SEED=2) whose centroid's pixel centre lies outside it,
 * where the plane of N extrapolates far past the vertex normals: 15.04 levels at n = 100 with
 * the expansion there, 0.43 at the centroid (firmware/shade/bishop_weimer.c); phong's 1.0 is the
 * bound (the Taylor remainder over this spread is below 0.5 level). highlight on a triangle with
 * a near-vertical edge whose end is a pixel centre (TEST_SEED=24): every split point's sliver
 * holds that end, and the nearest lattice point moved the 9 centres of the column beside the
 * edge into the triangle (firmware/shade/highlight.c split_xy); now coverage is exact.
 * highlight at n = 1000 on two slivers of test_peak_loss (TEST_SEED=0..63): the peak pixel
 * searched only within +-1.5 px of the peak point lost 57.8 and 38.8 levels
 * (firmware/shade/highlight.c peak_pixel).
 */
static void
test_reduced_cases(void)
{
    static const struct shade_vertex sliver[3] = {
        {1372, 169, 579123712, {-2080, -3463, -15878}, {0}},
        {1308, 315, 329907968, {-1056, -2339, -16182}, {0}},
        {1395, 127, 73325312, {-3604, -5363, -15056}, {0}}};
    static const struct shade_vertex column[3] = {
        {697, 696, 1778227456, {-2068, -3862, -15787}, {0}},
        {360, 616, 2562947584, {-2433, -2217, -16050}, {0}},
        {361, 302, 2836734976, {-3503, -4380, -15394}, {0}}};
    /* highlight at n = 1000 on slivers across a steep field: the peak inside (interior case)
     * and just beyond an edge (edge case); the brightest covered centre lies 2-4 px from the
     * peak point along the sliver */
    static const struct shade_vertex inner[3] = {
        {1125, 1570, 880989696, {-1342, 451, -16323}, {0}},
        {1623, 966, 1501881344, {1795, -4535, -15641}, {0}},
        {966, 1753, 2447480832, {-5515, -3993, -14902}, {0}}};
    static const struct shade_vertex beside[3] = {
        {1588, 859, 1641865472, {-6198, -5216, -14241}, {0}},
        {1463, 1207, 3328428800, {-1021, -3216, -16033}, {0}},
        {1762, 514, 1577117696, {824, -5747, -15321}, {0}}};
    struct case_ c;
    double l[3] = {-0.3, -0.5, -1}, peak, peak2, e, over;

    refmodel_unit(l);
    case_init(&c, 1000, l, SHADE_HIGHLIGHT);
    e = draw(&c, inner, 1) != 0 ? -1 : tri_error(&c, inner, &peak, 3);
    e = e < 0 || draw(&c, beside, 1) != 0 ? -1 : tri_error(&c, beside, &peak2, 3);
    CHECK(e >= 0 && peak <= 2.0 && peak2 <= 2.0,
          "test_tri_highlight_sliver_keeps_its_peak (peak loss %.2f and %.2f <= 2 levels)", peak,
          peak2);
    case_init(&c, 100, l, SHADE_BISHOP_WEIMER);
    e = draw(&c, sliver, 1) != 0 ? -1 : tri_error_over(&c, sliver, &peak, 0, &over);
    CHECK(e >= 0 && e <= 1.0 && over <= 0 && c.ctx.last.method == SHADE_BISHOP_WEIMER,
          "test_tri_bw_sliver_expands_at_the_centroid (max err %.2f <= 1.0 levels, over its "
          "Taylor bound by %.2f <= 0)",
          e, over);
    case_init(&c, 100, l, SHADE_HIGHLIGHT);
    e = draw(&c, column, 1) != 0 ? -1 : tri_error(&c, column, &peak, 0);
    CHECK(e >= 0 && c.ctx.last.pieces > 1,
          "test_tri_highlight_split_keeps_coverage (%u pieces, coverage %s)", c.ctx.last.pieces,
          e >= 0 ? "exact" : "differs");
}

static void
test_hard_cases(void)
{
    static struct rtest wide;
    struct case_ c;
    double l[3] = {0, 0, -1};
    const int16_t away[3] = {0, 0, 16384}, lit[3] = {0, 0, -16384};
    struct shade_vertex v[3] = {
        {0, 0, 0, {0}, {0}}, {2000 * 16, 16, 0, {0}, {0}}, {1000 * 16, 8 + 1, 0, {0}, {0}}};
    uint32_t crc[2];
    int k, m, bad = 0, px = 0;

    case_init(&c, 10, l, SHADE_GOURAUD);
    c.p = (struct shade_material_params){{255, 255, 255}, 0, Q16_ONE, 0, Q16_C(10.0)};
    shade_material_prepare(&c.m, &c.p);
    for (k = 0; k < 3; k++) {
        memcpy(v[0].n, away, sizeof(away));
        memcpy(v[1].n, lit, sizeof(lit));
        memcpy(v[2].n, away, sizeof(away));
    }
    if (rtest_open(&wide, 2048, 4, 1u << 14) != 0) {
        CHECK(0, "rtest_open 2048x4");
        return;
    }
    for (m = 0; m < 2; m++) {
        int err = rtest_clear(&wide, SENTINEL);

        c.ctx.method = m == 0 ? SHADE_GOURAUD : SHADE_GOURAUD_SW;
        if (err >= 0) {
            err = shade_triangle(&c.ctx, &c.m, v, &wide.dev, &wide.cfg);
        }
        if (err >= 0) {
            err = rast_kick(&wide.dev);
        }
        if (err >= 0) {
            err = rast_finish(&wide.dev);
        }
        crc[m] = err < 0 ? (uint32_t)m : rtest_crc(wide.fb, 2048 * 4 * 4);
    }
    {
        struct setup_vertex sv[3];
        int i, j;

        for (k = 0; k < 3; k++) {
            sv[k] = (struct setup_vertex){v[k].x, v[k].y, 0, 0, 0, 0};
        }
        for (j = 0; j < 4; j++) {
            for (i = 0; i < 2048; i++) {
                int cov = rtest_ref_covered(sv, i, j);

                px += cov;
                bad += cov != (wide.fb[j * 2048 + i] != SENTINEL);
            }
        }
    }
    CHECK(crc[0] == crc[1] && bad == 0 && px > 100,
           "test_tri_h2_h19_sliver_gouraud_sw_equals_gouraud (%d px, %d coverage mismatches)", px,
           bad);
    (void)rtest_open(&R, FW, FH, 1u << 16);
    /* H11, on a fixed 40 px triangle (a random one may be a sliver of a few centres, which the
     * plan lights centre by centre, H21) */
    {
        struct shade_vertex t[3];
        static const int32_t xy[3][2] = {
            {40 * 16, 30 * 16}, {80 * 16, 38 * 16}, {52 * 16, 70 * 16}};

        case_init(&c, 10, l, SHADE_ADAPTIVE);
        random_tri(t, &c, 40, 0.0);
        for (k = 0; k < 3; k++) {
            t[k].x = xy[k][0];
            t[k].y = xy[k][1];
        }
        t[0].n[0] = 16384;
        t[0].n[1] = 0;
        t[0].n[2] = 0;
        t[1].n[0] = -16384;
        t[1].n[1] = 0;
        t[1].n[2] = 0;
        (void)draw(&c, t, 1);
        CHECK(c.ctx.last.method == SHADE_PHONG, "test_tri_h11_spread_over_90_deg_uses_phong (%s)",
               shade_method_name(c.ctx.last.method));
    }
    /* H17 */
    {
        struct shade_vertex t[3];
        int meth, ok = 1;

        for (meth = 0; meth < SHADE_METHOD_COUNT; meth++) {
            if (meth == SHADE_VERTEX) {
                continue;
            }
            case_init(&c, 10, l, (enum shade_method)meth);
            random_tri(t, &c, 40, 0.0);
            for (k = 0; k < 3; k++) {
                memcpy(t[k].n, away, sizeof(away));
            }
            t[1].n[0] = 3000; /* keep some variation, still facing away */
            (void)draw(&c, t, 1);
            for (k = 0; k < FW * FH; k++) {
                uint32_t q = R.fb[k];

                /* ambient only: C * ka = (23, 20, 16) */
                ok &= q == SENTINEL || q == ((23u << 16) | (20u << 8) | 16u);
            }
        }
        CHECK(ok, "test_tri_h17_facing_away_gives_ambient_only_every_method");
    }
}

int
main(void)
{
    if (rtest_open(&R, FW, FH, 1u << 16) != 0) {
        CHECK(0, "rtest_open");
        return check_done();
    }
    rng_init(&G, "test_tri", 0x5ade0005u);
    test_edges_and_names();
    test_early_reject();
    test_gouraud_sw_identical();
    test_highlight_shared_edge();
    test_methods();
    test_peak_loss();
    test_hard_cases();
    test_reduced_cases();
    test_adaptive_terminator();
    return check_done();
}
