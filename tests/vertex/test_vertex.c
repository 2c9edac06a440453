/*
 * tests/vertex/test_vertex.c - the vertex stage (firmware/vertex) on the host against a double
 * transform of the same integer mesh under the same matrices (tests/vertex/vref.c):
 *   - fx_recip63 against the exact quotient, vx_clz32 against q_clz32;
 *   - real meshes (WusonOBJ, Wuson.off, torus, sphere:512 with 131,841 vertices and 32-bit
 *     indices, a 16-bit mesh that uses index 65535) under an orbiting camera: every projected
 *     vertex within 1/16 px and 2 ulp of Q1.14 of the reference, its depth within the bound
 *     that W's rounding to a view unit sets (vertex_errors); each vertex transformed exactly
 *     once a frame with the per-frame array; a direct-mapped cache of 256 slots emits the same
 *     records; every record front-facing and inside the guard band;
 *   - hard cases: a floor through the near plane (vertices on and behind it), single triangles
 *     cut into 1 and 2, the eye inside the mesh, a mesh far away (degenerate after projection)
 *     and one at the eye, tiny and huge model scales, the largest positions, edge-on and
 *     zero-area faces; the screen area drawn against a double clipper of the same planes;
 *   - bad input: indices and positions out of range, singular and overflowing matrices, bad
 *     projections, an unchecked mesh, a bad cache size, a callback that stops the draw;
 *   - retained against immediate: WusonOBJ through the host tool's own projection and
 *     quantization (view.c, quant.c) gives the same records.
 */
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "firmware/fixed/q.h"
#include "firmware/fixed/recip.h"
#include "firmware/vertex/clz.h"
#include "firmware/vertex/vertex.h"
#include "host-tools/tristream/quant.h"
#include "host-tools/tristream/view.h"
#include "tests/target/check.h"
#include "tests/vertex/vref.h"

#define MODELS "/usr/share/assimp/models"
#define W 320
/* integer units of the largest |coordinate| about the box centre: the eye at 3 radii and the
 * box stay below VX_VIEW_MAX = 2^30 */
#define EXTENT (1 << 26)
#define H 240

/* ---- a draw into a record list ---------------------------------------------------------- */

struct sink {
    struct msg_tri *t;
    size_t n, cap;
    uint32_t crc;
    int stop_after; /* > 0: return -EIO at that record */
};

/* FNV-1a over the record's fields (not its padding) */
static uint32_t
fnv(uint32_t h, uint32_t v, int bytes)
{
    for (int i = 0; i < bytes; i++) {
        h = (h ^ ((v >> (8 * i)) & 0xffu)) * 16777619u;
    }
    return h;
}

static int
collect(void *ctx, const struct msg_tri *t)
{
    struct sink *s = ctx;

    if (s->n == s->cap) {
        s->cap = s->cap ? 2 * s->cap : 1024;
        s->t = realloc(s->t, s->cap * sizeof(*s->t));
    }
    s->t[s->n++] = *t;
    s->crc = fnv(s->crc, t->format, 1);
    s->crc = fnv(s->crc, t->material, 2);
    for (int k = 0; k < 3; k++) {
        s->crc = fnv(s->crc, (uint16_t)t->v[k].x, 2);
        s->crc = fnv(s->crc, (uint16_t)t->v[k].y, 2);
        s->crc = fnv(s->crc, t->v[k].z, 4);
        for (int i = 0; i < 3; i++) {
            s->crc = fnv(s->crc, (uint16_t)t->v[k].n[i], 2);
        }
    }
    if (s->stop_after > 0 && (int)s->n == s->stop_after) {
        return -EIO;
    }
    return 0;
}

static void
sink_reset(struct sink *s)
{
    s->n = 0;
    s->crc = 2166136261u;
    s->stop_after = 0;
}

/* Twice the signed screen area (Q12.4 units) of a record, setup's D. */
static int64_t
rec_d(const struct msg_tri *t)
{
    return (int64_t)(t->v[1].x - t->v[0].x) * (t->v[2].y - t->v[0].y) -
           (int64_t)(t->v[2].x - t->v[0].x) * (t->v[1].y - t->v[0].y);
}

/* Every record front-facing, inside the guard band, LIT. */
static int
records_sane(const struct sink *s, int w, int h)
{
    for (size_t i = 0; i < s->n; i++) {
        const struct msg_tri *t = &s->t[i];

        if (rec_d(t) >= 0 || t->format != MSG_TRI_FMT_LIT) {
            return 0;
        }
        for (int k = 0; k < 3; k++) {
            if (t->v[k].x < -VX_GUARD_PX * 16 || t->v[k].x > (w + VX_GUARD_PX) * 16 ||
                t->v[k].y < -VX_GUARD_PX * 16 || t->v[k].y > (h + VX_GUARD_PX) * 16) {
                return 0;
            }
        }
    }
    return 1;
}

/* Screen area in px^2 of the records. */
static double
records_area(const struct sink *s)
{
    double a = 0;

    for (size_t i = 0; i < s->n; i++) {
        a += -rec_d(&s->t[i]) / 512.0;
    }
    return a;
}

/* ---- the double clipper: the same planes, area of what is in front ---------------------- */

struct dv {
    double v[3];
};

