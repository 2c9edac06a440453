/*
 * tests/shade/test_span.c - every span kernel against the double reference (per-pixel
 * renormalized lerp normals, the same integer span inputs), on random spans and on the hard
 * cases H7-H10, H12, H17, H18; and slerp on 2048- and 4096-px spans (the recurrence alone
 * against exact slerp: test_slerp.c). Bounds are stated per check, in levels.
 */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "firmware/shade/span.h"
#include "tests/shade/refmodel.h"
#include "tests/target/check.h"
#include "tests/target/rng.h"

/* The test's random inputs (seeded in main; TEST_SEED varies them). */
static struct rng rng;

typedef void (*span_fn)(struct shade_env *, const struct shade_span_in *, uint8_t *);

static uint8_t out_rgb[3 * SHADE_SPAN_MAX];

struct scene {
    struct shade_material m;
    struct shade_light lt;
    struct refmodel ref;
};

static void
scene_make(struct scene *sc, double n, const double ldir[3])
{
    struct shade_material_params p = {
        {200, 180, 255}, Q16_C(0.1), Q16_C(0.5), Q16_C(0.5), (q16_16_t)llround(n * 65536)};
    int32_t li[3];
    int c;

    for (c = 0; c < 3; c++) {
        li[c] = (int32_t)llround(ldir[c] * (1 << 20));
    }
    shade_material_prepare(&sc->m, &p);
    shade_light_set(&sc->lt, li);
    /* the reference uses the same (quantized) light direction */
    {
        double lq[3] = {li[0], li[1], li[2]};

        refmodel_init(&sc->ref, &p, lq);
    }
}

static void
rand_unit(double v[3])
{
    double z = rng_uniform(&rng, -1, 1), a = rng_uniform(&rng, 0, 2 * M_PI), r = sqrt(1 - z * z);

    v[0] = r * cos(a);
    v[1] = r * sin(a);
    v[2] = z;
}

/* q = p rotated by psi toward a random perpendicular direction */
static void
rotate_away(const double p[3], double psi, double q[3])
{
    double t[3], d;
    int c;

    rand_unit(t);
    d = t[0] * p[0] + t[1] * p[1] + t[2] * p[2];
    for (c = 0; c < 3; c++) {
        t[c] -= d * p[c];
    }
    d = sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
    for (c = 0; c < 3; c++) {
        q[c] = cos(psi) * p[c] + sin(psi) * t[c] / d;
    }
}

static void
span_make(struct shade_span_in *s, const double p[3], const double q[3], int w)
{
    int c;

    s->w = w;
    for (c = 0; c < 3; c++) {
        s->n0[c] = (int32_t)llround(p[c] * 1073741824.0);
        s->dn[c] = w > 1 ? (int32_t)llround((q[c] - p[c]) / (w - 1) * 1073741824.0) : 0;
    }
}

/* Max abs error (levels) of rgb against the reference at the same integer normals. */
static double
err_vs_ref(const struct scene *sc, const struct shade_span_in *s, const uint8_t *rgb)
{
    double worst = 0;
    int j;

    for (j = 0; j < s->w; j++) {
        double nn[3], ref[3];
        int c;

        for (c = 0; c < 3; c++) {
            nn[c] = (double)(int32_t)((uint32_t)s->n0[c] + (uint32_t)s->dn[c] * (uint32_t)j);
        }
        refmodel_eval(&sc->ref, nn, ref);
        for (c = 0; c < 3; c++) {
            worst = fmax(worst, fabs(rgb[3 * j + c] - ref[c]));
        }
    }
    return worst;
}

struct kernel {
    const char *name;
    span_fn fn;
};

static const struct kernel kernels[] = {
    {"phong", span_phong},
    {"duff", span_duff},
    {"slerp", span_slerp},
    {"segments", span_segments},
    {"bisection", span_bisection},
    {"bisection-vec", span_bisection_vec},
};
#define NKERN ((int)(sizeof(kernels) / sizeof(kernels[0])))

