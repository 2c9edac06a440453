/*
 * firmware/shade/highlight.c - highlight formation on triangle edges for Gouraud (METHODS.md 4).
 *
 * On edge AB with unit normals and a = N_A.H, b = N_B.H, c = N_A.N_B, the maximum of N.H/|N|
 * along the screen-space lerp is at t = (b - ac) / ((1 - c)(a + b)), interior iff b - ac > 0 and
 * a - bc > 0. Cancellation-free with d = N_B - N_A: 1 - c = |d|^2 / 2, b - ac = d.H + a |d|^2/2,
 * a - bc = -d.H + b |d|^2/2. Skip rule: n psi^2 / 8 < delta / (255 ks) (no visible gain, and the
 * ill-conditioned small-psi case). A point is accepted when its exact intensity exceeds both
 * ends by more than 2 delta; accepted points split the triangle into 2, 3 or 4 Gouraud TRIs whose
 * new vertices carry their exact intensity. A highlight wholly inside the triangle (H inside the
 * spherical triangle of the vertex normals, METHODS 11 (c)) has no edge maximum: its peak point
 * (barycentric weights from the determinants) becomes a vertex of a fan over the (split) edges.
 *
 * Consistency (no T-junction cracks, H15): t, the point and the acceptance depend only on the
 * edge, evaluated from a canonical order of its two vertices (smaller (y, x) first, then the
 * normal as a tie-break), with identical arithmetic; the neighbour therefore splits the shared
 * edge at the same Q12.4 point with the same colour.
 *
 * MEASURED (tests/shade/test_tri.c, triangles <= 40-60 px, spread 0.15-0.25 rad): peak loss at
 * n = 1000 <= 1.8 levels where plain Gouraud loses 109 (highlights inside the triangle); a peak
 * on an edge loses up to 13 levels; max abs error 11 / 40 / 67 levels at n = 10 / 100 / 1000.
 */
#include "firmware/shade/tri.h"

#include "firmware/fixed/fxmath.h"

struct edge_pt {
    int ok;
    int32_t xy[2];
    uint32_t z;
    uint8_t rgb[3];
};

static int
vertex_before(const struct shade_vertex *p, const int32_t *np, const struct shade_vertex *q,
              const int32_t *nq)
{
    int k;

    if (p->y != q->y) {
        return p->y < q->y;
    }
    if (p->x != q->x) {
        return p->x < q->x;
    }
    for (k = 0; k < 3; k++) {
        if (np[k] != nq[k]) {
            return np[k] < nq[k];
        }
    }
    return 1;
}

static uint8_t
max3(const uint8_t v[3])
{
    uint8_t m = v[0] > v[1] ? v[0] : v[1];

    return m > v[2] ? m : v[2];
}

static void
lit_u8(struct tri_job *j, const int32_t n[3], uint8_t out[3])
{
    q8_16_t v[3];
    int c;

    (void)shade_eval_unit(&j->env, n, v);
    for (c = 0; c < 3; c++) {
        out[c] = (uint8_t)q8_16_to_u8_sat(v[c]);
    }
}

/* The edge maximum between vertices ia and ib (any order), canonicalized. */
static void
edge_point(struct tri_job *j, int ia, int ib, const uint8_t rgb_a[3], const uint8_t rgb_b[3],
           struct edge_pt *out)
{
    const struct shade_material *m = j->env.m;
    const int32_t *h = j->env.lt->h;
    const int32_t *na;
    const int32_t *nb;
    const struct shade_vertex *va;
    const struct shade_vertex *vb;
    int32_t d[3];
    int64_t dd;
    int64_t dh;
    int64_t a;
    int64_t b;
    int64_t bac;
    int64_t abc;
    int64_t t; /* Q2.30 */
    int32_t n[3];
    int32_t nt[3];
    uint8_t e_max;
    int k;