static double
ddist(const struct vx_projection *pr, int k, const double *p)
{
    double f = pr->focal / 65536.0, cx = pr->width / 2.0, cy = pr->height / 2.0;
    double g = VX_GUARD_PX;

    switch (k) {
    case 0:
        return p[2] - pr->near;
    case 1:
        return pr->far - p[2];
    case 2:
        return f * p[0] - (-g - cx) * p[2];
    case 3:
        return (pr->width + g - cx) * p[2] - f * p[0];
    case 4:
        return f * p[1] - (-g - cy) * p[2];
    default:
        return (pr->height + g - cy) * p[2] - f * p[1];
    }
}

/* Front-facing screen area (px^2) of the triangle with view coordinates a, b, c. */
static double
ref_area(const struct vx_projection *pr, const double *a, const double *b, const double *c)
{
    struct dv poly[12], tmp[12];
    int n = 3;
    double area = 0, f = pr->focal / 65536.0;

    memcpy(poly[0].v, a, 3 * sizeof(double));
    memcpy(poly[1].v, b, 3 * sizeof(double));
    memcpy(poly[2].v, c, 3 * sizeof(double));
    for (int k = 0; k < 6 && n >= 3; k++) {
        int m = 0;

        for (int i = 0; i < n; i++) {
            const double *p = poly[i].v, *q = poly[(i + 1) % n].v;
            double dp = ddist(pr, k, p), dq = ddist(pr, k, q);

            if (dp >= 0) {
                tmp[m++] = poly[i];
            }
            if ((dp >= 0) != (dq >= 0)) {
                double t = dp / (dp - dq);

                for (int j = 0; j < 3; j++) {
                    tmp[m].v[j] = p[j] + t * (q[j] - p[j]);
                }
                m++;
            }
        }
        memcpy(poly, tmp, (size_t)m * sizeof(*tmp));
        n = m;
    }
    for (int i = 1; i + 1 < n; i++) {
        double x[3], y[3], d;
        const struct dv *p[3] = {&poly[0], &poly[i], &poly[i + 1]};

        for (int k = 0; k < 3; k++) {
            x[k] = f * p[k]->v[0] / p[k]->v[2];
            y[k] = f * p[k]->v[1] / p[k]->v[2];
        }
        d = (x[1] - x[0]) * (y[2] - y[0]) - (x[2] - x[0]) * (y[1] - y[0]);
        if (d < 0) {
            area -= d / 2;
        }
    }
    return area;
}

static uint32_t
tri_index(const struct vx_mesh *m, uint32_t t, int k)
{
    return m->idx_bits == 16 ? ((const uint16_t *)m->idx)[3 * t + k]
                             : ((const uint32_t *)m->idx)[3 * t + k];
}

static double
mesh_ref_area(const struct vref_mesh *q, const struct vx_modelview *mv,
              const struct vx_projection *pr)
{
    double area = 0;

    for (uint32_t t = 0; t < q->m.ntri; t++) {
        struct vref_vert v[3];

        for (int k = 0; k < 3; k++) {
            vref_vertex(q, mv, pr, tri_index(&q->m, t, k), &v[k]);
        }
        area += ref_area(pr, v[0].v, v[1].v, v[2].v);
    }
    return area;
}

/* ---- per-vertex accuracy ------------------------------------------------------------------ */

struct err {
    double pos_px, z, nrm_ulp; /* max errors: px, Q0.32 units, Q1.14 ulp */
    double z_of_bound;         /* max depth error over its bound (vertex_errors) */
    uint32_t checked, distinct;
};

static void
vertex_errors(const struct vref_mesh *q, const struct vx_modelview *mv,
              const struct vx_projection *pr, const struct vx_cache *c, struct err *e)
{
    memset(e, 0, sizeof(*e));
    for (uint32_t i = 0; i < q->m.nvert; i++) {
        const struct vx_vert *s = vx_cache_lookup(c, i);
        struct vref_vert r;

        if (s == NULL) {
            continue;
        }
        e->distinct++;
        vref_vertex(q, mv, pr, i, &r);
        for (int k = 0; k < 3; k++) {
            e->nrm_ulp = fmax(e->nrm_ulp, fabs(s->n[k] - r.n[k] * 16384.0));
        }
        if (s->out != 0) {
            continue;
        }
        e->checked++;
        e->pos_px = fmax(e->pos_px, fabs(s->x / 16.0 - r.x));
        e->pos_px = fmax(e->pos_px, fabs(s->y / 16.0 - r.y));
        {
            /* The stage rounds view coordinates to integer units: W within 1/2, so depth
             * within A near / W^2 / 2 (A = far / (far - near)), plus 9 A + 1 units of Q0.32
             * of arithmetic (project.c). */
            double a = (double)pr->far / (pr->far - pr->near);
            double bound =
                4294967296.0 * a * pr->near * 0.5 / (r.v[2] * (r.v[2] - 0.5)) + 9 * a + 1;
            double ez = fabs(s->z - fmin(r.z * 4294967296.0, 4294967295.0));

            e->z = fmax(e->z, ez);
            e->z_of_bound = fmax(e->z_of_bound, ez / bound);
        }
    }
}

/* Distinct vertices the triangles reference. */
static uint32_t
referenced(const struct vx_mesh *m)
{
    uint8_t *seen = calloc(m->nvert, 1);
    uint32_t n = 0;

    for (uint32_t t = 0; t < m->ntri; t++) {
        for (int k = 0; k < 3; k++) {
            uint32_t i = tri_index(m, t, k);

            n += !seen[i];
            seen[i] = 1;
        }
    }
    free(seen);
    return n;
}

/* ---- scenes ------------------------------------------------------------------------------ */

