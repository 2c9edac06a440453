/*
 * firmware/shade/highlight.c - Gouraud highlights formed on triangle edges (docs/METHODS.md 4).
 *
 * On edge AB with unit normals and a = N_A.H, b = N_B.H, c = N_A.N_B, the maximum of N.H/|N|
 * along the screen-space lerp is at t = (b - ac) / ((1 - c)(a + b)), interior iff b - ac > 0 and
 * a - bc > 0. Cancellation-free with d = N_B - N_A: 1 - c = |d|^2 / 2, b - ac = d.H + a |d|^2/2,
 * a - bc = -d.H + b |d|^2/2. Skip rule: n psi^2 / 8 < delta / (255 ks) (no visible gain, and the
 * ill-conditioned small-psi case). A point is accepted when its exact intensity exceeds both
 * ends by more than 2 delta; accepted points split the triangle into 2, 3 or 4 Gouraud TRIs whose
 * new vertices carry their exact intensity (the plain split).
 *
 * The peak pixel (H15, H14): Gouraud falls off linearly from a vertex while the model is flat at
 * its peak, so a peak point used as a vertex (on an edge, or a vertex at the lobe's top) leaves
 * the brightest covered pixel centre, up to ~0.7 px away, up to ~13 levels short at n = 1000.
 * So the covered centre the model lights brightest near the triangle's peak (interior peak
 * point, docs/METHODS.md 11 (c); brightest edge point; or vertex) becomes an interior vertex, lit
 * exactly, of a fan over the split boundary (the ring). It is strictly inside the ring (every
 * fan piece keeps the parent's orientation strictly), so coverage equals the plain split's and
 * no vertex lies on a shared edge (no T-junction). It is used when its value is visibly (2
 * delta) above the plain split's there, and searched only where Gouraud is steep enough to lose
 * that much (no evaluation).
 *
 * Consistency (no T-junction cracks, H15): t, the point and the acceptance depend only on the
 * edge, evaluated from a canonical order of its two vertices (smaller (y, x) first, then the
 * normal as a tie-break), with identical arithmetic; the neighbour therefore splits the shared
 * edge at the same Q12.4 point with the same colour. The point is a lattice point near the exact
 * one whose sliver (between the edge and the split polyline) holds no pixel centre, so both
 * triangles keep exactly their unsplit coverage (else the one whose sliver holds the fewest,
 * split_xy; the mesh stays watertight).
 *
 * MEASURED (tests/shade/test_highlight.c, 150 random pairs with the peak on or within 0.004 rad
 * of the shared edge, 15-60 px, TEST_SEED=0..31): per-triangle peak loss <= 1.0 level at n = 100
 * and 1000 below the clamp (Gouraud 102 and 125), up to 3 where diffuse + specular clamp at 255
 * (no fan centre off the lobe's top); bench H14 0.46, H15 0.46. tests/shade/test_tri.c
 * (TEST_SEED=0..49): max abs error 19 / 46 / 82 levels at n = 10 / 100 / 1000, within the
 * model's range over each triangle (Gouraud between exactly lit points).
 */
#include "firmware/shade/methods.h"

#include "firmware/fixed/fxmath.h"
#include "firmware/shade/cone.h"

struct edge_pt {
    int ok;
    int32_t xy[2];
    uint32_t z;
    uint8_t rgb[3];
    int64_t nh; /* a fan centre's N.H, Q2.30 (peak_pixel) */
};

/* 1 iff N.H = nh (Q2.30) is at the top of the lobe, n (1 - N.H) <= 1/8 ((N.H)^n >= 0.88):
 * there the model is flat while Gouraud is not; on the flank both fall off alike (the gain of
 * a fan centre is second order). */
static int
lobe_top(const struct tri_job *j, int64_t nh)
{
    return ((Q30_ONE - nh) * (int64_t)j->env.m->p.n) >> 16 <= (int64_t)(Q30_ONE >> 3);
}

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

/* a x b of Q12.4 differences (|a|, |b| < 2^17: 32 x 32 -> 64-bit products, cheap on rv32) */
static int64_t
cross2(int32_t ax, int32_t ay, int32_t bx, int32_t by)
{
    return (int64_t)ax * by - (int64_t)ay * bx;
}

/*
 * Walking edge ab by pixel columns (rows for a steep edge): *au is the axis along which it runs
 * farther (u), the other is v, and the slope dv/du in Q16 (|slope| <= 1). 0: a and b coincide.
 */
