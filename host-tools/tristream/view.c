/*
 * host-tools/tristream/view.c - camera, culling, clipping and projection (see view.h).
 *
 * Clip space here is (X, Y, W) = (x_view * focal, -y_view * focal, z_view), so a pixel is
 * (width/2 + X/W, height/2 + Y/W): y is flipped to point down and W is the view depth. Every
 * clip plane is linear in (X, Y, W), so Sutherland-Hodgman interpolation along an edge is the
 * exact 3D interpolation, for the normals too.
 */
#include "host-tools/tristream/view.h"

#include <math.h>
#include <string.h>

#include "host-tools/tristream/tool.h"

#define CLIP_PLANES 6
#define CLIP_MAX_VERTS (3 + CLIP_PLANES)

struct cvert {
    double X, Y, W;
    double n[3];
};

struct camera {
    double eye[3], r[3], u[3], f[3];
    double focal, near, far;
    double cx, cy;        /* framebuffer centre */
    double gx0, gx1, gy0, gy1; /* guard band, pixels */
};

static double
dot3(const double a[3], const double b[3])
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void
cross3(const double a[3], const double b[3], double out[3])
{
    double t[3] = {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                   a[0] * b[1] - a[1] * b[0]};

    memcpy(out, t, sizeof(t));
}

static int
normalize3(double v[3])
{
    double l = sqrt(dot3(v, v));

    if (!(l > 0.0) || !isfinite(l)) {
        return -1;
    }
    v[0] /= l;
    v[1] /= l;
    v[2] /= l;
    return 0;
}

void
view_opts_default(struct view_opts *o)
{
    memset(o, 0, sizeof(*o));
    o->width = SCREEN_DEFAULT_WIDTH;
    o->height = SCREEN_DEFAULT_HEIGHT;
    o->fov_deg = 40.0;
    o->up[1] = 1.0;
    o->cull = 1;
}

/* R = Rz * Ry * Rx: rotate about x first. */
static void
rotation(const double deg[3], double m[3][3])
{
    double cx = cos(deg[0] * M_PI / 180), sx = sin(deg[0] * M_PI / 180);
    double cy = cos(deg[1] * M_PI / 180), sy = sin(deg[1] * M_PI / 180);
    double cz = cos(deg[2] * M_PI / 180), sz = sin(deg[2] * M_PI / 180);

    m[0][0] = cz * cy;
    m[0][1] = cz * sy * sx - sz * cx;
    m[0][2] = cz * sy * cx + sz * sx;
    m[1][0] = sz * cy;
    m[1][1] = sz * sy * sx + cz * cx;
    m[1][2] = sz * sy * cx - cz * sx;
    m[2][0] = -sy;
    m[2][1] = cy * sx;
    m[2][2] = cy * cx;
}

static void
mat_apply(double m[3][3], const double v[3], double out[3])
{
    double t[3];
    int i;

    for (i = 0; i < 3; i++) {
        t[i] = m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2];
    }
    memcpy(out, t, sizeof(t));
}

static void
model_point(double m[3][3], const double c[3], const double p[3], double out[3])
{
    double d[3] = {p[0] - c[0], p[1] - c[1], p[2] - c[2]};

    mat_apply(m, d, out);
    out[0] += c[0];
    out[1] += c[1];
    out[2] += c[2];
}

/* r and u from cam->f and UP (any perpendicular when looking along UP). */
static int
basis(struct camera *cam, const double up[3])
{
    cross3(cam->f, up, cam->r);
    if (normalize3(cam->r)) {
        double alt[3] = {1.0, 0.0, 0.0};

        cross3(cam->f, alt, cam->r);
        if (normalize3(cam->r)) {
            return tool_error(EXIT_USAGE, "cannot build a camera basis");
        }
    }
    cross3(cam->r, cam->f, cam->u);
    return 0;
}

/* The nearest distance from TARGET along -f at which every vertex projects within tan_h and
 * tan_v of the axis (the eye stays in front of every vertex). */
static double
fit_distance(const struct mesh *mesh, double rot[3][3], const double c[3],
             const struct camera *cam, const double target[3], double tan_h, double tan_v,
             double radius)
{
    double dist = 0.0;
    size_t i;

    for (i = 0; i < mesh->nvert; i++) {
        double p[3], d[3], x, y, z;

        model_point(rot, c, mesh->pos[i], p);
        d[0] = p[0] - target[0];
        d[1] = p[1] - target[1];
        d[2] = p[2] - target[2];
        x = dot3(d, cam->r);
        y = dot3(d, cam->u);
        z = -dot3(d, cam->f); /* toward the eye */
        dist = fmax(dist, z + fmax(fabs(x) / tan_h, fabs(y) / tan_v));
        dist = fmax(dist, z + 1e-3 * radius);
    }
    return dist;
}