/* Orbit the fitted camera about its target: yaw about y, then pitch. */
static void
orbit(struct vref_camera *cam, double yaw_deg, double pitch_deg)
{
    double d[3], y = yaw_deg * M_PI / 180, p = pitch_deg * M_PI / 180, e[3];

    for (int k = 0; k < 3; k++) {
        d[k] = cam->eye[k] - cam->target[k];
    }
    e[0] = d[0] * cos(y) + d[2] * sin(y);
    e[2] = -d[0] * sin(y) + d[2] * cos(y);
    e[1] = d[1];
    d[0] = e[0];
    d[1] = e[1] * cos(p) - e[2] * sin(p);
    d[2] = e[1] * sin(p) + e[2] * cos(p);
    for (int k = 0; k < 3; k++) {
        cam->eye[k] = cam->target[k] + d[k];
    }
}

static struct vx_vert *slots_full;
static struct vx_vert slots_small[256];
static struct sink sink;

static uint32_t
pow2_at_least(uint32_t n)
{
    uint32_t p = 1;

    while (p < n) {
        p <<= 1;
    }
    return p;
}

/* Draws q under cam with the full cache and checks everything per vertex and per record. */
static void
check_scene(const char *name, const struct vref_mesh *q, const struct vref_camera *cam,
            double view_scale, int with_small_cache)
{
    struct vx_modelview mv;
    struct vx_projection pr;
    struct vx_view v;
    struct vx_cache c;
    struct vx_stats st, st2;
    struct err e;
    uint32_t n = pow2_at_least(q->m.nvert), crc;
    double area, ref;
    int rc;

    vref_matrices(q, cam, view_scale, &mv, &pr);
    rc = vx_view_prepare(&v, &q->m, &mv, &pr);
    CHECK(rc == 0, "%s: prepared (rc %d)", name, rc);
    if (rc != 0) {
        return;
    }
    slots_full = realloc(slots_full, n * sizeof(*slots_full));
    (void)vx_cache_init(&c, slots_full, n);
    sink_reset(&sink);
    rc = vx_draw(&q->m, &v, &c, collect, &sink, &st);
    crc = sink.crc;
    vertex_errors(q, &mv, &pr, &c, &e);
    CHECK(rc == 0 && st.emitted == sink.n && st.tris == q->m.ntri,
          "%s: %u triangles: %u emitted, %u culled, %u outside, %u clipped", name, st.tris,
          st.emitted, st.culled, st.outside, st.clipped);
    CHECK(e.pos_px <= 1.0 / 16, "%s: positions within 1/16 px of double: max %.5f px over %u", name,
          e.pos_px, e.checked);
    CHECK(e.z_of_bound <= 1.0,
          "%s: depth within its bound (view unit rounding + arithmetic): max %.1f units of "
          "Q0.32 (2^-32), %.2f of the bound", name, e.z, e.z_of_bound);
    CHECK(e.nrm_ulp <= 2.0, "%s: normals within 2 ulp of Q1.14: max %.3f ulp", name, e.nrm_ulp);
    CHECK(st.transformed == q->m.nvert && e.distinct == st.transformed,
          "%s: %u vertices transformed once each (%u referenced)", name, st.transformed,
          referenced(&q->m));
    CHECK(records_sane(&sink, pr.width, pr.height),
          "%s: every record front-facing and inside the guard band", name);
    area = records_area(&sink);
    ref = mesh_ref_area(q, &mv, &pr);
    CHECK(fabs(area - ref) <= 1e-3 * ref + 1.0, "%s: screen area %.1f px^2, double clipper %.1f",
          name, area, ref);
    if (with_small_cache) {
        (void)vx_cache_init(&c, slots_small, 256);
        sink_reset(&sink);
        rc = vx_draw(&q->m, &v, &c, collect, &sink, &st2);
        CHECK(rc == 0 && sink.crc == crc && st2.emitted == st.emitted,
              "%s: a 256-slot direct-mapped cache emits the same records (%u transforms, "
              "%.2f per vertex)",
              name, st2.transformed, (double)st2.transformed / st.transformed);
    }
}

static int
load_fit(const char *spec, struct mesh *d, struct vref_mesh *q, struct vref_camera *cam,
         int32_t extent, int force32)
{
    int rc = mesh_load(spec, d);

    CHECK(rc == 0, "%s loads", spec);
    if (rc != 0) {
        return -1;
    }
    rc = vref_mesh_from(q, d, extent, force32);
    CHECK(rc == 0, "%s: %zu vertices, %zu triangles, %d-bit indices, checked", spec, d->nvert,
          d->ntri, q->m.idx_bits);
    vref_fit(d, W, H, cam);
    return rc;
}

