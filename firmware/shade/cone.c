/*
 * firmware/shade/cone.c - the highlight against the cone of the unit vertex normals (cone.h):
 * (a) a vertex inside the cap, (b) an edge arc reaching it (the maximum of N.H along the arc,
 * cancellation-free), (c) H inside the spherical triangle (signs of three determinants), and
 * the peak's barycentric weights from the same determinants.
 */
#include "firmware/shade/cone.h"

#include "firmware/fixed/fxmath.h"
#include "firmware/shade/eval.h"

/* det(p, q, r) of Q2.30 vectors, in Q.60 after one rounding step (sign is what matters). */
static int64_t
det3(const int32_t p[3], const int32_t q[3], const int32_t r[3])
{
    /* cross(q, r) in Q2.30 (rounded), then dot with p */
    int32_t x[3];

    x[0] = (int32_t)(((int64_t)q[1] * r[2] - (int64_t)q[2] * r[1]) >> 30);
    x[1] = (int32_t)(((int64_t)q[2] * r[0] - (int64_t)q[0] * r[2]) >> 30);
    x[2] = (int32_t)(((int64_t)q[0] * r[1] - (int64_t)q[1] * r[0]) >> 30);
    return q_dot3_64(p, x);
}

unsigned
cone_highlight_tests(const int32_t nu[3][3], const int32_t h[3], q2_30_t cap_lambda)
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
            hits |= CONE_HL_VERTEX;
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
                hits |= CONE_HL_EDGE;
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
            hits |= CONE_HL_INSIDE;
        }
    }
    return hits;
}

int
cone_peak_barycentric(const int32_t nu[3][3], const int32_t h[3], int32_t lam[3])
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
