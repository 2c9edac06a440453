/*
 * host-tools/ref/ref.c - the double-precision reference renderer (see ref.h for the rules).
 *
 * Coverage is decided on the exact Q12.4 integers (int64 edge functions); only the weights,
 * depth and shading use double. Nothing here is shared with firmware/ or model/.
 */
#include "host-tools/ref/ref.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

/* Coordinates are Q12.4 int16 on the wire; accept a wider range so the caller can test the
 * guard band, but keep every edge product far inside int64: |d| <= 2^25, so |E| < 2^51. */
#define COORD_LIMIT (1L << 24)

/* Setup of one triangle, vertices ordered so that area2 > 0 (see ref.h). */
struct tri_setup {
    int64_t x[3], y[3];
    int64_t area2;
    int64_t bias[3]; /* 0 on a top or left edge, 1 otherwise: covered when E - bias >= 0 */
    int order[3];    /* order[k]: index in the original ref_tri of setup vertex k */
};

struct lighting {
    double l[3]; /* unit direction toward the light */
    double h[3]; /* unit half vector */
};

/* ---- small vector helpers ---- */

static double
dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* Normalize in place; return 0, or -EINVAL for a non-finite or (nearly) zero vector. */
static int
normalize3(double v[3])
{
    double len = sqrt(dot3(v, v));

    if (!isfinite(len) || len < 1e-12) {
        return -EINVAL;
    }
    v[0] /= len;
    v[1] /= len;
    v[2] /= len;
    return 0;
}

static int
lighting_init(struct lighting *lt, const double light[3])
{
    static const double view[3] = {0.0, 0.0, -1.0};
    int k;

    memcpy(lt->l, light, sizeof(lt->l));
    if (normalize3(lt->l) != 0) {
        return -EINVAL;
    }
    for (k = 0; k < 3; k++) {
        lt->h[k] = lt->l[k] + view[k];
    }
    /* L == -V (light straight behind the scene) leaves H undefined. */
    return normalize3(lt->h);
}

static int
material_valid(const struct ref_material *m)
{
    /* The device accepts the same ranges (firmware/shade: ka, kd, ks in [0, 2]). */
    return m->ka >= 0.0 && m->ka <= 2.0 && m->kd >= 0.0 && m->kd <= 2.0 && m->ks >= 0.0 &&
           m->ks <= 2.0 && m->n >= 1.0 && m->n <= 1000.0;
}

/* The model on a unit normal; out[c] clamped, unrounded. */
static void
shade_unit(const struct lighting *lt, const struct ref_material *m, const double n[3],
           double out[3])
{
    double nl = dot3(n, lt->l);
    double nh = dot3(n, lt->h);
    double diffuse = m->ka + m->kd * (nl > 0.0 ? nl : 0.0);
    double spec = nh > 0.0 ? 255.0 * m->ks * pow(nh, m->n) : 0.0;
    int c;

    for (c = 0; c < 3; c++) {
        double v = m->rgb[c] * diffuse + spec;

        out[c] = v < 0.0 ? 0.0 : (v > 255.0 ? 255.0 : v);
    }
}

static double
clamp255(double v)
{
    return v < 0.0 ? 0.0 : (v > 255.0 ? 255.0 : v);
}

/* ---- coverage ---- */

/* E of the directed edge p->q at s, exact. */
static int64_t
edge_fn(int64_t px, int64_t py, int64_t qx, int64_t qy, int64_t sx, int64_t sy)
{
    return (qx - px) * (sy - py) - (qy - py) * (sx - px);
}

/* Top edge: horizontal with the interior below (dx > 0 when area2 > 0, y down).
 * Left edge: the interior to its right (dy < 0). */
static int
is_top_left(int64_t dx, int64_t dy)
{
    return (dy == 0 && dx > 0) || dy < 0;
}