static void
test_real_meshes(void)
{
    static const char *specs[] = {MODELS "/OBJ/WusonOBJ.obj", MODELS "/OFF/Wuson.off",
                                  "torus:96", "sphere:512"};

    for (size_t s = 0; s < sizeof(specs) / sizeof(specs[0]); s++) {
        struct mesh d;
        struct vref_mesh q;
        struct vref_camera cam;
        char name[160];

        if (load_fit(specs[s], &d, &q, &cam, EXTENT, 0) != 0) {
            continue;
        }
        const char *base = strrchr(specs[s], '/') ? strrchr(specs[s], '/') + 1 : specs[s];

        snprintf(name, sizeof(name), "%s front", base);
        check_scene(name, &q, &cam, 1.0, 1);
        orbit(&cam, 35, 25);
        snprintf(name, sizeof(name), "%s orbit 35/25", base);
        check_scene(name, &q, &cam, 1.0, 0);
        if (d.nvert > 65536) {
            /* the triangles of the first 65536 vertices, with 16-bit indices up to 65535 */
            struct vref_mesh q16 = q;
            uint16_t *i16 = calloc(3 * d.ntri, 2);
            uint32_t nt = 0, bad, top = 0;

            for (uint32_t t = 0; t < q.m.ntri; t++) {
                uint32_t a = tri_index(&q.m, t, 0), b = tri_index(&q.m, t, 1),
                         c = tri_index(&q.m, t, 2);

                if (a < 65536 && b < 65536 && c < 65536) {
                    i16[3 * nt] = (uint16_t)a;
                    i16[3 * nt + 1] = (uint16_t)b;
                    i16[3 * nt + 2] = (uint16_t)c;
                    top = a > top ? a : top;
                    top = b > top ? b : top;
                    top = c > top ? c : top;
                    nt++;
                }
            }
            q16.m.idx = i16;
            q16.m.idx_bits = 16;
            q16.m.ntri = nt;
            q16.m.nvert = 65536;
            CHECK(vx_mesh_check(&q16.m, &bad) == 0 && top == 65535,
                  "sphere:512 cut to 65,536 vertices: 16-bit indices up to %u", top);
            check_scene("sphere:512 16-bit", &q16, &cam, 1.0, 1);
            free(i16);
        }
        vref_mesh_free(&q);
        mesh_free(&d);
    }
}

/* A floor y = -1 from x, z in [-20, 20] (eye at the origin looking along -z): half of it
 * behind the eye, a row of vertices exactly on the near plane. */
static void
floor_mesh(struct mesh *d, int nx)
{
    int n = nx + 1;

    memset(d, 0, sizeof(*d));
    d->nvert = (size_t)n * n;
    d->ntri = (size_t)nx * nx * 2;
    d->pos = calloc(d->nvert, sizeof(*d->pos));
    d->nrm = calloc(d->nvert, sizeof(*d->nrm));
    d->idx = calloc(d->ntri, sizeof(*d->idx));
    for (int j = 0; j < n; j++) {
        for (int i = 0; i < n; i++) {
            double *p = d->pos[j * n + i];

            p[0] = -20 + 40.0 * i / nx;
            p[1] = -1;
            p[2] = -20 + 40.0 * j / nx;
            d->nrm[j * n + i][1] = 1;
        }
    }
    for (int j = 0, t = 0; j < nx; j++) {
        for (int i = 0; i < nx; i++, t += 2) {
            uint32_t a = (uint32_t)(j * n + i), b = a + 1, c = a + (uint32_t)n, e = c + 1;

            /* counter-clockwise seen from above (+y): a, c, b then b, c, e */
            d->idx[t][0] = a, d->idx[t][1] = c, d->idx[t][2] = b;
            d->idx[t + 1][0] = b, d->idx[t + 1][1] = c, d->idx[t + 1][2] = e;
        }
    }
}

static void
free_dmesh(struct mesh *d)
{
    free(d->pos);
    free(d->nrm);
    free(d->idx);
}

static void
test_near_plane(void)
{
    struct mesh d;
    struct vref_mesh q;
    struct vref_camera cam = {.eye = {0, 0, 0}, .target = {0, 0, -1}, .up = {0, 1, 0},
                              .fov_deg = 60, .near = 2.0, .far = 60, .width = W, .height = H};
    struct vx_modelview mv;
    struct vx_projection pr;
    struct vx_view v;
    struct vx_cache c;
    struct vx_stats st;
    int on_near = 0, behind = 0, zero_z = 0;

    floor_mesh(&d, 40); /* grid step 1: rows at z = -2 lie on the near plane */
    (void)vref_mesh_from(&q, &d, EXTENT, 0);
    /* the integer mesh's origin is the box centre (0, -1, 0); the grid is exact */
    check_scene("floor through the near plane", &q, &cam, 1.0, 1);
    vref_matrices(&q, &cam, 1.0, &mv, &pr);
    (void)vx_view_prepare(&v, &q.m, &mv, &pr);
    (void)vx_cache_init(&c, slots_small, 256);
    for (uint32_t i = 0; i < q.m.nvert; i++) {
        int32_t vv[3];

        /* through the stage's own transform: W exactly near, or below it */
        vv[2] = mv.t[2] + (int32_t)(((int64_t)mv.m[2][0] * q.pos[i][0] +
                                     (int64_t)mv.m[2][1] * q.pos[i][1] +
                                     (int64_t)mv.m[2][2] * q.pos[i][2] + (1 << 29)) >> 30);
        on_near += vv[2] == pr.near;
        behind += vv[2] < pr.near;
    }
    sink_reset(&sink);
    (void)vx_draw(&q.m, &v, &c, collect, &sink, &st);
    for (size_t i = 0; i < sink.n; i++) {
        for (int k = 0; k < 3; k++) {
            zero_z += sink.t[i].v[k].z == 0;
        }
    }
    CHECK(on_near > 0 && behind > 0 && zero_z > 0 && st.clipped > 0,
          "floor: %d vertices on the near plane, %d behind it; %d emitted vertices at depth 0, "
          "%u triangles clipped",
          on_near, behind, zero_z, st.clipped);
    vref_mesh_free(&q);
    free_dmesh(&d);
}

