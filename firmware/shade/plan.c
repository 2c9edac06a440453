/*
 * firmware/shade/plan.c - adaptive choice of the shading method per triangle (METHODS.md 11).
 *
 * The highlight cap C = {N : N.H >= cos gamma0}, cos gamma0 = 1 - cap_lambda (the lambda at
 * which the specular term falls to 1/4 level, from shade_material_prepare). Under normalized
 * linear interpolation the triangle's normals form the spherical triangle (N_A, N_B, N_C), and
 * the highlight touches it iff (a) a vertex is in the cap, (b) an edge arc reaches it (interior
 * maximum with a^2 + b^2 - 2abc >= cos^2 gamma0 (1 - c^2), no sqrt or division), or (c) H is
 * inside the spherical triangle (the three determinants have the sign of det(N_A, N_B, N_C)).
 *
 * The choice (the goal is <= 1 level against the reference at the lowest cost):
 *   - normal spread > 90 degrees (some N_i.N_j < 0): the cone tests' assumptions fail (H11) and
 *     Gouraud's error is unbounded: phong;
 *   - no highlight, no terminator (vertex N.L of one sign) and the Gouraud diffuse error bound
 *     C kd psi_max^2 / 8 <= delta: gouraud (the rasterizer interpolates; no CPU per pixel);
 *   - otherwise segments as a bound-driven tree (segments.c span_segments_tree: each node's
 *     own arc bounds its error, so only the highlight's and the terminator's pixels go short;
 *     4-px nodes that still fail go per pixel through the phong kernel); spans under 5 px: phong.
 * MEASURED (make bench, see README.md): before these rules (2 delta Gouraud bound, no
 * terminator test, one m per triangle) 5.98 levels max error (torus: Gouraud across the
 * terminator); now 1.06 on the worst scene; tests/shade/test_tri.c bounds it at 1.0 on its set.
 */
#include "firmware/shade/tri.h"

/* Share of delta (/256) left to Gouraud's curvature error (see plan_choose). */
#ifndef PLAN_GOURAUD_SHARE
#define PLAN_GOURAUD_SHARE 256
#endif

static int64_t
dot60(const int32_t p[3], const int32_t q[3])
{
    return (int64_t)p[0] * q[0] + (int64_t)p[1] * q[1] + (int64_t)p[2] * q[2];
}

/* det(p, q, r) of Q2.30 vectors, in Q.60 after one rounding step (sign is what matters). */
static int64_t
det3(const int32_t p[3], const int32_t q[3], const int32_t r[3])
{
    /* cross(q, r) in Q2.30 (rounded), then dot with p */
    int32_t x[3];

    x[0] = (int32_t)(((int64_t)q[1] * r[2] - (int64_t)q[2] * r[1]) >> 30);
    x[1] = (int32_t)(((int64_t)q[2] * r[0] - (int64_t)q[0] * r[2]) >> 30);
    x[2] = (int32_t)(((int64_t)q[0] * r[1] - (int64_t)q[1] * r[0]) >> 30);
    return dot60(p, x);
}

unsigned
plan_highlight_tests(const int32_t nu[3][3], const int32_t h[3], q2_30_t cap_lambda)
{
    int64_t cg = Q30_ONE - cap_lambda; /* cos gamma0, Q2.30 */
    int64_t cg2 = (cg * cg) >> 30;     /* cos^2 gamma0 */
    unsigned hits = 0;
    int k;

    if (cap_lambda <= 0) {
        return 0; /* the specular term is never visible */
    }
    for (k = 0; k < 3; k++) {
        /* (a) vertex: lambda_V <= cap_lambda (the cancellation-free form) */
        if (shade_lambda(nu[k], h) <= cap_lambda) {
            hits |= PLAN_HL_VERTEX;
        }
    }
    for (k = 0; k < 3; k++) {
        const int32_t *p = nu[k];
        const int32_t *q = nu[(k + 1) % 3];
        int64_t a = q30_dot3(p, h);
        int64_t b = q30_dot3(q, h);
        int64_t c = q30_dot3(p, q);
        int64_t bac = b - ((a * c) >> 30);
        int64_t abc = a - ((b * c) >> 30);

        if (bac > 0 && abc > 0) {
            /* a^2 + b^2 - 2abc >= cos^2 gamma0 (1 - c^2), all Q.60 (|values| <= 4) */
            int64_t lhs = a * a + b * b - 2 * ((a * b) >> 30) * c;
            int64_t rhs = cg2 * (Q30_ONE - ((c * c) >> 30));

            if (lhs >= rhs) {
                hits |= PLAN_HL_EDGE;
            }
        }
    }
    {
        /* (c) inside: det(H, B, C), det(A, H, C), det(A, B, H) share the sign of det(A, B, C);
         * coplanar normals (det = 0) leave only (a) and (b). */
        int64_t d = det3(nu[0], nu[1], nu[2]);
        int64_t d0 = det3(h, nu[1], nu[2]);
        int64_t d1 = det3(nu[0], h, nu[2]);
        int64_t d2 = det3(nu[0], nu[1], h);

        if (d != 0 && q30_dot3(nu[0], h) > 0 &&
            ((d > 0 && d0 >= 0 && d1 >= 0 && d2 >= 0) ||
             (d < 0 && d0 <= 0 && d1 <= 0 && d2 <= 0))) {
            hits |= PLAN_HL_INSIDE;
        }
    }
    return hits;
}