/* Return 1 and fill s for a triangle with nonzero area, 0 for a degenerate one. */
static int
tri_setup_init(struct tri_setup *s, const int32_t x[3], const int32_t y[3])
{
    int64_t area2 = edge_fn(x[0], y[0], x[1], y[1], x[2], y[2]);
    int k;

    if (area2 == 0) {
        return 0;
    }
    s->order[0] = 0;
    s->order[1] = area2 > 0 ? 1 : 2;
    s->order[2] = area2 > 0 ? 2 : 1;
    for (k = 0; k < 3; k++) {
        s->x[k] = x[s->order[k]];
        s->y[k] = y[s->order[k]];
    }
    s->area2 = area2 > 0 ? area2 : -area2;
    /* Edge k is the one opposite vertex k: (k+1) -> (k+2); its E is vertex k's weight. */
    for (k = 0; k < 3; k++) {
        int p = (k + 1) % 3, q = (k + 2) % 3;

        s->bias[k] = is_top_left(s->x[q] - s->x[p], s->y[q] - s->y[p]) ? 0 : 1;
    }
    return 1;
}

/* Edge values at the centre of pixel (i, j); return 1 when covered. */
static int
tri_setup_eval(const struct tri_setup *s, int i, int j, int64_t e[3])
{
    int64_t sx = (int64_t)i * REF_Q4_ONE + REF_Q4_ONE / 2;
    int64_t sy = (int64_t)j * REF_Q4_ONE + REF_Q4_ONE / 2;
    int k;

    for (k = 0; k < 3; k++) {
        int p = (k + 1) % 3, q = (k + 2) % 3;

        e[k] = edge_fn(s->x[p], s->y[p], s->x[q], s->y[q], sx, sy);
        if (e[k] - s->bias[k] < 0) {
            return 0;
        }
    }
    return 1;
}

/* floor(a / b) for b > 0. */
static int64_t
floor_div(int64_t a, int64_t b)
{
    int64_t q = a / b;

    return (a % b != 0 && a < 0) ? q - 1 : q;
}

/* Range of pixel indices whose centre 16 i + 8 lies in [lo, hi], clipped to [0, size). */
static void
centre_range(int64_t lo, int64_t hi, int size, int *first, int *last)
{
    int64_t a = -floor_div(-(lo - REF_Q4_ONE / 2), REF_Q4_ONE); /* ceil */
    int64_t b = floor_div(hi - REF_Q4_ONE / 2, REF_Q4_ONE);

    *first = (int)(a < 0 ? 0 : (a > size ? size : a));
    *last = (int)(b >= size ? size - 1 : (b < -1 ? -1 : b));
}

static int64_t
min3(const int64_t v[3])
{
    int64_t m = v[0] < v[1] ? v[0] : v[1];

    return m < v[2] ? m : v[2];
}

static int64_t
max3(const int64_t v[3])
{
    int64_t m = v[0] > v[1] ? v[0] : v[1];

    return m > v[2] ? m : v[2];
}

/* ---- public ---- */

uint8_t
ref_round8(double v)
{
    double r = floor(v + 0.5);

    if (!(r > 0.0)) {
        return 0; /* also NaN */
    }
    return r >= 255.0 ? 255 : (uint8_t)r;
}

int
ref_covers(const int32_t x[3], const int32_t y[3], int i, int j)
{
    struct tri_setup s;
    int64_t e[3];

    if (!tri_setup_init(&s, x, y)) {
        return 0;
    }
    return tri_setup_eval(&s, i, j, e);
}

size_t
ref_tri_coverage(const struct ref_tri *tri, int width, int height)
{
    struct tri_setup s;
    int32_t x[3], y[3];
    int i0, i1, j0, j1, i, j, k;
    size_t n = 0;

    for (k = 0; k < 3; k++) {
        x[k] = tri->v[k].x;
        y[k] = tri->v[k].y;
    }
    if (!tri_setup_init(&s, x, y)) {
        return 0;
    }
    centre_range(min3(s.x), max3(s.x), width, &i0, &i1);
    centre_range(min3(s.y), max3(s.y), height, &j0, &j1);
    for (j = j0; j <= j1; j++) {
        for (i = i0; i <= i1; i++) {
            int64_t e[3];

            n += (size_t)tri_setup_eval(&s, i, j, e);
        }
    }
    return n;
}

int
ref_shade_normal(const double light[3], const struct ref_material *m, const double normal[3],
                 double out[3])
{
    struct lighting lt;
    double n[3];

    if (lighting_init(&lt, light) != 0 || !material_valid(m)) {
        return -EINVAL;
    }
    memcpy(n, normal, sizeof(n));
    if (normalize3(n) != 0) {
        return -EINVAL;
    }
    shade_unit(&lt, m, n, out);
    return 0;
}