/* One triangle with k of its vertices behind the near plane: 2 triangles for k = 1, 1 for 2;
 * the cut vertices at depth 0 with the normals interpolated in view space. */
static void
test_single_cuts(void)
{
    for (int k = 1; k <= 2; k++) {
        static double pos[3][3], nrm[3][3];
        static uint32_t idx[1][3] = {{0, 1, 2}};
        struct mesh d = {.nvert = 3, .ntri = 1, .pos = pos, .nrm = nrm, .idx = idx};
        struct vref_mesh q;
        struct vref_camera cam = {.eye = {0, 0, 0}, .target = {0, 0, -1}, .up = {0, 1, 0},
                                  .fov_deg = 60, .near = 1.0, .far = 100, .width = W,
                                  .height = H};
        struct vx_modelview mv;
        struct vx_projection pr;
        struct vx_view v;
        struct vx_cache c;
        struct vx_stats st;
        double nerr = 0;
        int cut_ok = 1;

        /* a counter-clockwise (seen from +y) floor triangle y = -1; vertex normals differ */
        double z[3] = {-5, -5, -5};

        z[0] = 2.0; /* behind the eye */
        if (k == 2) {
            z[1] = 0.5; /* between the eye and the near plane */
        }
        pos[0][0] = 0, pos[0][1] = -1, pos[0][2] = z[0];
        pos[1][0] = 3, pos[1][1] = -1, pos[1][2] = z[1];
        pos[2][0] = -3, pos[2][1] = -1, pos[2][2] = z[2];
        if (k == 2) {
            pos[1][0] = -3, pos[2][0] = 3; /* keep it counter-clockwise from above */
            pos[1][2] = 0.5, pos[2][2] = -5;
        }
        for (int i = 0; i < 3; i++) {
            double n[3] = {0.3 * (i - 1), 1, 0.2 * i}, l = sqrt(n[0] * n[0] + 1 + n[2] * n[2]);

            for (int j = 0; j < 3; j++) {
                nrm[i][j] = n[j] / l;
            }
        }
        /* orient: a x c ... make the winding counter-clockwise seen from above */
        {
            double u[3], w[3];

            for (int j = 0; j < 3; j++) {
                u[j] = pos[1][j] - pos[0][j];
                w[j] = pos[2][j] - pos[0][j];
            }
            if (u[2] * w[0] - u[0] * w[2] < 0) {
                idx[0][1] = 2, idx[0][2] = 1;
            } else {
                idx[0][1] = 1, idx[0][2] = 2;
            }
        }
        (void)vref_mesh_from(&q, &d, 1 << 22, 0); /* far = 100 model units: in range */
        vref_matrices(&q, &cam, 1.0, &mv, &pr);
        (void)vx_view_prepare(&v, &q.m, &mv, &pr);
        (void)vx_cache_init(&c, slots_small, 256);
        sink_reset(&sink);
        (void)vx_draw(&q.m, &v, &c, collect, &sink, &st);
        /* reference: the cut points of the edges from the behind vertices, in double */
        for (size_t t = 0; t < sink.n; t++) {
            for (int j = 0; j < 3; j++) {
                if (sink.t[t].v[j].z != 0) {
                    continue;
                }
                /* find the edge whose cut projects here */
                double best = 1e9, bn = 1e9;

                for (int a = 0; a < 3; a++) {
                    for (int b = 0; b < 3; b++) {
                        struct vref_vert ra, rb;
                        double ta, p[3], n[3], l, x, y, e;

                        vref_vertex(&q, &mv, &pr, (uint32_t)a, &ra);
                        vref_vertex(&q, &mv, &pr, (uint32_t)b, &rb);
                        if (!(ra.v[2] >= pr.near && rb.v[2] < pr.near)) {
                            continue;
                        }
                        ta = (ra.v[2] - pr.near) / (ra.v[2] - rb.v[2]);
                        for (int i = 0; i < 3; i++) {
                            p[i] = ra.v[i] + ta * (rb.v[i] - ra.v[i]);
                            n[i] = ra.n[i] + ta * (rb.n[i] - ra.n[i]);
                        }
                        l = sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
                        x = pr.width / 2.0 + pr.focal / 65536.0 * p[0] / p[2];
                        y = pr.height / 2.0 + pr.focal / 65536.0 * p[1] / p[2];
                        e = fmax(fabs(sink.t[t].v[j].x / 16.0 - x),
                                 fabs(sink.t[t].v[j].y / 16.0 - y));
                        if (e < best) {
                            best = e;
                            bn = 0;
                            for (int i = 0; i < 3; i++) {
                                bn = fmax(bn, fabs(sink.t[t].v[j].n[i] - n[i] / l * 16384));
                            }
                        }
                    }
                }
                cut_ok &= best <= 1.0 / 16;
                nerr = fmax(nerr, bn);
            }
        }
        CHECK(sink.n == (size_t)(k == 1 ? 2 : 1) && st.clipped == 1 && cut_ok && nerr <= 2.0,
              "a triangle with %d vertices behind the near plane: %zu triangles, cut points "
              "within 1/16 px, their normals within %.2f ulp of the interpolated normal",
              k, sink.n, nerr);
        vref_mesh_free(&q);
    }
}

