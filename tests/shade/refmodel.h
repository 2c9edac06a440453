/*
 * tests/shade/refmodel.h - double lighting model for the shading tests (docs/DESIGN.md 7):
 * out_c = clamp(C_c (ka + kd max(0, N.L)) + 255 ks max(0, N.H)^n, 0, 255), unit N.
 * Independent of the kernels' fixed-point code (only the parameter structs are shared).
 */
#ifndef TESTS_SHADE_REFMODEL_H
#define TESTS_SHADE_REFMODEL_H

#include <math.h>

#include "firmware/shade/shade.h"

struct refmodel {
    double l[3], h[3];
    double rgb[3], ka, kd, ks, n;
};

static inline void
refmodel_init(struct refmodel *r, const struct shade_material_params *p, const double ldir[3])
{
    double len = sqrt(ldir[0] * ldir[0] + ldir[1] * ldir[1] + ldir[2] * ldir[2]);
    double hl;
    int c;

    for (c = 0; c < 3; c++) {
        r->l[c] = ldir[c] / len;
        r->rgb[c] = p->rgb[c];
    }
    r->h[0] = r->l[0];
    r->h[1] = r->l[1];
    r->h[2] = r->l[2] - 1;
    hl = sqrt(r->h[0] * r->h[0] + r->h[1] * r->h[1] + r->h[2] * r->h[2]);
    for (c = 0; c < 3; c++) {
        r->h[c] /= hl;
    }
    r->ka = p->ka / 65536.0;
    r->kd = p->kd / 65536.0;
    r->ks = p->ks / 65536.0;
    r->n = p->n / 65536.0;
}

/* v scaled to unit length (the tests' normals and light directions). */
static inline void
refmodel_unit(double v[3])
{
    double s = sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);

    v[0] /= s;
    v[1] /= s;
    v[2] /= s;
}

/* Unclamped-then-clamped levels (double) at a normal of any length. */
static inline void
refmodel_eval(const struct refmodel *r, const double nn[3], double out[3])
{
    double len = sqrt(nn[0] * nn[0] + nn[1] * nn[1] + nn[2] * nn[2]);
    double d = 0, x = 0;
    int c;

    if (len > 0) {
        d = (nn[0] * r->l[0] + nn[1] * r->l[1] + nn[2] * r->l[2]) / len;
        x = (nn[0] * r->h[0] + nn[1] * r->h[1] + nn[2] * r->h[2]) / len;
    }
    for (c = 0; c < 3; c++) {
        double v = r->rgb[c] * (r->ka + r->kd * fmax(0, d)) + 255 * r->ks * pow(fmax(0, x), r->n);

        out[c] = fmin(255, fmax(0, v));
    }
}

#endif /* TESTS_SHADE_REFMODEL_H */