/* Random spans: normal spread <= 0.5 rad, highlights present, w <= 300. */
static void
test_random(void)
{
    static const double ns[] = {1, 10, 100, 1000};
    /* max abs error bounds (levels) vs the nlerp reference, table BRDF, per kernel and n */
    static const double bound[NKERN][4] = {
        {1.0, 1.0, 1.0, 1.5}, /* phong: Q1.15 components, 1 Newton step */
        {0.6, 0.6, 0.6, 0.6}, /* duff: exact scalars, one Newton step a pixel */
        {1.0, 1.0, 1.0, 1.0}, /* slerp: pieces sized so slerp stays within 0.35 of nlerp */
        {1.0, 1.0, 1.0, 1.0}, /* segments: delta = 0.5 bound + rounding */
        {1.0, 1.0, 1.0, 1.0}, /* bisection: slerp at dyadic points, segments sized alike */
        {1.0, 1.0, 1.0, 1.0}, /* bisection, vector variant */
    };
    int k, i, t;

    for (k = 0; k < NKERN; k++) {
        for (i = 0; i < 4; i++) {
            double worst = 0;
            unsigned long evals = 0, px = 0;

            for (t = 0; t < 150; t++) {
                struct scene sc;
                struct shade_env env;
                struct shade_span_in s;
                double l[3], p[3], q[3], hv[3];
                int w = 1 + (int)(rng_next(&rng) % 300);

                rand_unit(l);
                l[2] = -fabs(l[2]) - 0.3;
                scene_make(&sc, ns[i], l);
                for (int c = 0; c < 3; c++) {
                    hv[c] = sc.lt.h[c] / 1073741824.0;
                }
                rotate_away(hv, rng_uniform(&rng, 0, 0.3), p);
                rotate_away(p, rng_uniform(&rng, 0, 0.5), q);
                span_make(&s, p, q, w);
                env = (struct shade_env){&sc.m, SHADE_BRDF_TABLE, &sc.lt, 1 << 15, 0};
                kernels[k].fn(&env, &s, out_rgb);
                worst = fmax(worst, err_vs_ref(&sc, &s, out_rgb));
                evals += env.exact_evals;
                px += (unsigned long)w;
            }
            CHECK(worst <= bound[k][i],
                   "test_span_%s_random_n%g max err %.3f <= %.2f levels "
                   "(exact evals %.1f %%)",
                   kernels[k].name, ns[i], worst, bound[k][i], 100.0 * evals / px);
        }
    }
}

/* H8: long spans, psi = 0.1, 1.0, 2.0 rad; slerp against the reference (renormalized lerp:
 * slerp's pieces between exact normals follow it). The recurrence alone against exact slerp,
 * and psi up to 3.1, n = 1: tests/shade/test_slerp.c. */
static void
test_long(void)
{
    static const int ws[] = {2048, 4096};
    static const double psis[] = {0.1, 1.0, 2.0};
    static const double ns[] = {10, 100, 1000};
    int a, b, i;

    for (a = 0; a < 2; a++) {
        double worst = 0, worst_seam = 0;

        for (b = 0; b < 3; b++) {
            for (i = 0; i < 3; i++) {
                struct scene sc;
                struct shade_env env;
                struct shade_span_in s;
                double l[3] = {-0.3, -0.4, -1}, p[3], q[3], hv[3];
                double nb[3], ref[3];

                scene_make(&sc, ns[i], l);
                for (int c = 0; c < 3; c++) {
                    hv[c] = sc.lt.h[c] / 1073741824.0;
                }
                rotate_away(hv, psis[b] / 2 * rng_uniform(&rng, 0.2, 1), p);
                rotate_away(p, psis[b], q);
                span_make(&s, p, q, ws[a]);
                env = (struct shade_env){&sc.m, SHADE_BRDF_EXACT, &sc.lt, 1 << 15, 0};
                span_slerp(&env, &s, out_rgb);
                worst = fmax(worst, err_vs_ref(&sc, &s, out_rgb));
                /* seam: the last pixel against the exact model at the end normal */
                for (int c = 0; c < 3; c++) {
                    nb[c] = (double)(int32_t)((uint32_t)s.n0[c] +
                                              (uint32_t)s.dn[c] * (uint32_t)(ws[a] - 1));
                }
                refmodel_eval(&sc.ref, nb, ref);
                for (int c = 0; c < 3; c++) {
                    worst_seam = fmax(worst_seam, fabs(out_rgb[3 * (ws[a] - 1) + c] - ref[c]));
                }
            }
        }
        /* bytes against exact values: 0.5 is the output rounding, the rest the recurrence */
        CHECK(worst <= 1.0,
               "test_span_slerp_long_w%d max err vs the reference %.3f "
               "<= 1.0 levels (0.5 output rounding + 0.5)",
               ws[a], worst);
        CHECK(worst_seam <= 0.51, "test_span_slerp_w%d_last_pixel_exact (seam %.3f <= 0.51)",
               ws[a], worst_seam);
    }
}