static void
test_cameras(void)
{
    struct mesh d;
    struct vref_mesh q;
    struct vref_camera cam, c2;

    if (load_fit(MODELS "/OBJ/WusonOBJ.obj", &d, &q, &cam, EXTENT, 0) != 0) {
        return;
    }
    /* the eye inside the mesh, looking about */
    c2 = cam;
    memcpy(c2.eye, c2.target, sizeof(c2.eye));
    c2.target[2] -= 1;
    c2.target[0] += 0.3;
    c2.near = (cam.far - cam.near) * 1e-3;
    check_scene("WusonOBJ, the eye inside", &q, &c2, 1.0, 0);
    /* far away: a few pixels, degenerate triangles after projection */
    c2 = cam;
    c2.eye[2] = cam.target[2] + (cam.eye[2] - cam.target[2]) * 60;
    c2.far = (c2.eye[2] - cam.target[2]) * 1.2;
    c2.near = c2.far * 0.5;
    check_scene("WusonOBJ, 60x farther (a few px)", &q, &c2, 1.0 / 64, 0);
    /* at the eye: almost all outside the guard band or behind the near plane */
    c2 = cam;
    c2.eye[2] = cam.target[2] + (cam.eye[2] - cam.target[2]) * 0.25;
    c2.near = (cam.far - cam.near) * 1e-4;
    check_scene("WusonOBJ, 4x closer (beyond the guard band)", &q, &c2, 1.0, 0);
    vref_mesh_free(&q);
    mesh_free(&d);
}

/* The same sphere at model scales 1e-6 and 1e9 and integer extents 2^16 and VX_POS_MAX. */
static void
test_scales(void)
{
    static const double scales[] = {1e-6, 1e9};
    struct mesh d;

    for (size_t s = 0; s < 2; s++) {
        struct vref_mesh q;
        struct vref_camera cam;
        char name[64];

        (void)mesh_load("sphere:48", &d);
        for (size_t i = 0; i < d.nvert; i++) {
            for (int k = 0; k < 3; k++) {
                d.pos[i][k] = d.pos[i][k] * scales[s] + 3 * scales[s];
            }
        }
        (void)vref_mesh_from(&q, &d, EXTENT, 0);
        vref_fit(&d, W, H, &cam);
        orbit(&cam, 10, 10);
        snprintf(name, sizeof(name), "sphere at model scale %g", scales[s]);
        check_scene(name, &q, &cam, 1.0, 0);
        vref_mesh_free(&q);
        mesh_free(&d);
    }
    {
        struct vref_mesh q;
        struct vref_camera cam;
        char name[96];

        /* a coarse integer mesh: depth resolution follows the view unit (bound in err_z) */
        (void)mesh_load("sphere:48", &d);
        (void)vref_mesh_from(&q, &d, 1 << 16, 0);
        vref_fit(&d, W, H, &cam);
        orbit(&cam, 10, 10);
        snprintf(name, sizeof(name), "sphere, extent 2^16, view unit 1/1.99");
        check_scene(name, &q, &cam, 1.99, 0);
        vref_mesh_free(&q);
        mesh_free(&d);
    }
    {
        struct vref_mesh q;
        struct vref_camera cam;
        struct vx_modelview mv;
        struct vx_projection pr;
        struct vx_view v;

        (void)mesh_load("sphere:48", &d);
        (void)vref_mesh_from(&q, &d, VX_POS_MAX, 1);
        vref_fit(&d, W, H, &cam);
        int rc;

        vref_matrices(&q, &cam, 0.5, &mv, &pr);
        rc = vx_view_prepare(&v, &q.m, &mv, &pr);
        CHECK(rc == -EDOM || rc == -ERANGE,
              "positions of VX_POS_MAX, view unit 1/2: the eye's distance passes VX_VIEW_MAX, "
              "refused (%d)", rc);
        check_scene("sphere, positions up to VX_POS_MAX, view unit 1/4", &q, &cam, 0.25, 0);
        vref_mesh_free(&q);
        mesh_free(&d);
    }
}

/* Edge-on faces (their plane through the eye) and zero-area faces are never emitted. */
static void
test_degenerate(void)
{
    static double pos[6][3] = {{-1, 0, -5}, {1, 0, -5}, {0, 0, -8},  /* plane y = 0: edge-on */
                               {0, 1, -5},  {0, 1, -5}, {1, 2, -6}}; /* two equal vertices */
    static double nrm[6][3] = {{0, 1, 0}, {0, 1, 0}, {0, 1, 0}, {0, 0, 1}, {0, 0, 1}, {0, 0, 1}};
    static uint32_t idx[4][3] = {{0, 1, 2}, {0, 2, 1}, {3, 4, 5}, {5, 5, 5}};
    struct mesh d = {.nvert = 6, .ntri = 4, .pos = pos, .nrm = nrm, .idx = idx};
    struct vref_mesh q;
    struct vref_camera cam = {.eye = {0, 0, 0}, .target = {0, 0, -1}, .up = {0, 1, 0},
                              .fov_deg = 40, .near = 1, .far = 20, .width = W, .height = H};
    struct vx_modelview mv;
    struct vx_projection pr;
    struct vx_view v;
    struct vx_cache c;
    struct vx_stats st;

    (void)vref_mesh_from(&q, &d, EXTENT, 0);
    vref_matrices(&q, &cam, 1.0, &mv, &pr);
    (void)vx_view_prepare(&v, &q.m, &mv, &pr);
    (void)vx_cache_init(&c, slots_small, 256);
    sink_reset(&sink);
    (void)vx_draw(&q.m, &v, &c, collect, &sink, &st);
    CHECK(sink.n == 0 && st.culled == 4, "edge-on and zero-area faces: %zu emitted, %u culled",
          sink.n, st.culled);
    vref_mesh_free(&q);
}