/* VIEW_FIT_FRAME: moves TARGET sideways so the projected bounds are centred (unless the user
 * gave the target: FIXED), and sets the eye at the fit distance. A few rounds: each shift
 * changes the perspective a little. */
static void
fit_frame(const struct mesh *mesh, double rot[3][3], const double c[3], struct camera *cam,
          double target[3], int fixed, double halfh, double halfv, double radius)
{
    double tan_h = tan(halfh) * VIEW_FIT_MARGIN, tan_v = tan(halfv) * VIEW_FIT_MARGIN, dist;
    int round, k;
    size_t i;

    for (round = 0;; round++) {
        double lo[2] = {INFINITY, INFINITY}, hi[2] = {-INFINITY, -INFINITY};

        dist = fit_distance(mesh, rot, c, cam, target, tan_h, tan_v, radius);
        if (round == 4 || fixed) {
            break;
        }
        for (i = 0; i < mesh->nvert; i++) {
            double p[3], d[3], w, uv[2];

            model_point(rot, c, mesh->pos[i], p);
            for (k = 0; k < 3; k++) {
                d[k] = p[k] - (target[k] - dist * cam->f[k]);
            }
            w = dot3(d, cam->f);
            uv[0] = dot3(d, cam->r) / w;
            uv[1] = dot3(d, cam->u) / w;
            for (k = 0; k < 2; k++) {
                lo[k] = fmin(lo[k], uv[k]);
                hi[k] = fmax(hi[k], uv[k]);
            }
        }
        for (k = 0; k < 3; k++) {
            target[k] += dist * (0.5 * (lo[0] + hi[0]) * cam->r[k] +
                                 0.5 * (lo[1] + hi[1]) * cam->u[k]);
        }
    }
    for (k = 0; k < 3; k++) {
        cam->eye[k] = target[k] - dist * cam->f[k];
    }
}

/* Near and far planes around the vertices' view depths (VIEW_FIT_FRAME) or around the
 * bounding sphere (VIEW_FIT_SPHERE). */
static int
depth_range(const struct mesh *mesh, const struct view_opts *o, double rot[3][3],
            const double c[3], double radius, struct camera *cam)
{
    double dmin = INFINITY, dmax = -INFINITY, pad;
    size_t i;

    if (o->fit == VIEW_FIT_SPHERE) {
        double d[3] = {c[0] - cam->eye[0], c[1] - cam->eye[1], c[2] - cam->eye[2]};
        double dc = dot3(d, cam->f);

        /* Written as before the frame fit, so the bench's depths stay bit-identical. */
        dmin = dc - 1.01 * radius;
        cam->far = dc + 1.01 * radius;
    } else {
        for (i = 0; i < mesh->nvert; i++) {
            double p[3], d[3];

            model_point(rot, c, mesh->pos[i], p);
            d[0] = p[0] - cam->eye[0];
            d[1] = p[1] - cam->eye[1];
            d[2] = p[2] - cam->eye[2];
            dmin = fmin(dmin, dot3(d, cam->f));
            dmax = fmax(dmax, dot3(d, cam->f));
        }
        pad = 0.01 * (dmax - dmin) + 1e-6 * radius;
        dmin -= pad;
        cam->far = dmax + pad;
    }
    if (!(cam->far > 0.0)) {
        return tool_error(EXIT_INPUT, "the mesh is behind the camera");
    }
    /* A near plane closer than far/1e4 would waste the 24-bit depth range. */
    cam->near = fmax(dmin, cam->far * 1e-4);
    return 0;
}