    out->ok = 0;
    if (!vertex_before(&j->v[ia], j->nu[ia], &j->v[ib], j->nu[ib])) {
        int tmp = ia;

        ia = ib;
        ib = tmp;
        {
            const uint8_t *tr = rgb_a;

            rgb_a = rgb_b;
            rgb_b = tr;
        }
    }
    na = j->nu[ia];
    nb = j->nu[ib];
    va = &j->v[ia];
    vb = &j->v[ib];
    for (k = 0; k < 3; k++) {
        d[k] = nb[k] - na[k];
    }
    dd = ((int64_t)d[0] * d[0] + (int64_t)d[1] * d[1] + (int64_t)d[2] * d[2]) >> 30; /* |d|^2 */
    if (m->p.ks == 0 || dd == 0) {
        return;
    }
    /* skip rule: n |d|^2 / 8 * 255 ks < delta  (|d| ~ psi) */
    if ((((dd * (m->p.n >> 8)) >> 20) * (int64_t)(m->spec >> 7)) >> 21 < (int64_t)j->env.delta) {
        return;
    }
    a = q30_dot3(na, h);
    b = q30_dot3(nb, h);
    dh = q30_dot3(d, h);
    bac = dh + ((a * dd) >> 31);
    abc = -dh + ((b * dd) >> 31);
    if (bac <= 0 || abc <= 0 || a + b <= 0) {
        return; /* maximum at an end (H14: t = 0) */
    }
    /* t = (b - ac) / ((1 - c)(a + b)) = bac / ((dd / 2) (a + b)) */
    {
        int64_t den = ((dd >> 1) * (a + b)) >> 30;

        if (den <= 0) {
            return;
        }
        t = (bac << 30) / den;
        if (t <= 0 || t >= Q30_ONE) {
            return;
        }
    }
    for (k = 0; k < 3; k++) {
        n[k] = na[k] + (int32_t)(((int64_t)d[k] * t) >> 30);
    }
    if (fx_normalize3(n, nt) != 0) {
        return;
    }
    lit_u8(j, nt, out->rgb);
    e_max = max3(rgb_a) > max3(rgb_b) ? max3(rgb_a) : max3(rgb_b);
    /* accept when the point's peak is visibly above both ends (2 delta, levels) */
    if (((int32_t)max3(out->rgb) - e_max) * 65536 <= 2 * j->env.delta) {
        return;
    }
    out->ok = 1;
    out->xy[0] = va->x + (int32_t)(((int64_t)(vb->x - va->x) * t + (1 << 29)) >> 30);
    out->xy[1] = va->y + (int32_t)(((int64_t)(vb->y - va->y) * t + (1 << 29)) >> 30);
    out->z = (va->z >> 8) +
             (uint32_t)(((int64_t)((int32_t)(vb->z >> 8) - (int32_t)(va->z >> 8)) * t) >> 30);
}

static void
set_vert(int32_t xy[2], uint32_t *z, uint8_t rgb[3], const int32_t sxy[2], uint32_t sz,
         const uint8_t srgb[3])
{
    xy[0] = sxy[0];
    xy[1] = sxy[1];
    *z = sz;
    rgb[0] = srgb[0];
    rgb[1] = srgb[1];
    rgb[2] = srgb[2];
}

/* One sub-triangle from three (position, depth, colour) corners. */
static int
emit3(struct tri_job *j, const int32_t(*p[3]), const uint32_t zz[3], const uint8_t *(c[3]))
{
    int32_t xy[3][2];
    uint32_t z[3];
    uint8_t rgb[3][3];
    int k;

    for (k = 0; k < 3; k++) {
        set_vert(xy[k], &z[k], rgb[k], p[k], zz[k], c[k]);
    }
    return tri_emit_rgb(j, xy, z, rgb);
}

static int64_t
cross2(int64_t ax, int64_t ay, int64_t bx, int64_t by)
{
    return ax * by - ay * bx;
}

/*
 * Move the interior point in->xy to the nearest pixel centre if that centre is strictly inside
 * the triangle, and return in nn the unit lerp normal there (from the vertex normals, like the
 * per-pixel reference); otherwise keep the point and return H (the peak normal).
 */