static void
test_bad_input(void)
{
    static int32_t pos[3][3] = {{0, 0, 0}, {100, 0, 0}, {0, 100, 0}};
    static int16_t nrm[3][3] = {{0, 0, 16384}, {0, 0, 16384}, {0, 0, 16384}};
    static uint16_t idx[6] = {0, 1, 2, 0, 2, 3};
    struct vx_mesh m = {.nvert = 3, .ntri = 2, .pos = pos, .nrm = nrm, .idx = idx,
                        .idx_bits = 16};
    struct vx_modelview mv = {{{1 << 30, 0, 0}, {0, 1 << 30, 0}, {0, 0, 1 << 30}}, {0, 0, 1000}};
    struct vx_projection pr = {.focal = 300u << 16, .near = 100, .far = 5000, .width = W,
                               .height = H};
    struct vx_view v;
    struct vx_cache c;
    struct vx_stats st;
    uint32_t bad;
    int rc;

    rc = vx_mesh_check(&m, &bad);
    CHECK(rc == -ERANGE && bad == 1 && !m.checked, "index 3 of 3 vertices: -ERANGE, triangle %u",
          bad);
    rc = vx_draw(&m, &v, &c, collect, &sink, &st);
    CHECK(rc == -EINVAL, "an unchecked mesh is not drawn (%d)", rc);
    rc = vx_view_prepare(&v, &m, &mv, &pr);
    CHECK(rc == -EINVAL, "nor prepared (%d)", rc);
    m.ntri = 1;
    m.idx_bits = 8;
    CHECK(vx_mesh_check(&m, &bad) == -EINVAL, "8-bit indices: -EINVAL");
    m.idx_bits = 16;
    pos[2][1] = VX_POS_MAX + 1;
    rc = vx_mesh_check(&m, &bad);
    CHECK(rc == -ERANGE && bad == (0x80000000u | 2), "a position beyond VX_POS_MAX: -ERANGE");
    pos[2][1] = 100;
    CHECK(vx_mesh_check(&m, &bad) == 0, "the fixed mesh checks");
    CHECK(vx_view_prepare(&v, &m, &mv, &pr) == 0, "identity view prepares");
    mv.m[2][0] = 1 << 30;
    mv.m[2][2] = 0;
    mv.m[2][1] = 0;
    mv.m[0][0] = 1 << 30;
    CHECK(vx_view_prepare(&v, &m, &mv, &pr) == -EDOM, "a singular model-view: -EDOM");
    mv.m[2][0] = 0;
    mv.m[2][2] = 1 << 30;
    mv.t[0] = VX_VIEW_MAX - 50; /* plus x up to 100 */
    CHECK(vx_view_prepare(&v, &m, &mv, &pr) == -EDOM, "view coordinates past VX_VIEW_MAX: -EDOM");
    mv.t[0] = 0;
    pr.near = 5000;
    CHECK(vx_view_prepare(&v, &m, &mv, &pr) == -ERANGE, "near == far: -ERANGE");
    pr.near = 4;
    CHECK(vx_view_prepare(&v, &m, &mv, &pr) == -ERANGE, "near below VX_NEAR_MIN: -ERANGE");
    pr.near = 100;
    pr.focal = 1u << 15;
    CHECK(vx_view_prepare(&v, &m, &mv, &pr) == -ERANGE, "focal of half a pixel: -ERANGE");
    pr.focal = 300u << 16;
    pr.width = VX_VIEWPORT_MAX + 1;
    CHECK(vx_view_prepare(&v, &m, &mv, &pr) == -ERANGE, "a viewport beyond 1536 px: -ERANGE");
    pr.width = W;
    CHECK(vx_cache_init(&c, slots_small, 100) == -EINVAL, "a cache of 100 slots: -EINVAL");
    /* a mirror: the normal matrix keeps normals pointing the same way relative to the faces */
    mv.m[0][0] = -(1 << 30);
    CHECK(vx_view_prepare(&v, &m, &mv, &pr) == 0 && v.nm[2][2] > 0,
          "a mirrored model-view prepares, the normal matrix's z row keeps +z");
    mv.m[0][0] = 1 << 30;
    (void)vx_view_prepare(&v, &m, &mv, &pr);
    (void)vx_cache_init(&c, slots_small, 256);
    /* the triangle is counter-clockwise in y-up model space: y down on the screen makes it
     * clockwise there, so it is a back face here; flip it */
    idx[1] = 2;
    idx[2] = 1;
    (void)vx_mesh_check(&m, &bad);
    sink_reset(&sink);
    sink.stop_after = 1;
    m.ntri = 2;
    idx[3] = 0, idx[4] = 2, idx[5] = 1; /* the same face again */
    (void)vx_mesh_check(&m, &bad);
    rc = vx_draw(&m, &v, &c, collect, &sink, &st);
    CHECK(rc == -EIO && sink.n == 1 && st.tris == 1 && st.emitted == 1,
          "a callback's error stops the draw after that triangle and is returned (%d, %u read)",
          rc, st.tris);
}

/* WusonOBJ through the host tool's own view.c and quant.c (immediate) and through the stage
 * with the same camera (retained): the same records, vertex for vertex. */