static int
edge_axes(const int32_t a[2], const int32_t b[2], int *au, int64_t *slope)
{
    int32_t ex = b[0] - a[0] < 0 ? a[0] - b[0] : b[0] - a[0];
    int32_t ey = b[1] - a[1] < 0 ? a[1] - b[1] : b[1] - a[1];

    *au = ex >= ey ? 0 : 1;
    if (b[*au] == a[*au]) {
        return 0;
    }
    *slope = (int64_t)(b[1 - *au] - a[1 - *au]) * 65536 / (b[*au] - a[*au]);
    return 1;
}

/* The line ab's v at u = uc (edge_axes), within 1 unit (|uc - a| < 2^16, slope error 2^-16). */
static int32_t
edge_v_at(const int32_t a[2], int au, int64_t slope, int32_t uc)
{
    return a[1 - au] + (int32_t)(((int64_t)(uc - a[au]) * slope) >> 16);
}

/* Pixel centres kept near one split edge (near_centres); longer lists: nearest rounding. */
#define NEAR_MAX 64

/*
 * The pixel centres within ~2.8 units (Q12.4) of segment ab (every split point candidate is
 * within 2 units of the line): per pixel column (row for a steep edge) only the centre nearest
 * the line can be. Returns their number, or -1 when more than NEAR_MAX.
 */
static int
near_centres(const int32_t a[2], const int32_t b[2], int32_t c[NEAR_MAX][2])
{
    int au;
    int64_t slope;
    int32_t lo;
    int32_t hi;
    int32_t uc;
    int n = 0;

    if (!edge_axes(a, b, &au, &slope)) {
        return 0;
    }
    lo = a[au] < b[au] ? a[au] : b[au];
    hi = a[au] < b[au] ? b[au] : a[au];
    for (uc = ((lo + 7) >> 4) * 16 + 8; uc <= hi; uc += 16) {
        int32_t ve = edge_v_at(a, au, slope, uc);
        int32_t vc = (ve >> 4) * 16 + 8;

        if (vc - ve > 4 || ve - vc > 4) {
            continue;
        }
        if (n == NEAR_MAX) {
            return -1;
        }
        c[n][au] = uc;
        c[n][1 - au] = vc;
        n++;
    }
    return n;
}

/*
 * The pixel centres in the closed triangle (a, p, b): the sliver between edge ab and the split
 * polyline a-p-b, whose pixels may change hands between the two triangles of the edge; counted
 * up to limit (1: whether there is one). c: the n centres near ab (near_centres).
 */
static int
sliver_centres(const int32_t a[2], const int32_t p[2], const int32_t b[2],
               int32_t c[NEAR_MAX][2], int n, int limit)
{
    int found = 0;
    int k;

    if (cross2(b[0] - a[0], b[1] - a[1], p[0] - a[0], p[1] - a[1]) == 0) {
        /* on the line: the edge keeps its direction; only p itself may change hands */
        return (p[0] & 15) == 8 && (p[1] & 15) == 8;
    }
    for (k = 0; k < n && found < limit; k++) {
        int64_t s1 = cross2(p[0] - a[0], p[1] - a[1], c[k][0] - a[0], c[k][1] - a[1]);
        int64_t s2 = cross2(b[0] - p[0], b[1] - p[1], c[k][0] - p[0], c[k][1] - p[1]);
        int64_t s3 = cross2(a[0] - b[0], a[1] - b[1], c[k][0] - b[0], c[k][1] - b[1]);

        found += (s1 >= 0 && s2 >= 0 && s3 >= 0) || (s1 <= 0 && s2 <= 0 && s3 <= 0);
    }
    return found;
}

/*
 * The Q12.4 split point of edge (va, vb) at t (Q2.30): the nearest lattice point, or else one
 * of the 16 around the exact point (<= 2 units, 1/8 px), nearest the line first, whose sliver
 * holds no pixel centre, so that both triangles keep exactly their unsplit coverage; else the
 * one of those whose sliver holds the fewest (the mesh stays watertight: both triangles use the
 * same polyline). Every sliver holds a centre when one sits on a vertex of the edge (the closed
 * sliver holds its ends); the nearest lattice point alone could then move a whole column of
 * centres along a near-vertical edge (9 px on the triangle of tests/shade/test_tri.c
 * test_tri_highlight_split_keeps_coverage), the fewest moves at most that vertex's.
 * Depends only on the canonical edge, so both triangles choose the same point.
 */
