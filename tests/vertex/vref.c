/*
 * tests/vertex/vref.c - the double reference and scene quantization of the vertex tests (vref.h).
 */
#include "tests/vertex/vref.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

static double
dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void
cross3(const double a[3], const double b[3], double o[3])
{
    o[0] = a[1] * b[2] - a[2] * b[1];
    o[1] = a[2] * b[0] - a[0] * b[2];
    o[2] = a[0] * b[1] - a[1] * b[0];
}

static void
unit3(double v[3])
{
    double l = sqrt(dot3(v, v));

    v[0] /= l;
    v[1] /= l;
    v[2] /= l;
}

/* The mesh's bounding box. */
static void
bbox(const struct mesh *d, double lo[3], double hi[3])
{
    for (int k = 0; k < 3; k++) {
        lo[k] = hi[k] = d->pos[0][k];
    }
    for (size_t i = 0; i < d->nvert; i++) {
        for (int k = 0; k < 3; k++) {
            lo[k] = fmin(lo[k], d->pos[i][k]);
            hi[k] = fmax(hi[k], d->pos[i][k]);
        }
    }
}

int
vref_mesh_from(struct vref_mesh *q, const struct mesh *d, int32_t extent, int force32)
{
    double lo[3], hi[3], big = 0;
    uint32_t bad;
    int wide = force32 || d->nvert > 65536;

    memset(q, 0, sizeof(*q));
    bbox(d, lo, hi);
    for (int k = 0; k < 3; k++) {
        q->c[k] = 0.5 * (lo[k] + hi[k]);
        big = fmax(big, 0.5 * (hi[k] - lo[k]));
    }
    q->scale = extent / big;
    q->pos = calloc(d->nvert, sizeof(*q->pos));
    q->nrm = calloc(d->nvert, sizeof(*q->nrm));
    q->idx = calloc(d->ntri * 3, wide ? 4 : 2);
    for (size_t i = 0; i < d->nvert; i++) {
        for (int k = 0; k < 3; k++) {
            q->pos[i][k] = (int32_t)lrint((d->pos[i][k] - q->c[k]) * q->scale);
            q->nrm[i][k] = (int16_t)lrint(d->nrm[i][k] * 16384.0);
        }
    }
    for (size_t t = 0; t < d->ntri * 3; t++) {
        uint32_t i = d->idx[t / 3][t % 3];

        if (wide) {
            ((uint32_t *)q->idx)[t] = i;
        } else {
            ((uint16_t *)q->idx)[t] = (uint16_t)i;
        }
    }
    q->m.nvert = (uint32_t)d->nvert;
    q->m.ntri = (uint32_t)d->ntri;
    q->m.pos = (const int32_t(*)[3])q->pos;
    q->m.nrm = (const int16_t(*)[3])q->nrm;
    q->m.idx = q->idx;
    q->m.idx_bits = wide ? 32 : 16;
    return vx_mesh_check(&q->m, &bad);
}

void
vref_mesh_free(struct vref_mesh *q)
{
    free(q->pos);
    free(q->nrm);
    free(q->idx);
    memset(q, 0, sizeof(*q));
}

void
vref_fit(const struct mesh *d, int width, int height, struct vref_camera *cam)
{
    double lo[3], hi[3], c[3], radius = 0, halfv, halfh, dist, dc;

    memset(cam, 0, sizeof(*cam));
    bbox(d, lo, hi);
    for (int k = 0; k < 3; k++) {
        c[k] = 0.5 * (lo[k] + hi[k]);
    }
    for (size_t i = 0; i < d->nvert; i++) {
        double e[3] = {d->pos[i][0] - c[0], d->pos[i][1] - c[1], d->pos[i][2] - c[2]};

        radius = fmax(radius, sqrt(dot3(e, e)));
    }
    cam->width = width;
    cam->height = height;
    cam->fov_deg = 40.0;
    halfv = cam->fov_deg * M_PI / 360.0;
    halfh = atan(tan(halfv) * width / height);
    dist = 1.05 * radius / sin(fmin(halfv, halfh));
    memcpy(cam->target, c, sizeof(c));
    memcpy(cam->eye, c, sizeof(c));
    cam->eye[2] += dist;
    cam->up[1] = 1.0;
    dc = dist;
    cam->far = dc + 1.01 * radius;
    cam->near = fmax(dc - 1.01 * radius, cam->far * 1e-4);
}