static int
setup_camera(const struct mesh *mesh, const struct view_opts *o, double rot[3][3],
             const double c[3], struct camera *cam)
{
    double radius = 0.0, target[3], halfv, halfh;
    size_t i;
    int rc;

    for (i = 0; i < mesh->nvert; i++) {
        double p[3], d[3];

        model_point(rot, c, mesh->pos[i], p);
        d[0] = p[0] - c[0];
        d[1] = p[1] - c[1];
        d[2] = p[2] - c[2];
        radius = fmax(radius, sqrt(dot3(d, d)));
    }
    if (!(radius > 0.0)) {
        return tool_error(EXIT_INPUT, "the mesh has no extent (all vertices coincide)");
    }
    memcpy(target, o->have_target ? o->target : c, sizeof(target));
    halfv = o->fov_deg * M_PI / 360.0;
    halfh = atan(tan(halfv) * o->width / o->height);
    if (o->have_eye) {
        memcpy(cam->eye, o->eye, sizeof(cam->eye));
        cam->f[0] = target[0] - cam->eye[0];
        cam->f[1] = target[1] - cam->eye[1];
        cam->f[2] = target[2] - cam->eye[2];
        if (normalize3(cam->f)) {
            return tool_error(EXIT_USAGE, "the eye and the target coincide");
        }
    } else {
        cam->f[0] = cam->f[1] = 0.0;
        cam->f[2] = -1.0;
    }
    rc = basis(cam, o->up);
    if (rc) {
        return rc;
    }
    if (!o->have_eye && o->fit == VIEW_FIT_SPHERE) {
        /* The bounding sphere touches the narrower side of the view frustum. */
        double dist = 1.05 * radius / sin(fmin(halfv, halfh));

        memcpy(cam->eye, target, sizeof(cam->eye));
        cam->eye[2] += dist;
    } else if (!o->have_eye) {
        fit_frame(mesh, rot, c, cam, target, o->have_target, halfh, halfv, radius);
    }
    cam->focal = 0.5 * o->height / tan(halfv);
    cam->cx = 0.5 * o->width;
    cam->cy = 0.5 * o->height;
    cam->gx0 = -VIEW_GUARD;
    cam->gy0 = -VIEW_GUARD;
    cam->gx1 = o->width + VIEW_GUARD;
    cam->gy1 = o->height + VIEW_GUARD;
    return depth_range(mesh, o, rot, c, radius, cam);
}

/* Signed distance of V to clip plane K (>= 0 inside). */
static double
plane_dist(const struct camera *cam, int k, const struct cvert *v)
{
    switch (k) {
    case 0:
        return v->W - cam->near;
    case 1:
        return cam->far - v->W;
    case 2:
        return v->X - (cam->gx0 - cam->cx) * v->W;
    case 3:
        return (cam->gx1 - cam->cx) * v->W - v->X;
    case 4:
        return v->Y - (cam->gy0 - cam->cy) * v->W;
    default:
        return (cam->gy1 - cam->cy) * v->W - v->Y;
    }
}

static void
lerp(const struct cvert *a, const struct cvert *b, double t, struct cvert *out)
{
    int i;

    out->X = a->X + t * (b->X - a->X);
    out->Y = a->Y + t * (b->Y - a->Y);
    out->W = a->W + t * (b->W - a->W);
    for (i = 0; i < 3; i++) {
        out->n[i] = a->n[i] + t * (b->n[i] - a->n[i]);
    }
}

/* Sutherland-Hodgman against all planes; returns the vertex count of the result (0 if gone)
 * and sets *cut when any plane cut the polygon. */
static int
clip(const struct camera *cam, struct cvert *poly, int n, int *cut)
{
    struct cvert tmp[CLIP_MAX_VERTS];
    int k, i, m;

    *cut = 0;
    for (k = 0; k < CLIP_PLANES && n > 0; k++) {
        m = 0;
        for (i = 0; i < n; i++) {
            const struct cvert *a = &poly[i], *b = &poly[(i + 1) % n];
            double da = plane_dist(cam, k, a), db = plane_dist(cam, k, b);

            if (da >= 0) {
                tmp[m++] = *a;
            }
            if ((da >= 0) != (db >= 0)) {
                lerp(a, b, da / (da - db), &tmp[m++]);
                *cut = 1;
            }
        }
        if (m < n) {
            *cut = 1;
        }
        memcpy(poly, tmp, (size_t)m * sizeof(*tmp));
        n = m;
    }
    return n < 3 ? 0 : n;
}

static void
project(const struct camera *cam, const struct cvert *c, struct screen_vertex *v)
{
    v->x = cam->cx + c->X / c->W;
    v->y = cam->cy + c->Y / c->W;
    /* Depth as a function of 1/W, so it is linear across the screen; near -> 0, far -> 1. */
    v->z = fmin(1.0, fmax(0.0, cam->far / (cam->far - cam->near) * (1.0 - cam->near / c->W)));
    memcpy(v->n, c->n, sizeof(v->n));
    if (normalize3(v->n)) {
        v->n[0] = v->n[1] = 0.0;
        v->n[2] = -1.0;
    }
    memset(v->rgb, 0, sizeof(v->rgb));
}