static void
split_xy(const struct shade_vertex *va, const struct shade_vertex *vb, int64_t t, int32_t xy[2])
{
    const int32_t a[2] = {va->x, va->y};
    const int32_t b[2] = {vb->x, vb->y};
    int32_t near[NEAR_MAX][2];
    int32_t c[16][2];
    int64_t o[16];
    int32_t f[2];
    int nn;
    int k;

    for (k = 0; k < 2; k++) {
        f[k] = a[k] + (int32_t)(((int64_t)(b[k] - a[k]) * t) >> 30);
        xy[k] = a[k] + (int32_t)(((int64_t)(b[k] - a[k]) * t + (1 << 29)) >> 30);
    }
    nn = near_centres(a, b, near);
    if (nn < 0 || sliver_centres(a, xy, b, near, nn, 1) == 0) {
        return;
    }
    for (k = 0; k < 16; k++) {
        int32_t cx = f[0] - 1 + (k & 3);
        int32_t cy = f[1] - 1 + (k >> 2);
        int64_t ok = cross2(b[0] - a[0], b[1] - a[1], cx - a[0], cy - a[1]);
        int q = k;

        ok = ok < 0 ? -ok : ok;
        for (; q > 0 && o[q - 1] > ok; q--) {
            o[q] = o[q - 1];
            c[q][0] = c[q - 1][0];
            c[q][1] = c[q - 1][1];
        }
        o[q] = ok;
        c[q][0] = cx;
        c[q][1] = cy;
    }
    for (k = 0; k < 16; k++) {
        if ((c[k][0] != xy[0] || c[k][1] != xy[1]) &&
            sliver_centres(a, c[k], b, near, nn, 1) == 0) {
            xy[0] = c[k][0];
            xy[1] = c[k][1];
            return;
        }
    }
    {
        int best = sliver_centres(a, xy, b, near, nn, NEAR_MAX);

        for (k = 0; k < 16 && best > 1; k++) {
            int moved = sliver_centres(a, c[k], b, near, nn, best);

            if (moved < best) {
                best = moved;
                xy[0] = c[k][0];
                xy[1] = c[k][1];
            }
        }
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
    out->nh = q30_dot3(nt, h);
    e_max = max3(rgb_a) > max3(rgb_b) ? max3(rgb_a) : max3(rgb_b);
    /* accept when the point's peak is visibly above both ends (2 delta, levels) */
    if (((int32_t)max3(out->rgb) - e_max) * 65536 <= 2 * j->env.delta) {
        return;
    }
    out->ok = 1;
    split_xy(va, vb, t, out->xy); /* out->z: the caller's depth_at, on the chosen point */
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

/*
 * The boundary of the split triangle: its vertices and the accepted edge points, in order
 * (edge k runs from v_k to v_k+1). A fan from one point q strictly inside it tiles exactly the
 * region the plain split tiles (same outer polyline, so the same coverage and the same shared
 * edges: q never lies on an edge, hence no T-junction).
 */
struct ring {
    int m;
    const int32_t *xy[6];
    uint32_t z[6];
    const uint8_t *rgb[6];
};

static void
ring_build(struct ring *r, int32_t vxy[3][2], const uint32_t vz[3], uint8_t vrgb[3][3],
           const struct edge_pt e[3])
{
    int k;

    r->m = 0;
    for (k = 0; k < 3; k++) {
        r->xy[r->m] = vxy[k];
        r->z[r->m] = vz[k];
        r->rgb[r->m++] = vrgb[k];
        if (e[k].ok) {
            r->xy[r->m] = e[k].xy;
            r->z[r->m] = e[k].z;
            r->rgb[r->m++] = e[k].rgb;
        }
    }
}

/* 1 iff every fan piece (s_i, s_i+1, q) has the parent's orientation sgn strictly: q is then
 * strictly inside the ring (seen from q the ring is star-shaped), no piece is degenerate or
 * flipped, and the pieces overlap nowhere. */
static int
ring_star(const struct ring *r, const int32_t q[2], int sgn)
{
    int k;

    for (k = 0; k < r->m; k++) {
        const int32_t *a = r->xy[k];
        const int32_t *b = r->xy[(k + 1) % r->m];
        int64_t o = cross2(a[0] - q[0], a[1] - q[1], b[0] - q[0], b[1] - q[1]);

        if ((sgn > 0 && o <= 0) || (sgn < 0 && o >= 0)) {
            return 0;
        }
    }
    return 1;
}

/* Fan around q: pieces (s_i, s_i+1, q). */
static int
ring_fan(struct tri_job *j, const struct ring *r, const struct edge_pt *q)
{
    int err = 0;
    int k;

    for (k = 0; k < r->m && err == 0; k++) {
        int k1 = (k + 1) % r->m;
        const int32_t *pa[3] = {r->xy[k], r->xy[k1], q->xy};
        const uint32_t za[3] = {r->z[k], r->z[k1], q->z};
        const uint8_t *ca[3] = {r->rgb[k], r->rgb[k1], q->rgb};

        err = emit3(j, pa, za, ca);
    }
    return err;
}

/* Twice the signed area of the parent triangle (Q12.4^2); its sign is the orientation. */
static int64_t
tri_det(int32_t vxy[3][2])
{
    return cross2(vxy[1][0] - vxy[0][0], vxy[1][1] - vxy[0][1], vxy[2][0] - vxy[0][0],
                  vxy[2][1] - vxy[0][1]);
}

/*
 * Unnormalized barycentric weights w1, w2 of the Q12.4 point (px, py) in the parent triangle
 * (b1 = w1 / d, b2 = w2 / d, signs made so that *d > 0; strictly inside iff w1, w2 > 0 and
 * w1 + w2 < d). 0: zero area.
 */
static int
bary(int32_t vxy[3][2], int64_t *d, int32_t px, int32_t py, int64_t w[2])
{
    int64_t dd = tri_det(vxy);

    w[0] = cross2(px - vxy[0][0], py - vxy[0][1], vxy[2][0] - vxy[0][0], vxy[2][1] - vxy[0][1]);
    w[1] = cross2(vxy[1][0] - vxy[0][0], vxy[1][1] - vxy[0][1], px - vxy[0][0], py - vxy[0][1]);
    if (dd < 0) {
        dd = -dd;
        w[0] = -w[0];
        w[1] = -w[1];
    }
    *d = dd;
    return dd != 0;
}

/*
 * The unit lerp normal of the Q1.14 vertex normals (the per-pixel reference's normal) at the
 * weights w of bary: d N0 + w1 (N1 - N0) + w2 (N2 - N0), a multiple of the lerp normal
 * (|N| <= 2^14, |w| <= d < 2^33 near the triangle: < 2^50), scaled below 2^30 and normalized;
 * no division. 0: it vanishes.
 */
static int
lerp_normal(const struct tri_job *j, int64_t d, const int64_t w[2], int32_t nn[3])
{
    int64_t n[3];
    int32_t n32[3];
    uint64_t m = 0;
    int sh = 0;
    int k;

    for (k = 0; k < 3; k++) {
        int32_t n0 = j->v[0].n[k];

        n[k] = d * n0 + w[0] * (j->v[1].n[k] - n0) + w[1] * (j->v[2].n[k] - n0);
        m |= (uint64_t)(n[k] < 0 ? -n[k] : n[k]);
    }
    /* shift so that every component is below 2^30 */
    if (m >> 30 != 0) {
        sh = 64 - q_clz64(m >> 30);
    }
    for (k = 0; k < 3; k++) {
        n32[k] = (int32_t)(n[k] >> sh);
    }
    return fx_normalize3(n32, nn) == 0;
}

/* Depth (24 bit) at the weights w of bary. */
static uint32_t
lerp_z(const uint32_t vz[3], int64_t d, const int64_t w[2])
{
    int64_t dz = ((int64_t)vz[1] - vz[0]) * w[0] + ((int64_t)vz[2] - vz[0]) * w[1];

    return vz[0] + (uint32_t)(dz / d);
}

/*
 * Depth (24 bit) of the triangle's own plane at the Q12.4 point xy. A split point is a lattice
 * point off the exact edge point (split_xy), and the pixels near it belong to this triangle's
 * surface: the lerp of the edge's depths at t is off that plane by up to ~1/32 px of depth,
 * enough to win the z test against a face that meets this one at a crease.
 */
static uint32_t
depth_at(int32_t vxy[3][2], const uint32_t vz[3], const int32_t xy[2])
{
    int64_t d;
    int64_t w[2];

    return bary(vxy, &d, xy[0], xy[1], w) ? lerp_z(vz, d, w) : vz[0];
}

/* A pixel centre offered as the fan's centre (peak_pixel). */
struct cand {
    int32_t xy[2];
    int32_t nn[3];
    int64_t nh;
    int64_t d;
    int64_t w[2];
};

/* Candidates kept by N.H and then lit exactly: the diffuse term may make a pixel of slightly
 * lower N.H the brighter one (a few levels where the red channel clamps at 255). */
#define PEAK_KEEP 2

/* The PEAK_KEEP best candidates so far, by decreasing N.H. */
struct cands {
    int n;
    struct cand c[PEAK_KEEP];
};

/*
 * Offer the pixel centre xy: kept when it is strictly inside both the parent (the pixel is
 * this triangle's) and the ring (the fan is valid; they differ within 1/32 px of a split edge)
 * and its exact lerp normal's N.H is among the PEAK_KEEP largest so far (the specular lobe
 * locates the peak). Returns its N.H (INT64_MIN outside the parent).
 */
static int64_t
cand_offer(const struct tri_job *j, int32_t vxy[3][2], const struct ring *r, int sgn,
           const int32_t xy[2], struct cands *b)
{
    struct cand c;
    int k;

    if (!bary(vxy, &c.d, xy[0], xy[1], c.w) || c.w[0] <= 0 || c.w[1] <= 0 ||
        c.w[0] + c.w[1] >= c.d || !lerp_normal(j, c.d, c.w, c.nn)) {
        return INT64_MIN;
    }
    c.nh = q30_dot3(c.nn, j->env.lt->h);
    if ((b->n == PEAK_KEEP && c.nh <= b->c[PEAK_KEEP - 1].nh) || c.nh <= 0 ||
        !ring_star(r, xy, sgn)) {
        return c.nh;
    }
    c.xy[0] = xy[0];
    c.xy[1] = xy[1];
    k = b->n < PEAK_KEEP ? b->n++ : PEAK_KEEP - 1;
    for (; k > 0 && b->c[k - 1].nh < c.nh; k--) {
        b->c[k] = b->c[k - 1];
    }
    b->c[k] = c;
    return c.nh;
}

/* The specular drop from N.H = x_p to x (Q2.30, x <= x_p <= 1), levels Q8.16, to first order:
 * 255 ks n (x_p - x) (an upper bound: x^n is convex). */
static int64_t
spec_drop(const struct tri_job *j, int64_t x_p, int64_t x)
{
    int64_t ndx = ((x_p - x) * (int64_t)j->env.m->p.n) >> 16; /* Q2.30 */

    return ((ndx >> 14) * (int64_t)(j->env.m->spec >> 7)) >> 16;
}

/* Pixel columns (rows for a steep edge) searched on each side of an edge peak, then as far as
 * PEAK_FAR when none of those is at the lobe's top; centres at most per column. */
#define PEAK_REACH 3
#define PEAK_FAR   8
#define PEAK_DEPTH 6

/*
 * The pixel the reference sees brightest near the peak point p, lit exactly, as the fan's
 * centre q (0: no candidate, e.g. a thin triangle). Gouraud falls off linearly from a vertex
 * while the model is flat at its peak, so the peak point itself as a vertex leaves the
 * brightest covered centre (up to ~0.7 px away) short by up to ~13 levels at n = 1000 (H15).
 * edges == 0: p is inside; the candidates are the 4 x 4 centres around it. Else p is on the
 * edges of mask edges (bit k: edge v_k v_k+1; a vertex is on two), where the highlight may
 * fall off far faster across the edge than along it, so the candidates are, in each of the
 * 2 PEAK_REACH pixel columns (rows for a steep edge) around p, the centres from the edge
 * inward while N.H grows. When none of those comes within 2 delta of p's specular (N.H = p_nh),
 * the triangle is thin across a steep field (a sliver): the brightest covered centre may lie
 * farther along the edge, so the columns out to PEAK_FAR are searched too (the sliver of
 * tests/shade/test_tri.c test_tri_highlight_sliver_keeps_its_peak: 38.8 levels lost at +-3).
 */
static int
peak_pixel(struct tri_job *j, int32_t vxy[3][2], const uint32_t vz[3], const struct ring *r,
           unsigned edges, const int32_t p[2], int64_t p_nh, struct edge_pt *q)
{
    int sgn = tri_det(vxy) > 0 ? 1 : -1;
    struct cands best;
    int pass;
    int eb;
    int s;
    int k;

    best.n = 0;
    if (edges == 0) {
        /* the 4 x 4 centres around p */
        int32_t x0 = (((p[0] - 8) >> 4) - 1) * 16 + 8;
        int32_t y0 = (((p[1] - 8) >> 4) - 1) * 16 + 8;

        for (s = 0; s < 16; s++) {
            const int32_t xy[2] = {x0 + 16 * (s & 3), y0 + 16 * (s >> 2)};

            cand_offer(j, vxy, r, sgn, xy, &best);
        }
    }
    for (pass = 0; pass < 2; pass++) {
        const int reach = pass == 0 ? PEAK_REACH : PEAK_FAR;

        if (pass == 1 && best.n > 0 && spec_drop(j, p_nh, best.c[0].nh) <= 2 * j->env.delta) {
            break; /* a centre within 2 delta of p's specular */
        }
        for (eb = 0; eb < 3; eb++) {
            const int32_t *a = vxy[eb];
            const int32_t *c = vxy[(eb + 2) % 3];
            int au;
            int av;
            int64_t slope;
            int sv;
            int32_t u0;

            if (!(edges >> eb & 1) || !edge_axes(a, vxy[(eb + 1) % 3], &au, &slope)) {
                continue;
            }
            av = 1 - au;
            u0 = ((p[au] - 8) >> 4) * 16 + 8; /* p's column */
            sv = c[av] > edge_v_at(a, au, slope, c[au]) ? 1 : -1; /* inside: the side of c */
            for (s = 1 - reach; s <= reach; s++) {
                int32_t uc = u0 + 16 * s;
                int32_t ve = edge_v_at(a, au, slope, uc);
                int32_t vc = (((ve - 8) >> 4) + (sv > 0)) * 16 + 8; /* next to the edge */
                int64_t prev = INT64_MIN;

                if (pass == 1 && s > -PEAK_REACH && s <= PEAK_REACH) {
                    continue; /* searched in pass 0 */
                }
                /* inward from the edge while N.H grows (the peak may lie just inside: H a little
                 * inside the normals' cone), at most PEAK_DEPTH centres; the line is known to 1
                 * unit: the centre before vc only when that close to it */
                for (k = vc - 16 * sv - ve < 2 && ve - (vc - 16 * sv) < 2 ? -1 : 0; k < PEAK_DEPTH;
                     k++) {
                    int32_t xy[2];
                    int64_t nh;

                    xy[au] = uc;
                    xy[av] = vc + 16 * sv * k;
                    nh = cand_offer(j, vxy, r, sgn, xy, &best);
                    if (k >= 1 && nh <= prev) {
                        break;
                    }
                    prev = nh > prev ? nh : prev;
                }
            }
        }
    }
    q->ok = 0;
    for (k = 0; k < best.n; k++) {
        uint8_t rgb[3];

        lit_u8(j, best.c[k].nn, rgb);
        if (!q->ok || max3(rgb) > max3(q->rgb)) {
            q->ok = 1;
            q->xy[0] = best.c[k].xy[0];
            q->xy[1] = best.c[k].xy[1];
            q->z = lerp_z(vz, best.c[k].d, best.c[k].w);
            q->rgb[0] = rgb[0];
            q->rgb[1] = rgb[1];
            q->rgb[2] = rgb[2];
            q->nh = best.c[k].nh;
        }
    }
    return q->ok;
}

/*
 * 1 iff Gouraud falls off from the point p of level lp (max channel) toward some vertex by more
 * than 2 delta over 0.71 px (the farthest a covered centre can be from p): the necessary
 * condition for a fan centre next to p to gain visibly, without any evaluation.
 */
static int
steep_from(const struct tri_job *j, const int32_t p[2], int lp, int32_t vxy[3][2],
           uint8_t vrgb[3][3])
{
    int k;

    for (k = 0; k < 3; k++) {
        /* drop in units of delta; (drop 0.71 px 16)^2 > 2^2 |p - v_k|^2 (Q12.4) */
        int64_t drop = (int64_t)(lp - max3(vrgb[k])) * 65536 / (j->env.delta + 1);
        int64_t ex = vxy[k][0] - p[0];
        int64_t ey = vxy[k][1] - p[1];

        if (drop > 0 && drop * drop * 128 > (ex * ex + ey * ey) * 4) {
            return 1;
        }
    }
    return 0;
}

/*
 * A peak at a vertex (H14: N_A = H, no edge or interior point): Gouraud falls off linearly from
 * the vertex, the model is flat there, so the nearest covered centre (up to ~0.7 px away) loses.
 * Returns the brightest vertex when it is at the lobe's top and Gouraud is steep there
 * (steep_from), else -1 (no search).
 */
static int
vertex_top(const struct tri_job *j, int32_t vxy[3][2], uint8_t vrgb[3][3])
{
    int v = 0;
    int k;

    for (k = 1; k < 3; k++) {
        v = max3(vrgb[k]) > max3(vrgb[v]) ? k : v;
    }
    if (!lobe_top(j, q30_dot3(j->nu[v], j->env.lt->h))) {
        return -1;
    }
    return steep_from(j, vxy[v], max3(vrgb[v]), vxy, vrgb) ? v : -1;
}

/*
 * The plain split (no fan centre) as ring indices: 1 piece, or for n points 2 (n = 1: point p
 * on edge r: (v_r, p, v_r+2), (p, v_r+1, v_r+2)), 3 (n = 2, p on edge r, q on edge r+1:
 * (p, v_r+1, q), (v_r, p, q), (v_r, q, v_r+2)) or 4 (n = 3: the corners and the middle).
 * Returns the number of pieces.
 */
static int
plain_pieces(const struct edge_pt e[3], int pc[4][3])
{
    int vi[3];
    int ei[3];
    int n = 0;
    int m = 0;
    int r = 0;
    int k;

    for (k = 0; k < 3; k++) {
        vi[k] = m++;
        ei[k] = e[k].ok ? m++ : -1;
        n += e[k].ok;
    }
    if (n == 0 || n == 3) {
        const int t[4][3] = {{vi[0], ei[0], ei[2]},
                             {ei[0], vi[1], ei[1]},
                             {ei[2], ei[1], vi[2]},
                             {ei[0], ei[1], ei[2]}};

        for (k = 0; k < 3 * 4; k++) {
            pc[k / 3][k % 3] = n == 0 ? (k < 3 ? vi[k] : 0) : t[k / 3][k % 3];
        }
        return n == 0 ? 1 : 4;
    }
    /* rotate: n == 1: the point on edge r; n == 2: points on edges r and r+1 */
    while (n == 1 ? ei[r] < 0 : (ei[r] < 0 || ei[(r + 1) % 3] < 0)) {
        r++;
    }
    {
        const int i0 = vi[r], i1 = vi[(r + 1) % 3], i2 = vi[(r + 2) % 3];
        const int p = ei[r], q = ei[(r + 1) % 3];
        const int t1[2][3] = {{i0, p, i2}, {p, i1, i2}};
        const int t2[3][3] = {{p, i1, q}, {i0, p, q}, {i0, q, i2}};

        for (k = 0; k < 3 * (n + 1); k++) {
            pc[k / 3][k % 3] = n == 1 ? t1[k / 3][k % 3] : t2[k / 3][k % 3];
        }
        return n + 1;
    }
}

/*
 * The plain split's Gouraud value (max over channels, levels) at the Q12.4 point q: what the
 * fan centre would replace. 255 when q is in no piece (then no fan).
 */
static int
plain_at(const struct ring *r, int pc[4][3], int np, const int32_t q[2])
{
    int k;
    int c;

    for (k = 0; k < np; k++) {
        const int32_t *a = r->xy[pc[k][0]];
        const int32_t *b = r->xy[pc[k][1]];
        const int32_t *d = r->xy[pc[k][2]];
        int64_t wa = cross2(b[0] - q[0], b[1] - q[1], d[0] - q[0], d[1] - q[1]);
        int64_t wb = cross2(d[0] - q[0], d[1] - q[1], a[0] - q[0], a[1] - q[1]);
        int64_t wd = cross2(a[0] - q[0], a[1] - q[1], b[0] - q[0], b[1] - q[1]);
        int64_t det = wa + wb + wd;
        int g = 0;

        if (det == 0 || !((wa >= 0 && wb >= 0 && wd >= 0) || (wa <= 0 && wb <= 0 && wd <= 0))) {
            continue;
        }
        for (c = 0; c < 3; c++) {
            int64_t v = (wa * r->rgb[pc[k][0]][c] + wb * r->rgb[pc[k][1]][c] +
                         wd * r->rgb[pc[k][2]][c]) / det;

            g = v > g ? (int)v : g;
        }
        return g;
    }
    return 255;
}

int
highlight_draw(struct tri_job *j)
{
    int32_t vxy[3][2];
    uint32_t vz[3];
    uint8_t vrgb[3][3];
    struct edge_pt e[3];
    struct edge_pt q;
    struct ring ring;
    int pc[4][3];
    int np;
    int best = -1;
    int search = -1;
    int vtop = -1;
    int inside;
    int vmax = 0;
    int32_t lam[3];
    int k;
    int err = 0;

    for (k = 0; k < 3; k++) {
        vxy[k][0] = j->v[k].x;
        vxy[k][1] = j->v[k].y;
        vz[k] = j->v[k].z >> 8;
        lit_u8(j, j->nu[k], vrgb[k]);
        vmax = max3(vrgb[k]) > vmax ? max3(vrgb[k]) : vmax;
    }
    for (k = 0; k < 3; k++) {
        edge_point(j, k, (k + 1) % 3, vrgb[k], vrgb[(k + 1) % 3], &e[k]);
        e[k].z = e[k].ok ? depth_at(vxy, vz, e[k].xy) : 0;
        if (e[k].ok && (best < 0 || max3(e[k].rgb) > max3(e[best].rgb))) {
            best = k;
        }
    }
    /* The fan's centre: the brightest covered pixel near the triangle's peak, lit exactly
     * (Gouraud reproduces vertex values). The peak is inside (docs/METHODS.md 11 (c)), at
     * the brightest edge point when that is above every vertex (under a brighter vertex the fan
     * would only steepen Gouraud's fall-off from it), or at a vertex (vertex_top). The search
     * only where Gouraud is steep enough to lose visibly (steep_from). */
    inside = cone_peak_barycentric(j->nu, j->env.lt->h, lam);
    if (!inside && best >= 0 && max3(e[best].rgb) > vmax) {
        search = steep_from(j, e[best].xy, max3(e[best].rgb), vxy, vrgb) ? best : -1;
    } else if (!inside) {
        vtop = vertex_top(j, vxy, vrgb);
        if (vtop < 0 && best < 0) {
            return tri_emit_rgb(j, vxy, vz, vrgb); /* the common case: one TRI */
        }
    }
    ring_build(&ring, vxy, vz, vrgb, e);
    np = plain_pieces(e, pc);
    q.ok = 0;
    if (inside) {
        int32_t at[2] = {0, 0};

        for (k = 0; k < 3; k++) {
            at[0] += (int32_t)(((int64_t)vxy[k][0] * lam[k] + (1 << 29)) >> 30);
            at[1] += (int32_t)(((int64_t)vxy[k][1] * lam[k] + (1 << 29)) >> 30);
        }
        unsigned near = 0;

        if (!peak_pixel(j, vxy, vz, &ring, 0, at, Q30_ONE, &q) || !lobe_top(j, q.nh)) {
            /* no centre at the lobe's top around p: a sliver whose covered centres near the
             * peak lie farther along it (test_tri_highlight_sliver_keeps_its_peak); also from
             * its edges inward around p, as for an edge peak */
            near = 7u;
        } else {
            uint8_t top[3];

            /* visibly below the lobe's top value, with p near an edge (lam of the opposite
             * vertex < 1/8): across that edge the field may fall off far faster than the 4 x 4
             * centres sample (the H15 pairs of tests/shade/test_highlight.c) */
            lit_u8(j, j->env.lt->h, top);
            if (((int32_t)max3(top) - max3(q.rgb)) * 65536 > 2 * j->env.delta) {
                for (k = 0; k < 3; k++) {
                    near |= lam[(k + 2) % 3] < (Q30_ONE >> 3) ? 1u << k : 0;
                }
            }
        }
        if (near != 0) {
            struct edge_pt qe;

            if (peak_pixel(j, vxy, vz, &ring, near, at, Q30_ONE, &qe) &&
                (!q.ok || max3(qe.rgb) > max3(q.rgb))) {
                q = qe;
            }
        }
        if (!q.ok) {
            /* no centre inside near it: the peak point itself at H (the peak normal) */
            q.xy[0] = at[0];
            q.xy[1] = at[1];
            q.z = depth_at(vxy, vz, q.xy);
            lit_u8(j, j->env.lt->h, q.rgb);
            q.ok = ring_star(&ring, q.xy, tri_det(vxy) > 0 ? 1 : -1);
        }
    } else if (search >= 0) {
        (void)peak_pixel(j, vxy, vz, &ring, 1u << search, e[search].xy, e[search].nh, &q);
    } else if (vtop >= 0) {
        /* along both edges at the vertex: near an acute corner few centres are inside */
        (void)peak_pixel(j, vxy, vz, &ring, 1u << vtop | 1u << (vtop + 2) % 3, vxy[vtop],
                         q30_dot3(j->nu[vtop], j->env.lt->h), &q);
    }
    /* accepted when visibly (2 delta) above what the plain split gives there */
    if (q.ok && ((int32_t)max3(q.rgb) - plain_at(&ring, pc, np, q.xy)) * 65536 > 2 * j->env.delta) {
        return ring_fan(j, &ring, &q);
    }
    for (k = 0; k < np && err == 0; k++) {
        const int32_t *pa[3] = {ring.xy[pc[k][0]], ring.xy[pc[k][1]], ring.xy[pc[k][2]]};
        const uint32_t za[3] = {ring.z[pc[k][0]], ring.z[pc[k][1]], ring.z[pc[k][2]]};
        const uint8_t *ca[3] = {ring.rgb[pc[k][0]], ring.rgb[pc[k][1]], ring.rgb[pc[k][2]]};

        err = emit3(j, pa, za, ca);
    }
    return err;
}