void
ref_image_free(struct ref_image *img)
{
    free(img->rgb);
    free(img->mask);
    free(img->tri_id);
    free(img->exact);
    memset(img, 0, sizeof(*img));
}

int
ref_image_alloc(struct ref_image *img, int width, int height, int planes)
{
    size_t px;

    memset(img, 0, sizeof(*img));
    if (width < 1 || height < 1 || width > REF_MAX_DIM || height > REF_MAX_DIM) {
        return -EINVAL;
    }
    px = (size_t)width * (size_t)height;
    img->width = width;
    img->height = height;
    img->rgb = calloc(px, 3);
    if (planes == REF_PLANES_ALL) {
        img->mask = calloc(px, 1);
        img->tri_id = malloc(px * sizeof(*img->tri_id));
        img->exact = calloc(px * 3, sizeof(*img->exact));
    }
    if (img->rgb == NULL ||
        (planes == REF_PLANES_ALL && (!img->mask || !img->tri_id || !img->exact))) {
        ref_image_free(img);
        return -ENOMEM;
    }
    if (img->tri_id != NULL) {
        size_t k;

        for (k = 0; k < px; k++) {
            img->tri_id[k] = -1;
        }
    }
    return 0;
}

static int
scene_valid(const struct ref_scene *sc)
{
    size_t t;
    int k;

    for (t = 0; t < sc->n_materials; t++) {
        if (!material_valid(&sc->materials[t])) {
            return 0;
        }
    }
    for (t = 0; t < sc->n_tris; t++) {
        const struct ref_tri *tri = &sc->tris[t];

        if (tri->lit && tri->material >= sc->n_materials) {
            return 0;
        }
        for (k = 0; k < 3; k++) {
            const struct ref_vertex *v = &tri->v[k];

            if (v->z > REF_Z_MAX || labs((long)v->x) > COORD_LIMIT ||
                labs((long)v->y) > COORD_LIMIT) {
                return 0;
            }
        }
    }
    return 1;
}

/* Unit vertex normals of a lit triangle in setup order; -EINVAL for a zero normal. */
static int
vertex_normals(const struct ref_tri *tri, const struct tri_setup *s, double n[3][3])
{
    int k, c;

    for (k = 0; k < 3; k++) {
        for (c = 0; c < 3; c++) {
            n[k][c] = (double)tri->v[s->order[k]].n[c] / REF_Q14_ONE;
        }
        if (normalize3(n[k]) != 0) {
            return -EINVAL;
        }
    }
    return 0;
}

/* Shade pixel with weights w (setup order) into exact[3]. */
static void
shade_pixel(const struct ref_tri *tri, const struct tri_setup *s, const struct lighting *lt,
            const struct ref_material *m, double vn[3][3], const double w[3], double exact[3])
{
    int c, k;

    if (!tri->lit) {
        for (c = 0; c < 3; c++) {
            double v = 0.0;

            for (k = 0; k < 3; k++) {
                v += w[k] * tri->v[s->order[k]].rgb[c];
            }
            exact[c] = clamp255(v);
        }
        return;
    }
    {
        double n[3];

        for (c = 0; c < 3; c++) {
            n[c] = w[0] * vn[0][c] + w[1] * vn[1][c] + w[2] * vn[2][c];
        }
        if (normalize3(n) != 0) {
            /* Antiparallel vertex normals cancel (docs/METHODS.md H10): ambient only. */
            for (c = 0; c < 3; c++) {
                exact[c] = clamp255(m->rgb[c] * m->ka);
            }
            return;
        }
        shade_unit(lt, m, n, exact);
    }
}

/*
 * A pixel's depth as the exact rational num / den: the barycentric sum of the vertex depths
 * with the integer edge values as weights, over the doubled area. In double, two coplanar faces
 * sharing the pixel got depths apart by rounding alone (1e-18 on IFC/AC14-FZK-Haus.ifc), and
 * the later face won a tie the device's rule (the earlier keeps it) gives to the earlier one.
 * Ranges: the weights sum to den, 0 <= e[k] <= den < 2^51 (COORD_LIMIT) and z <= REF_Z_MAX <
 * 2^24, so 0 <= num < den 2^24 < 2^75 and the cross products stay under 2^126, inside __int128.
 * den == 0 is the empty pixel (infinitely far).
 */