void
vref_matrices(const struct vref_mesh *q, const struct vref_camera *cam, double view_scale,
              struct vx_modelview *mv, struct vx_projection *pr)
{
    double f[3], r[3], u[3], rows[3][3], e[3];
    double halfv = cam->fov_deg * M_PI / 360.0;

    for (int k = 0; k < 3; k++) {
        f[k] = cam->target[k] - cam->eye[k];
    }
    unit3(f);
    cross3(f, cam->up, r);
    unit3(r);
    cross3(r, f, u);
    /* view rows: x right, y down, z forward */
    for (int k = 0; k < 3; k++) {
        rows[0][k] = r[k];
        rows[1][k] = -u[k];
        rows[2][k] = f[k];
        e[k] = q->c[k] - cam->eye[k];
    }
    /* a view unit is 1 / (scale view_scale) model units: view = rows (P view_scale) +
     * rows (c - eye) scale view_scale */
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++) {
            mv->m[i][j] = (int32_t)lrint(rows[i][j] * view_scale * 1073741824.0);
        }
        mv->t[i] = (int32_t)lrint(dot3(rows[i], e) * q->scale * view_scale);
    }
    pr->focal = (uint32_t)lrint(0.5 * cam->height / tan(halfv) * 65536.0);
    pr->near = (int32_t)lrint(cam->near * view_scale * q->scale);
    pr->far = (int32_t)lrint(cam->far * view_scale * q->scale);
    pr->width = (uint16_t)cam->width;
    pr->height = (uint16_t)cam->height;
}

void
vref_vertex(const struct vref_mesh *q, const struct vx_modelview *mv,
            const struct vx_projection *pr, uint32_t i, struct vref_vert *o)
{
    double m[3][3], inv[3][3], det, focal = pr->focal / 65536.0;
    double n[3];

    for (int a = 0; a < 3; a++) {
        for (int b = 0; b < 3; b++) {
            m[a][b] = mv->m[a][b] / 1073741824.0;
        }
    }
    for (int a = 0; a < 3; a++) {
        o->v[a] = mv->t[a];
        for (int b = 0; b < 3; b++) {
            o->v[a] += m[a][b] * q->pos[i][b];
        }
    }
    o->x = pr->width / 2.0 + focal * o->v[0] / o->v[2];
    o->y = pr->height / 2.0 + focal * o->v[1] / o->v[2];
    o->z = (double)pr->far / (pr->far - pr->near) * (1.0 - pr->near / o->v[2]);
    /* inverse transpose = cofactors / det */
    for (int a = 0; a < 3; a++) {
        for (int b = 0; b < 3; b++) {
            int a1 = (a + 1) % 3, a2 = (a + 2) % 3, b1 = (b + 1) % 3, b2 = (b + 2) % 3;

            inv[a][b] = m[a1][b1] * m[a2][b2] - m[a1][b2] * m[a2][b1];
        }
    }
    det = m[0][0] * inv[0][0] + m[0][1] * inv[0][1] + m[0][2] * inv[0][2];
    for (int a = 0; a < 3; a++) {
        n[a] = 0;
        for (int b = 0; b < 3; b++) {
            n[a] += inv[a][b] / det * (q->nrm[i][b] / 16384.0);
        }
    }
    if (dot3(n, n) > 0) {
        unit3(n);
    } else {
        n[0] = n[1] = 0;
        n[2] = -1;
    }
    memcpy(o->n, n, sizeof(n));
}
