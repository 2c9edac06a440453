/*
 * tests/shade/test_slerp.c - slerp and bisection (firmware/shade/slerp.c, bisection.c) against
 * the double reference (renormalized lerp normals, docs/METHODS.md 15) on the long spans of H8
 * (2048 and 4096 px, psi up to near pi, n = 1, 10, 100, 1000) and across the terminator (H17:
 * N.L from +0.8 to -0.2); and the Chebyshev recurrence alone against exact double slerp.
 * Bounds in 8-bit levels, stated per check; 0.5 of each is the output rounding.
 */
#include <math.h>
#include <stdio.h>

#include "firmware/shade/span.h"
#include "tests/shade/refmodel.h"
#include "tests/target/check.h"

static uint8_t px[3 * SHADE_SPAN_MAX];

/* material, light (toward (lx, ly, -1)) and the matching double model */
struct rig {
    struct shade_material mat;
    struct shade_light light;
    struct refmodel model;
};

static void
rig_init(struct rig *r, double n, double lx, double ly)
{
    struct shade_material_params mp = {
        {200, 150, 90}, Q16_C(0.1), Q16_C(0.4), Q16_C(0.5), (q16_16_t)llround(n * 65536)};
    int32_t dir[3] = {(int32_t)llround(lx * 65536), (int32_t)llround(ly * 65536), -65536};
    double dq[3] = {dir[0], dir[1], dir[2]};

    shade_material_prepare(&r->mat, &mp);
    shade_light_set(&r->light, dir);
    refmodel_init(&r->model, &mp, dq);
}

/* unit vector at angle a (rad) from h, in the plane of h and the unit axis t (t . h = 0) */
static void
on_circle(const double h[3], const double t[3], double a, double out[3])
{
    for (int c = 0; c < 3; c++) {
        out[c] = cos(a) * h[c] + sin(a) * t[c];
    }
}

/* an axis perpendicular to h, turned by rot about h */
static void
axis_perp(const double h[3], double rot, double t[3])
{
    double u[3] = {h[1], -h[0], 0}, v[3], l = sqrt(h[0] * h[0] + h[1] * h[1]);

    if (l < 1e-9) {
        u[0] = 1;
        u[1] = 0;
        l = 1;
    }
    for (int c = 0; c < 3; c++) {
        u[c] /= l;
    }
    v[0] = h[1] * u[2] - h[2] * u[1];
    v[1] = h[2] * u[0] - h[0] * u[2];
    v[2] = h[0] * u[1] - h[1] * u[0];
    for (int c = 0; c < 3; c++) {
        t[c] = cos(rot) * u[c] + sin(rot) * v[c];
    }
}

/* the span whose integer lerp runs from a (pixel 0) to b (pixel w - 1) */
static struct shade_span_in
span_from(const double a[3], const double b[3], int w)
{
    struct shade_span_in s;

    s.w = w;
    for (int c = 0; c < 3; c++) {
        s.n0[c] = (int32_t)llround(a[c] * 1073741824.0);
        s.dn[c] = (int32_t)llround((b[c] - a[c]) * 1073741824.0 / (w - 1));
    }
    return s;
}

/* worst |out - reference| over the span, the reference at the same integer lerp normals */
static double
worst_vs_nlerp(const struct rig *r, const struct shade_span_in *s, const uint8_t *rgb)
{
    double worst = 0;

    for (int j = 0; j < s->w; j++) {
        double n[3], ref[3];

        for (int c = 0; c < 3; c++) {
            n[c] = (double)(int32_t)((uint32_t)s->n0[c] + (uint32_t)s->dn[c] * (uint32_t)j);
        }
        refmodel_eval(&r->model, n, ref);
        for (int c = 0; c < 3; c++) {
            double e = fabs(rgb[3 * j + c] - ref[c]);

            worst = e > worst ? e : worst;
        }
    }
    return worst;
}

typedef void (*kernel_fn)(struct shade_env *, const struct shade_span_in *, uint8_t *);

static const struct {
    const char *name;
    kernel_fn fn;
} kern[] = {{"slerp", span_slerp}, {"bisection", span_bisection}};

/* H8: 2048- and 4096-px spans, psi from 0.1 to near pi, the highlight inside or beside. */
static void
test_long_spans(void)
{
    static const double ns[] = {1, 10, 100, 1000};
    static const double psis[] = {0.1, 1.0, 2.0, 3.0, 3.1};
    static const int ws[] = {2048, 4096};

    for (unsigned k = 0; k < sizeof(kern) / sizeof(kern[0]); k++) {
        for (unsigned i = 0; i < 4; i++) {
            double worst = 0;
            unsigned long evals = 0, pixels = 0;

            for (unsigned a = 0; a < 2; a++) {
                for (unsigned b = 0; b < 5; b++) {
                    for (int place = 0; place < 3; place++) {
                        struct rig r;
                        double h[3], t[3], na[3], nb[3];
                        /* the highlight at the middle, a quarter in, or just outside */
                        double off = psis[b] * (place == 0 ? 0.5 : place == 1 ? 0.25 : -0.05);
                        struct shade_env env;
                        struct shade_span_in s;

                        rig_init(&r, ns[i], -0.5 + 0.3 * place, -0.5);
                        for (int c = 0; c < 3; c++) {
                            h[c] = r.light.h[c] / 1073741824.0;
                        }
                        axis_perp(h, 0.7 * place + 0.3 * b, t);
                        on_circle(h, t, -off, na);
                        on_circle(h, t, psis[b] - off, nb);
                        s = span_from(na, nb, ws[a]);
                        env = (struct shade_env){&r.mat, SHADE_BRDF_TABLE, &r.light, 1 << 15, 0};
                        kern[k].fn(&env, &s, px);
                        worst = fmax(worst, worst_vs_nlerp(&r, &s, px));
                        evals += env.exact_evals;
                        pixels += (unsigned long)ws[a];
                    }
                }
            }
            CHECK(worst <= 1.0,
                   "test_slerp_h08_%s_n%g: 2048/4096 px, psi 0.1..3.1, max err %.3f <= 1.0 "
                   "levels vs renormalized lerp (exact evaluations %.2f %%)",
                   kern[k].name, ns[i], worst, 100.0 * evals / pixels);
        }
    }
}