int
plan_peak_barycentric(const int32_t nu[3][3], const int32_t h[3], int32_t lam[3])
{
    int64_t d[3];
    int64_t dm;
    int64_t sum;
    int k;
    int sh = 0;

    d[0] = det3(h, nu[1], nu[2]);
    d[1] = det3(nu[0], h, nu[2]);
    d[2] = det3(nu[0], nu[1], h);
    /* inside iff all three have one sign (then Sum d = det(A, B, C) up to rounding); H must be
     * on the front of the cone, not the antipode */
    if (q30_dot3(nu[0], h) <= 0 ||
        !((d[0] > 0 && d[1] > 0 && d[2] > 0) || (d[0] < 0 && d[1] < 0 && d[2] < 0))) {
        return 0;
    }
    dm = 0;
    for (k = 0; k < 3; k++) {
        int64_t a = d[k] < 0 ? -d[k] : d[k];

        dm = a > dm ? a : dm;
    }
    while ((dm >> sh) >= ((int64_t)1 << 30)) {
        sh++;
    }
    sum = (d[0] >> sh) + (d[1] >> sh) + (d[2] >> sh);
    if (sum == 0) {
        return 0;
    }
    for (k = 0; k < 3; k++) {
        lam[k] = (int32_t)(((d[k] >> sh) * ((int64_t)1 << 30)) / sum);
    }
    return 1;
}

enum shade_method
plan_choose(const struct tri_job *j)
{
    const struct shade_material *m = j->env.m;
    int64_t cmin = Q30_ONE;
    uint32_t dmax;
    int64_t err;
    int k;

    for (k = 0; k < 3; k++) {
        int64_t c = q30_dot3(j->nu[k], j->nu[(k + 1) % 3]);

        if (c < cmin) {
            cmin = c;
        }
    }
    if (cmin < 0) {
        return SHADE_PHONG; /* spread > 90 degrees (H11) */
    }
    if (plan_highlight_tests(j->nu, j->env.lt->h, m->cap_lambda) != 0) {
        return SHADE_SEGMENTS;
    }
    /* The terminator inside (vertex N.L of both signs): max(0, N.L) has a kink there that
     * Gouraud cuts linearly (up to C kd min(d+, -d-) ~ 6 levels on the torus): segments, whose
     * tree shades terminator nodes per pixel. */
    {
        int pos = 0;
        int neg = 0;

        for (k = 0; k < 3; k++) {
            q2_30_t d = q30_dot3(j->nu[k], j->env.lt->l);

            pos |= d > 0;
            neg |= d <= 0;
        }
        if (pos && neg) {
            return SHADE_SEGMENTS;
        }
    }
    /* Gouraud diffuse error <= C kd psi^2 / 8, psi^2 ~ 2 (1 - cos psi); levels Q.16. The
     * rasterizer interpolates 8-bit vertex colours (0.5 level) and rounds its output (0.5
     * level), so the curvature gets only PLAN_GOURAUD_SHARE of delta. */
    dmax = m->dif[0] > m->dif[1] ? m->dif[0] : m->dif[1];
    dmax = dmax > m->dif[2] ? dmax : m->dif[2];
    err = (((int64_t)(dmax >> 7) * (2 * (Q30_ONE - cmin))) >> 30) / 8;
    if (err <= ((int64_t)j->env.delta * PLAN_GOURAUD_SHARE) >> 8) {
        return SHADE_GOURAUD;
    }
    return SHADE_SEGMENTS;
}