/* H9 (nearly parallel), H10 (nearly antiparallel), H7 (w = 1..3) for every kernel. */
static void
test_hard(void)
{
    static const double par[] = {1e-2, 1e-4, 1e-6};
    static const double anti[] = {M_PI - 1e-2, M_PI - 1e-4};
    int k, i;

    for (k = 0; k < NKERN; k++) {
        double worst = 0;
        int ok_anti = 1;

        for (i = 0; i < 3; i++) {
            struct scene sc;
            struct shade_env env;
            struct shade_span_in s;
            double l[3] = {0.2, -0.3, -1}, p[3], q[3], hv[3];

            scene_make(&sc, 1000, l);
            for (int c = 0; c < 3; c++) {
                hv[c] = sc.lt.h[c] / 1073741824.0;
            }
            rotate_away(hv, 0.01, p);
            rotate_away(p, par[i], q);
            span_make(&s, p, q, 200);
            env = (struct shade_env){&sc.m, SHADE_BRDF_EXACT, &sc.lt, 1 << 15, 0};
            kernels[k].fn(&env, &s, out_rgb);
            worst = fmax(worst, err_vs_ref(&sc, &s, out_rgb));
        }
        CHECK(worst <= 1.0, "test_span_%s_h9_parallel_normals max err %.3f <= 1.0 levels (n=1000)",
               kernels[k].name, worst);
        for (i = 0; i < 2; i++) {
            struct scene sc;
            struct shade_env env;
            struct shade_span_in s;
            double l[3] = {0.2, -0.3, -1}, p[3], q[3];

            scene_make(&sc, 10, l);
            rand_unit(p);
            rotate_away(p, anti[i], q);
            span_make(&s, p, q, 101);
            env = (struct shade_env){&sc.m, SHADE_BRDF_TABLE, &sc.lt, 1 << 15, 0};
            memset(out_rgb, 0xa5, sizeof(out_rgb));
            kernels[k].fn(&env, &s, out_rgb);
            /* finite output and nothing written past the span (no division by |N| ~ 0) */
            ok_anti &= out_rgb[3 * 101] == 0xa5;
        }
        CHECK(ok_anti, "test_span_%s_h10_antiparallel_no_overrun", kernels[k].name);
        {
            double w_worst = 0;
            int w;

            for (w = 1; w <= 3; w++) {
                struct scene sc;
                struct shade_env env;
                struct shade_span_in s;
                double l[3] = {0.2, -0.3, -1}, p[3], q[3];

                scene_make(&sc, 10, l);
                rand_unit(p);
                p[2] = -fabs(p[2]);
                rotate_away(p, 0.3, q);
                span_make(&s, p, q, w);
                env = (struct shade_env){&sc.m, SHADE_BRDF_TABLE, &sc.lt, 1 << 15, 0};
                memset(out_rgb, 0xa5, sizeof(out_rgb));
                kernels[k].fn(&env, &s, out_rgb);
                w_worst = fmax(w_worst, err_vs_ref(&sc, &s, out_rgb));
                w_worst = out_rgb[3 * w] == 0xa5 ? w_worst : 999;
            }
            CHECK(w_worst <= 0.6, "test_span_%s_h7_short_spans_w1_to_3 err %.3f <= 0.6",
                   kernels[k].name, w_worst);
        }
    }
}

/* H18: the terminator (N.L from +0.8 to -0.2) inside a segments span. */
static void
test_terminator(void)
{
    struct scene sc;
    struct shade_env env;
    struct shade_span_in s;
    double l[3] = {0, 0, -1}, p[3], q[3];

    scene_make(&sc, 10, l);
    p[0] = 0.6;
    p[1] = 0;
    p[2] = -0.8;
    q[0] = 0.9798;
    q[1] = 0;
    q[2] = 0.2;
    span_make(&s, p, q, 257);
    env = (struct shade_env){&sc.m, SHADE_BRDF_TABLE, &sc.lt, 1 << 15, 0};
    span_segments(&env, &s, out_rgb);
    CHECK(err_vs_ref(&sc, &s, out_rgb) <= 1.0, "test_span_segments_h18_terminator err %.3f <= 1.0",
           err_vs_ref(&sc, &s, out_rgb));
}

int
main(void)
{
    rng_init(&rng, "test_shade_span", 0x5ade0002);
    test_random();
    test_long();
    test_hard();
    test_terminator();
    return check_done();
}