static void
snap_inside(struct tri_job *j, int32_t vxy[3][2], struct edge_pt *in, int32_t nn[3])
{
    int32_t px = (in->xy[0] & ~15) + 8;
    int32_t py = (in->xy[1] & ~15) + 8;
    int64_t d = cross2(vxy[1][0] - vxy[0][0], vxy[1][1] - vxy[0][1], vxy[2][0] - vxy[0][0],
                       vxy[2][1] - vxy[0][1]);
    int64_t w1 =
        cross2(px - vxy[0][0], py - vxy[0][1], vxy[2][0] - vxy[0][0], vxy[2][1] - vxy[0][1]);
    int64_t w2 =
        cross2(vxy[1][0] - vxy[0][0], vxy[1][1] - vxy[0][1], px - vxy[0][0], py - vxy[0][1]);
    int k;

    nn[0] = j->env.lt->h[0];
    nn[1] = j->env.lt->h[1];
    nn[2] = j->env.lt->h[2];
    if (d == 0) {
        return;
    }
    /* barycentrics b1 = w1 / d, b2 = w2 / d; strictly inside iff 0 < b1, b2 and b1 + b2 < 1 */
    if (d < 0) {
        d = -d;
        w1 = -w1;
        w2 = -w2;
    }
    if (w1 <= 0 || w2 <= 0 || w1 + w2 >= d) {
        return;
    }
    {
        int32_t n[3];
        int64_t b1 = (w1 << 30) / d;
        int64_t b2 = (w2 << 30) / d;

        for (k = 0; k < 3; k++) {
            int64_t n0 = j->v[0].n[k];

            n[k] = (int32_t)(n0 * 65536 +
                             (((j->v[1].n[k] - n0) * b1 + (j->v[2].n[k] - n0) * b2) >> 14));
        }
        if (fx_normalize3(n, nn) != 0) {
            return;
        }
        in->xy[0] = px;
        in->xy[1] = py;
    }
}

/* Fan around an interior peak point: per edge (v_k, [p_k], v_k+1, I). */
static int
fan(struct tri_job *j, int32_t vxy[3][2], const uint32_t vz[3], uint8_t vrgb[3][3],
    const struct edge_pt e[3], const struct edge_pt *in)
{
    int err = 0;
    int k;

    for (k = 0; k < 3 && err == 0; k++) {
        int k1 = (k + 1) % 3;

        if (e[k].ok) {
            const int32_t *pa[2][3] = {{vxy[k], e[k].xy, in->xy}, {e[k].xy, vxy[k1], in->xy}};
            const uint32_t za[2][3] = {{vz[k], e[k].z, in->z}, {e[k].z, vz[k1], in->z}};
            const uint8_t *ca[2][3] = {{vrgb[k], e[k].rgb, in->rgb}, {e[k].rgb, vrgb[k1], in->rgb}};

            err = emit3(j, pa[0], za[0], ca[0]);
            if (err == 0) {
                err = emit3(j, pa[1], za[1], ca[1]);
            }
        } else {
            const int32_t *pa[3] = {vxy[k], vxy[k1], in->xy};
            const uint32_t za[3] = {vz[k], vz[k1], in->z};
            const uint8_t *ca[3] = {vrgb[k], vrgb[k1], in->rgb};

            err = emit3(j, pa, za, ca);
        }
    }
    return err;
}

