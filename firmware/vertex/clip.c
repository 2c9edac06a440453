/*
 * firmware/vertex/clip.c - triangles that cross a plane: Sutherland-Hodgman in homogeneous
 * (view) space against the near and far planes and the four guard-band planes, then the
 * projection, back-face culling and emission of the resulting fan (vertex.h).
 *
 * Planes, exact in int64 (>= 0 inside), with g = a guard edge minus the centre in Q12.4:
 *     near W - near, far far - W, guard +-(focal x - (g << 12) W) for x and likewise y
 * (focal UQ16.16 < 2^31 and |x| < 2^30: < 2^61; |g << 12| < 2^27, W < 2^30: < 2^57). Every
 * plane cuts the whole polygon, as the host tool does (view.c), so each output vertex is inside
 * all six. An edge is always cut from its inside end, t = d_in / (d_in - d_out) in Q0.32, so the
 * two triangles sharing an edge get the same point. Positions and Q1.30 normals are interpolated
 * linearly in view space (exact for attributes linear in 3D, as the planes are); a cut normal is
 * renormalized (fx_normalize3); a vertex of the input keeps its cached projection and normal, so
 * it is bit-identical to the unclipped path. A cut on the near or far plane gets W exactly.
 */
#include "firmware/fixed/fxmath.h"
#include "firmware/vertex/stage.h"

#define CLIP_MAX (3 + VX_PLANES)

struct cvert {
    int32_t v[3];
    int32_t n[3];                /* Q1.30 */
    const struct vx_vert *orig;  /* the cached input vertex, or NULL for a cut */
};

static int64_t
plane_dist(const struct vx_view *v, int k, const int32_t p[3])
{
    int64_t w = p[2];

    switch (k) {
    case 0:
        return w - v->near;
    case 1:
        return v->far - w;
    case 2:
        return (int64_t)v->focal * p[0] - (int64_t)((v->gx0 - v->cx) * 4096) * w;
    case 3:
        return (int64_t)((v->gx1 - v->cx) * 4096) * w - (int64_t)v->focal * p[0];
    case 4:
        return (int64_t)v->focal * p[1] - (int64_t)((v->gy0 - v->cy) * 4096) * w;
    default:
        return (int64_t)((v->gy1 - v->cy) * 4096) * w - (int64_t)v->focal * p[1];
    }
}

/* a + (b - a) t / 2^32, rounded; |b - a| < 2^31, t < 2^32 */
static int32_t
lerp(int32_t a, int32_t b, uint32_t t)
{
    return a + (int32_t)((((int64_t)b - a) * (int64_t)t + ((int64_t)1 << 31)) >> 32);
}

/* The point of edge (in, out) on plane k, where d_in >= 0 > d_out. */
static void
cut(const struct vx_view *v, int k, const struct cvert *in, int64_t din,
    const struct cvert *out, int64_t dout, struct cvert *res)
{
    uint64_t num = (uint64_t)din, den = (uint64_t)din - (uint64_t)dout; /* > num, < 2^63 */
    int sh = 64 - q_clz64(den) - 31;
    uint64_t t;

    if (sh > 0) {
        num >>= sh;
        den >>= sh;
    }
    t = (num << 32) / den; /* num < 2^31 */
    if (t > 0xffffffffu) {
        t = 0xffffffffu;
    }
    for (int i = 0; i < 3; i++) {
        res->v[i] = lerp(in->v[i], out->v[i], (uint32_t)t);
        res->n[i] = lerp(in->n[i], out->n[i], (uint32_t)t);
    }
    if (k == 0) {
        res->v[2] = v->near;
    } else if (k == 1) {
        res->v[2] = v->far;
    }
    res->orig = NULL;
}

/* Clips poly[n] against all planes; returns the vertex count left (< 3: nothing). */
static int
clip_poly(const struct vx_view *v, struct cvert *poly, int n)
{
    struct cvert tmp[CLIP_MAX];
    int64_t d[CLIP_MAX];

    for (int k = 0; k < VX_PLANES && n >= 3; k++) {
        int m = 0, inside = 0;

        for (int i = 0; i < n; i++) {
            d[i] = plane_dist(v, k, poly[i].v);
            inside += d[i] >= 0;
        }
        if (inside == n) {
            continue;
        }
        for (int i = 0; i < n; i++) {
            int j = i + 1 == n ? 0 : i + 1;

            if (d[i] >= 0) {
                tmp[m++] = poly[i];
            }
            if ((d[i] >= 0) != (d[j] >= 0)) {
                if (d[i] >= 0) {
                    cut(v, k, &poly[i], d[i], &poly[j], d[j], &tmp[m++]);
                } else {
                    cut(v, k, &poly[j], d[j], &poly[i], d[i], &tmp[m++]);
                }
            }
        }
        for (int i = 0; i < m; i++) {
            poly[i] = tmp[i];
        }
        n = m;
    }
    return n;
}

int
vx_clip_draw(const struct vx_view *v, const struct vx_vert *a, const struct vx_vert *b,
             const struct vx_vert *c, uint16_t material, vx_emit_fn emit, void *ctx,
             struct vx_stats *st)
{
    const struct vx_vert *in[3] = {a, b, c};
    struct cvert poly[CLIP_MAX];
    struct vx_vert pv[CLIP_MAX];
    int n;

    for (int k = 0; k < 3; k++) {
        for (int i = 0; i < 3; i++) {
            poly[k].v[i] = in[k]->v[i];
            poly[k].n[i] = (int32_t)in[k]->n[i] * 65536;
        }
        poly[k].orig = in[k];
    }
    n = clip_poly(v, poly, 3);
    for (int k = 0; k < n; k++) {
        int32_t u[3];

        if (poly[k].orig != NULL && (poly[k].orig->out & (VX_OUT_NEAR | VX_OUT_FAR)) == 0) {
            pv[k] = *poly[k].orig;
            continue;
        }
        /* inside every plane up to rounding: the guard bits only clamp (an input vertex kept
         * here was projected and clamped the same way already); W is in [near, far], since a
         * cut on those planes gets it exactly and any other cut lies between two such points,
         * so the NEAR and FAR bits cannot be set and x, y, z are always written */
        pv[k].x = pv[k].y = 0;
        pv[k].z = 0;
        (void)vx_project(v, poly[k].v, &pv[k].x, &pv[k].y, &pv[k].z);
        if (fx_normalize3(poly[k].n, u) != 0) {
            u[0] = u[1] = 0;
            u[2] = -Q30_ONE;
        }
        for (int i = 0; i < 3; i++) {
            pv[k].n[i] = (int16_t)((u[i] + (1 << 15)) >> 16);
        }
    }
    for (int k = 1; k + 1 < n; k++) {
        int err;

        if (!vx_front(pv[0].x, pv[0].y, pv[k].x, pv[k].y, pv[k + 1].x, pv[k + 1].y)) {
            st->culled++;
            continue;
        }
        st->emitted++;
        err = vx_emit(&pv[0], &pv[k], &pv[k + 1], material, emit, ctx);
        if (err != 0) {
            return err;
        }
    }
    return 0;
}