/* The model rotation, the box centre it turns about and the camera of view_project. */
static int
prepare(const struct mesh *mesh, const struct view_opts *o, double rot[3][3], double c[3],
        struct camera *cam)
{
    double lo[3], hi[3];
    size_t i;
    int k;

    rotation(o->have_rotate ? o->rotate : mesh->view_rotate, rot);
    for (k = 0; k < 3; k++) {
        lo[k] = hi[k] = mesh->pos[0][k];
    }
    for (i = 1; i < mesh->nvert; i++) {
        for (k = 0; k < 3; k++) {
            lo[k] = fmin(lo[k], mesh->pos[i][k]);
            hi[k] = fmax(hi[k], mesh->pos[i][k]);
        }
    }
    for (k = 0; k < 3; k++) {
        c[k] = 0.5 * (lo[k] + hi[k]);
    }
    return setup_camera(mesh, o, rot, c, cam);
}

int
view_camera(const struct mesh *mesh, const struct view_opts *o, struct view_camera *vc)
{
    struct camera cam;
    int k, rc = prepare(mesh, o, vc->rot, vc->c, &cam);

    if (rc) {
        return rc;
    }
    for (k = 0; k < 3; k++) {
        vc->eye[k] = cam.eye[k];
        vc->rows[0][k] = cam.r[k];
        vc->rows[1][k] = -cam.u[k];
        vc->rows[2][k] = cam.f[k];
    }
    vc->focal = cam.focal;
    vc->near = cam.near;
    vc->far = cam.far;
    return 0;
}

int
view_project(const struct mesh *mesh, const struct view_opts *o, struct screen *s)
{
    double rot[3][3], c[3];
    struct camera cam;
    size_t i, t;
    int k, rc;

    screen_init(s, o->width, o->height);
    rc = prepare(mesh, o, rot, c, &cam);
    if (rc) {
        return rc;
    }
    s->src_tris = mesh->ntri;
    for (t = 0; t < mesh->ntri; t++) {
        struct cvert poly[CLIP_MAX_VERTS];
        double p[3][3], e1[3], e2[3], fn[3], toeye[3];
        struct screen_tri tri;
        int n, cut;

        for (k = 0; k < 3; k++) {
            double d[3], nw[3];
            uint32_t vi = mesh->idx[t][k];

            model_point(rot, c, mesh->pos[vi], p[k]);
            mat_apply(rot, mesh->nrm[vi], nw);
            d[0] = p[k][0] - cam.eye[0];
            d[1] = p[k][1] - cam.eye[1];
            d[2] = p[k][2] - cam.eye[2];
            poly[k].X = dot3(d, cam.r) * cam.focal;
            poly[k].Y = -dot3(d, cam.u) * cam.focal;
            poly[k].W = dot3(d, cam.f);
            poly[k].n[0] = dot3(nw, cam.r);
            poly[k].n[1] = -dot3(nw, cam.u);
            poly[k].n[2] = dot3(nw, cam.f);
        }
        for (k = 0; k < 3; k++) {
            e1[k] = p[1][k] - p[0][k];
            e2[k] = p[2][k] - p[0][k];
            toeye[k] = cam.eye[k] - p[0][k];
        }
        cross3(e1, e2, fn);
        /* Exact for a perspective camera: the face is seen from the front iff the eye is on
         * the side its normal points to. Zero-area faces cover nothing and always go. */
        if (dot3(fn, fn) == 0.0 || (o->cull && dot3(fn, toeye) <= 0.0)) {
            s->culled++;
            continue;
        }
        n = clip(&cam, poly, 3, &cut);
        if (n == 0) {
            s->clipped_away++;
            continue;
        }
        if (cut) {
            s->clip_split++;
        }
        memset(&tri, 0, sizeof(tri));
        tri.kind = SCREEN_TRI_LIT;
        if (mesh->colored && mesh->colored[t]) {
            tri.colored = 1;
            memcpy(tri.color, mesh->rgb[t], sizeof(tri.color));
        }
        project(&cam, &poly[0], &tri.v[0]);
        for (i = 1; i + 1 < (size_t)n; i++) {
            project(&cam, &poly[i], &tri.v[1]);
            project(&cam, &poly[i + 1], &tri.v[2]);
            screen_push(s, &tri);
        }
    }
    if (s->ntri == 0) {
        return tool_error(EXIT_INPUT, "no triangle is visible (%zu culled, %zu clipped away)",
                          s->culled, s->clipped_away);
    }
    return 0;
}