struct depth {
    __int128 num;
    int64_t den;
};

static int
depth_nearer(struct depth a, struct depth b)
{
    return b.den == 0 || a.num * b.den < b.num * a.den;
}

static int
draw_tri(const struct ref_scene *sc, const struct lighting *lt, size_t t, struct depth *zbuf,
         struct ref_image *out)
{
    const struct ref_tri *tri = &sc->tris[t];
    const struct ref_material *m = tri->lit ? &sc->materials[tri->material] : NULL;
    struct tri_setup s;
    int32_t x[3], y[3];
    double vn[3][3];
    int i0, i1, j0, j1, i, j, k;

    for (k = 0; k < 3; k++) {
        x[k] = tri->v[k].x;
        y[k] = tri->v[k].y;
    }
    if (!tri_setup_init(&s, x, y)) {
        return 0; /* zero area: nothing, no division (docs/METHODS.md H1) */
    }
    if (tri->lit && vertex_normals(tri, &s, vn) != 0) {
        return -EINVAL;
    }
    centre_range(min3(s.x), max3(s.x), sc->width, &i0, &i1);
    centre_range(min3(s.y), max3(s.y), sc->height, &j0, &j1);
    for (j = j0; j <= j1; j++) {
        for (i = i0; i <= i1; i++) {
            size_t px = (size_t)j * (size_t)sc->width + (size_t)i;
            int64_t e[3];
            double w[3];
            struct depth z;
            int c;

            if (!tri_setup_eval(&s, i, j, e)) {
                continue;
            }
            for (k = 0; k < 3; k++) {
                w[k] = (double)e[k] / (double)s.area2;
            }
            z.num = (__int128)e[0] * tri->v[s.order[0]].z + (__int128)e[1] * tri->v[s.order[1]].z +
                    (__int128)e[2] * tri->v[s.order[2]].z;
            z.den = s.area2;
            if (!depth_nearer(z, zbuf[px])) {
                continue; /* strictly nearer wins; the earlier triangle keeps a tie */
            }
            zbuf[px] = z;
            shade_pixel(tri, &s, lt, m, vn, w, &out->exact[px * 3]);
            for (c = 0; c < 3; c++) {
                out->rgb[px * 3 + c] = ref_round8(out->exact[px * 3 + c]);
            }
            out->mask[px] = 1;
            out->tri_id[px] = (int32_t)t;
        }
    }
    return 0;
}

int
ref_render(const struct ref_scene *sc, struct ref_image *out)
{
    struct lighting lt;
    struct depth *zbuf;
    size_t px, k;
    int err;

    memset(out, 0, sizeof(*out));
    if (sc == NULL || (sc->n_tris > 0 && sc->tris == NULL) ||
        (sc->n_materials > 0 && sc->materials == NULL)) {
        return -EINVAL;
    }
    if (lighting_init(&lt, sc->light) != 0 || !scene_valid(sc)) {
        return -EINVAL;
    }
    err = ref_image_alloc(out, sc->width, sc->height, REF_PLANES_ALL);
    if (err != 0) {
        return err;
    }
    px = (size_t)sc->width * (size_t)sc->height;
    zbuf = malloc(px * sizeof(*zbuf));
    if (zbuf == NULL) {
        ref_image_free(out);
        return -ENOMEM;
    }
    for (k = 0; k < px; k++) {
        zbuf[k] = (struct depth){0, 0};
        memcpy(&out->rgb[k * 3], sc->background, 3);
        out->exact[k * 3 + 0] = sc->background[0];
        out->exact[k * 3 + 1] = sc->background[1];
        out->exact[k * 3 + 2] = sc->background[2];
    }
    for (k = 0; k < sc->n_tris && err == 0; k++) {
        err = draw_tri(sc, &lt, k, zbuf, out);
    }
    free(zbuf);
    if (err != 0) {
        ref_image_free(out);
    }
    return err;
}