int
highlight_draw(struct tri_job *j)
{
    int32_t vxy[3][2];
    uint32_t vz[3];
    uint8_t vrgb[3][3];
    struct edge_pt e[3];
    int n = 0;
    int k;
    int err = 0;

    for (k = 0; k < 3; k++) {
        vxy[k][0] = j->v[k].x;
        vxy[k][1] = j->v[k].y;
        vz[k] = j->v[k].z >> 8;
        lit_u8(j, j->nu[k], vrgb[k]);
    }
    for (k = 0; k < 3; k++) {
        edge_point(j, k, (k + 1) % 3, vrgb[k], vrgb[(k + 1) % 3], &e[k]);
        n += e[k].ok;
    }
    {
        int32_t lam[3];

        if (plan_peak_barycentric(j->nu, j->env.lt->h, lam)) {
            struct edge_pt in;
            int32_t nn[3];

            in.xy[0] = in.xy[1] = 0;
            in.z = 0;
            for (k = 0; k < 3; k++) {
                in.xy[0] += (int32_t)(((int64_t)vxy[k][0] * lam[k] + (1 << 29)) >> 30);
                in.xy[1] += (int32_t)(((int64_t)vxy[k][1] * lam[k] + (1 << 29)) >> 30);
                in.z += (uint32_t)(((int64_t)vz[k] * lam[k]) >> 30);
            }
            /* Snap to the nearest pixel centre when it is inside: that pixel then gets the exact
             * model at its own normal (Gouraud reproduces vertex values at vertices), so the
             * highlight's peak pixel is kept to rounding. */
            snap_inside(j, vxy, &in, nn);
            lit_u8(j, nn, in.rgb);
            int vmax = max3(vrgb[0]);

            vmax = max3(vrgb[1]) > vmax ? max3(vrgb[1]) : vmax;
            vmax = max3(vrgb[2]) > vmax ? max3(vrgb[2]) : vmax;
            /* accepted like an edge point: visibly above every vertex */
            if (((int32_t)max3(in.rgb) - vmax) * 65536 > 2 * j->env.delta) {
                return fan(j, vxy, vz, vrgb, e, &in);
            }
        }
    }
    if (n == 0) {
        return tri_emit_rgb(j, vxy, vz, vrgb);
    }
    if (n == 3) {
        /* corners (v0, p0, p2), (p0, v1, p1), (p2, p1, v2) and the middle (p0, p1, p2) */
        const int32_t *pa[4][3] = {{vxy[0], e[0].xy, e[2].xy},
                                   {e[0].xy, vxy[1], e[1].xy},
                                   {e[2].xy, e[1].xy, vxy[2]},
                                   {e[0].xy, e[1].xy, e[2].xy}};
        const uint32_t za[4][3] = {{vz[0], e[0].z, e[2].z},
                                   {e[0].z, vz[1], e[1].z},
                                   {e[2].z, e[1].z, vz[2]},
                                   {e[0].z, e[1].z, e[2].z}};
        const uint8_t *ca[4][3] = {{vrgb[0], e[0].rgb, e[2].rgb},
                                   {e[0].rgb, vrgb[1], e[1].rgb},
                                   {e[2].rgb, e[1].rgb, vrgb[2]},
                                   {e[0].rgb, e[1].rgb, e[2].rgb}};

        for (k = 0; k < 4 && err == 0; k++) {
            err = emit3(j, pa[k], za[k], ca[k]);
        }
        return err;
    }
    /* rotate so that the configurations are: n == 1: point on edge r (v_r v_r+1);
     * n == 2: points on edges r and r+1 (sharing v_r+1) */
    {
        int r = 0;

        if (n == 1) {
            while (!e[r].ok) {
                r++;
            }
        } else {
            while (!(e[r].ok && e[(r + 1) % 3].ok)) {
                r++;
            }
        }
        {
            int i0 = r;
            int i1 = (r + 1) % 3;
            int i2 = (r + 2) % 3;

            if (n == 1) {
                /* (v_r, p, v_r+2) and (p, v_r+1, v_r+2) */
                const int32_t *pa[2][3] = {{vxy[i0], e[r].xy, vxy[i2]},
                                           {e[r].xy, vxy[i1], vxy[i2]}};
                const uint32_t za[2][3] = {{vz[i0], e[r].z, vz[i2]}, {e[r].z, vz[i1], vz[i2]}};
                const uint8_t *ca[2][3] = {{vrgb[i0], e[r].rgb, vrgb[i2]},
                                           {e[r].rgb, vrgb[i1], vrgb[i2]}};

                for (k = 0; k < 2 && err == 0; k++) {
                    err = emit3(j, pa[k], za[k], ca[k]);
                }
            } else {
                /* p on edge r, q on edge r+1: (p, v_r+1, q), (v_r, p, q), (v_r, q, v_r+2) */
                const struct edge_pt *p = &e[r];
                const struct edge_pt *q = &e[i1];
                const int32_t *pa[3][3] = {
                    {p->xy, vxy[i1], q->xy}, {vxy[i0], p->xy, q->xy}, {vxy[i0], q->xy, vxy[i2]}};
                const uint32_t za[3][3] = {
                    {p->z, vz[i1], q->z}, {vz[i0], p->z, q->z}, {vz[i0], q->z, vz[i2]}};
                const uint8_t *ca[3][3] = {{p->rgb, vrgb[i1], q->rgb},
                                           {vrgb[i0], p->rgb, q->rgb},
                                           {vrgb[i0], q->rgb, vrgb[i2]}};

                for (k = 0; k < 3 && err == 0; k++) {
                    err = emit3(j, pa[k], za[k], ca[k]);
                }
            }
        }
    }
    return err;
}