static void
test_immediate(void)
{
    struct mesh d;
    struct vref_mesh q;
    struct vref_camera cam;
    struct view_opts o;
    struct screen s;
    struct vx_modelview mv;
    struct vx_projection pr;
    struct vx_view v;
    struct vx_cache c;
    struct vx_stats st;
    size_t matched = 0, j = 0, mine_only = 0, host_front = 0, host_flat = 0, host_back = 0;
    int dxy = 0, dn = 0;
    int64_t dz = 0;
    double extra_area = 0;

    if (load_fit(MODELS "/OBJ/WusonOBJ.obj", &d, &q, &cam, EXTENT, 0) != 0) {
        return;
    }
    view_opts_default(&o);
    if (view_project(&d, &o, &s) != 0) {
        CHECK(0, "the host tool projects WusonOBJ");
        return;
    }
    vref_matrices(&q, &cam, 1.0, &mv, &pr);
    (void)vx_view_prepare(&v, &q.m, &mv, &pr);
    slots_full = realloc(slots_full, pow2_at_least(q.m.nvert) * sizeof(*slots_full));
    (void)vx_cache_init(&c, slots_full, pow2_at_least(q.m.nvert));
    sink_reset(&sink);
    (void)vx_draw(&q.m, &v, &c, collect, &sink, &st);
    /* Both keep the mesh's order: walk the two lists together, a record of one side that
     * has no partner within the next few of the other is counted as unmatched. */
    for (size_t i = 0; i < s.ntri; i++) {
        struct msg_tri h;
        int found = 0;

        quant_tri(&s.tri[i], &h);
        for (size_t jj = j; jj < sink.n && jj < j + 8 && !found; jj++) {
            const struct msg_tri *r = &sink.t[jj];
            int exy = 0, en = 0;
            int64_t ez = 0;

            for (int k = 0; k < 3; k++) {
                int ex = abs(h.v[k].x - r->v[k].x), ey = abs(h.v[k].y - r->v[k].y);
                int64_t e = (int64_t)h.v[k].z - r->v[k].z;

                exy = ex > exy ? ex : exy;
                exy = ey > exy ? ey : exy;
                ez = llabs(e) > ez ? llabs(e) : ez;
                for (int a = 0; a < 3; a++) {
                    int e2 = abs(h.v[k].n[a] - r->v[k].n[a]);

                    en = e2 > en ? e2 : en;
                }
            }
            if (exy <= 1) {
                found = 1;
                matched++;
                for (size_t u = j; u < jj; u++) {
                    mine_only++;
                    extra_area = fmax(extra_area, -rec_d(&sink.t[u]) / 512.0);
                }
                j = jj + 1;
                dxy = exy > dxy ? exy : dxy;
                dn = en > dn ? en : dn;
                dz = ez > dz ? ez : dz;
            }
        }
        if (!found) {
            int64_t dd = rec_d(&h);

            host_front += dd < 0;
            host_flat += dd == 0;
            host_back += dd > 0;
        }
    }
    for (; j < sink.n; j++) {
        mine_only++;
        extra_area = fmax(extra_area, -rec_d(&sink.t[j]) / 512.0);
    }
    CHECK(host_front == 0 && mine_only <= sink.n / 100 && extra_area <= 1.0,
          "WusonOBJ retained against immediate (host view.c + quant.c): %zu of %zu / %zu "
          "records match; unmatched: host %zu with D < 0, %zu with D == 0 (setup drops them), "
          "%zu with D > 0 (slivers); stage %zu (slivers the host culled in 3D, at most %.3f px^2)",
          matched, s.ntri, sink.n, host_front, host_flat, host_back, mine_only, extra_area);
    CHECK(dxy <= 1 && dn <= 2 && dz <= 256,
          "matched records: positions within %d/16 px, depth within %lld units of Q0.32, "
          "normals within %d ulp", dxy, (long long)dz, dn);
    screen_free(&s);
    vref_mesh_free(&q);
    mesh_free(&d);
}

/* vx_clz32 (byte table) against q_clz32 at every power of two and its neighbours. */
static void
test_clz(void)
{
    int bad = 0;

    for (int b = 0; b < 32; b++) {
        uint32_t x = 1u << b;
        uint32_t xs[3] = {x, x | (x - 1), x + (x >> 1)};

        for (int k = 0; k < 3; k++) {
            bad += vx_clz32(xs[k]) != q_clz32(xs[k]);
        }
    }
    for (uint32_t x = 1; x < 70000; x++) {
        bad += vx_clz32(x) != q_clz32(x);
    }
    CHECK(bad == 0, "vx_clz32 agrees with q_clz32 (%d differences)", bad);
}

static void
test_recip(void)
{
    double worst = 0;

    for (uint64_t m = 1ull << 31; m < (1ull << 32); m += 7919) {
        double exact = 9223372036854775808.0 / (double)m;
        double rel = fabs(fx_recip63((uint32_t)m) - exact) / exact;

        worst = fmax(worst, rel);
    }
    worst = fmax(worst, fabs(fx_recip63(0xffffffffu) - 9223372036854775808.0 / 4294967295.0) /
                            (9223372036854775808.0 / 4294967295.0));
    CHECK(worst < 1.0 / (1 << 29), "fx_recip63: relative error %.3g < 2^-29 over [2^31, 2^32)",
          worst);
}

int
main(void)
{
    test_recip();
    test_clz();
    test_bad_input();
    test_degenerate();
    test_single_cuts();
    test_near_plane();
    test_scales();
    test_cameras();
    test_real_meshes();
    test_immediate();
    free(slots_full);
    free(sink.t);
    return check_done() != 0;
}