/* H17: N.L from +0.8 to -0.2 along the span (the terminator inside it). */
static void
test_terminator(void)
{
    static const int ws[] = {60, 257, 1024};
    static const double ns[] = {10, 100, 1000};

    for (unsigned k = 0; k < sizeof(kern) / sizeof(kern[0]); k++) {
        double worst = 0;

        for (unsigned i = 0; i < 3; i++) {
            for (unsigned a = 0; a < 3; a++) {
                struct rig r;
                double l[3], t[3], na[3], nb[3];
                struct shade_env env;
                struct shade_span_in s;

                rig_init(&r, ns[i], -1, -1);
                for (int c = 0; c < 3; c++) {
                    l[c] = r.light.l[c] / 1073741824.0;
                }
                axis_perp(l, 0.4 * a, t);
                on_circle(l, t, acos(0.8), na);
                on_circle(l, t, acos(-0.2), nb);
                s = span_from(na, nb, ws[a]);
                env = (struct shade_env){&r.mat, SHADE_BRDF_TABLE, &r.light, 1 << 15, 0};
                kern[k].fn(&env, &s, px);
                worst = fmax(worst, worst_vs_nlerp(&r, &s, px));
            }
        }
        CHECK(worst <= 1.0,
               "test_slerp_h17_%s_terminator: N.L +0.8 .. -0.2, 60/257/1024 px, n = 10/100/1000, "
               "max err %.3f <= 1.0 levels",
               kern[k].name, worst);
    }
}

/* The recurrence alone against exact double slerp: arcs of 256 px with psi up to 0.35 (the
 * longest piece), and 2048- and 4096-px arcs of psi 0.1 .. 3 restarted every 256 px from exact
 * slerp points (as span_slerp restarts from exact normals). */
static void
test_recurrence(void)
{
    static const int ws[] = {256, 2048, 4096};
    static const double psis[4][4] = {{0.001, 0.05, 0.2, 0.35}, {0.1, 1.0, 2.0, 3.0},
                                      {0.1, 1.0, 2.0, 3.0}};
    static const double ns[] = {10, 100, 1000};

    for (unsigned a = 0; a < 3; a++) {
        double worst = 0;

        for (unsigned b = 0; b < 4; b++) {
            for (unsigned i = 0; i < 3; i++) {
                struct rig r;
                double h[3], t[3], psi = psis[a][b];
                struct shade_env env;

                rig_init(&r, ns[i], 0.2, -0.4);
                for (int c = 0; c < 3; c++) {
                    h[c] = r.light.h[c] / 1073741824.0;
                }
                axis_perp(h, 1.1 * b + 0.5 * i, t);
                env = (struct shade_env){&r.mat, SHADE_BRDF_EXACT, &r.light, 1 << 15, 0};
                for (int p0 = 0; p0 < ws[a]; p0 += 256) {
                    double ua[3], ub[3];
                    int32_t ia[3], ib[3];

                    /* the arc from -0.3 psi to 0.7 psi about H; piece ends quantized to Q2.30 */
                    on_circle(h, t, psi * ((double)p0 / ws[a] - 0.3), ua);
                    on_circle(h, t, psi * ((double)(p0 + 256) / ws[a] - 0.3), ub);
                    for (int c = 0; c < 3; c++) {
                        ia[c] = (int32_t)llround(ua[c] * 1073741824.0);
                        ib[c] = (int32_t)llround(ub[c] * 1073741824.0);
                    }
                    span_slerp_arc(&env, ia, ib, 256, px + 3 * p0);
                }
                for (int j = 0; j < ws[a]; j++) {
                    double n[3], ref[3];

                    on_circle(h, t, psi * ((double)j / ws[a] - 0.3), n);
                    refmodel_eval(&r.model, n, ref);
                    for (int c = 0; c < 3; c++) {
                        worst = fmax(worst, fabs(px[3 * j + c] - ref[c]));
                    }
                }
            }
        }
        CHECK(worst <= 0.55,
               "test_slerp_recurrence_w%d: psi %g..%g, n = 10/100/1000, restart every 256 px, "
               "max err vs exact slerp %.3f <= 0.55 levels (0.5 output rounding + 0.05)",
               ws[a], psis[a][0], psis[a][3], worst);
    }
}

int
main(void)
{
    test_long_spans();
    test_terminator();
    test_recurrence();
    return check_done();
}
