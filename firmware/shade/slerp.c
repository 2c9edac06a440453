/*
 * firmware/shade/slerp.c - spherical-angular interpolation along a span by the Chebyshev
 * recurrence (docs/METHODS.md 10; Barrera-Hast-Bengtsson 2004), piecewise between exactly
 * renormalized lerp normals; and the bound that sizes those pieces (shared with bisection.c).
 *
 * Why pieces: the reference renormalizes the lerp normal n0 + j dn per pixel. That normal stays
 * on one great circle (the plane through the origin and the lerp line), but at the angle
 * theta(j) = atan(tau(j)), tau = tan(theta) affine in j (theta from the line's closest point),
 * while slerp moves at a uniform angle. Between two exact normals L pixels apart the two differ
 * by at most dtau^2 max|atan''| / 8 = dtau^2 f / 4, dtau = L dtau/dj, f = max |tau| / (1+tau^2)^2
 * over the piece (<= 0.325 at tau = 1/sqrt 3): span_arc_piece() picks the longest piece whose
 * deviation times the steepest shading slope S (levels per radian, from the material:
 * C kd + 255 ks max_g n cos^(n-1) g sin g) stays below 0.7 delta.
 *
 * The recurrence on a piece of L px from the unit normal N_a (pixel p0) to N_b (pixel p0 + L),
 * psi between them, phi = psi / L: any linear functional x = N.V obeys x(j+1) = 2 cos(phi) x(j)
 * - x(j-1); we run it in difference form, D(j) = x(j+1) - x(j): x += D, D -= k x, with
 * k = 2 (1 - cos phi) computed as a normalized mantissa (km * 2^-ks) and D with e extra fraction
 * bits (docs/METHODS.md 10: rounding's quadratic growth is cut by 2^e); the loop's k is km shifted
 * to D's scale (>= 27 bits), so both updates shift by e. Seeds without any
 * trigonometry and without unit vectors: sin^2 psi = L^2 |n0 x dn|^2 / (|N_a|^2 |N_b|^2) from
 * the line's invariant and the ends' rsqrt (chord2_line: full relative precision), hence
 * sin^2(psi/2) = |N_a - N_b|^2 / 4 by a series; then short series
 * (psi <= 0.35 rad per piece: every dropped term < 3e-6 relative) for psi^2, k and
 * rho = sin(phi) / sin(psi), and D(0) = -k/2 x_a + (x_b - x_a + 2 sin^2(psi/2) x_a) rho.
 * Every piece end is exact, so is the last pixel (seam, H8).
 *
 * Ranges: x in [-1, 1] Q2.30; per pixel 2 x (sra, add, mulh, sra, sub) plus the shading tail.
 * Cost (bench large, n = 100, QEMU exec trace): the pixel loop 60.1 instructions, a piece ~870
 * (seeds ~270, c2 and the next length ~240, the bound ~225, the exact end ~140), pieces 53 px
 * on average: firmware/shade/README.md.
 */
#include "firmware/shade/span.h"

#include "firmware/fixed/fxmath.h"

/* Pieces are at most this long in tan(theta) (the series' range: psi <= dtau <= 0.35 rad). */
#define DTAU_MAX_Q16 22938 /* 0.35 in Q16.16 */
#define TAU_PEAK_Q16 37837 /* 1/sqrt(3): where |tau| / (1 + tau^2)^2 peaks */
#define TAU_CAP_Q16  (16 << 16)

/* The last line's invariants: n0 x dn and |dn|^2, so |n0 x dn| (isqrt64) and tau' (a 64-bit
 * division), are the same on every span of one lerp line (n0 moves along dn: the pieces of a
 * cut span, the rows of a triangle whose normals do not change with y); the material's part
 * depends on the material and delta only. Reused only when those inputs are equal, so the bound is bit
 * for bit the one computed afresh (no state that changes a result). */
static struct {
    const struct shade_material *m;
    uint32_t mat[5]; /* what the bound reads of *m: dif[3], spec, n (re-prepared in place) */
    int32_t delta;
    int32_t dn[3];
    int64_t cr[3];
    struct arc_bound b; /* all but tau0 */
    int sft;
    uint32_t mq;
    uint32_t mn; /* |n0 x dn|^2 = mn 2^(mz + 124), mn normalized (0: the line through 0): */
    int mz;      /* slerp's seeds (sin^2 psi) */
    int valid;
} line_cache;

void
span_arc_bound_init(const struct shade_env *env, const struct shade_span_in *s,
                    struct arc_bound *b)
{
    const struct shade_material *m = env->m;
    const int32_t *n = s->n0;
    const int32_t *d = s->dn;
    int64_t t0 = q_dot3_64(n, d);
    uint64_t e2 = (uint64_t)((int64_t)d[0] * d[0]) + (uint64_t)((int64_t)d[1] * d[1]) +
                  (uint64_t)((int64_t)d[2] * d[2]);
    int64_t cr[3];
    uint64_t big = 0;
    uint64_t mm = 0;
    uint32_t mq;
    int sft;
    int c;

    cr[0] = (int64_t)n[1] * d[2] - (int64_t)n[2] * d[1];
    cr[1] = (int64_t)n[2] * d[0] - (int64_t)n[0] * d[2];
    cr[2] = (int64_t)n[0] * d[1] - (int64_t)n[1] * d[0];
    if (line_cache.valid && line_cache.m == m && line_cache.mat[0] == m->dif[0] &&
        line_cache.mat[1] == m->dif[1] && line_cache.mat[2] == m->dif[2] &&
        line_cache.mat[3] == m->spec && line_cache.mat[4] == (uint32_t)m->p.n &&
        line_cache.delta == env->delta &&
        line_cache.dn[0] == d[0] && line_cache.dn[1] == d[1] && line_cache.dn[2] == d[2] &&
        line_cache.cr[0] == cr[0] && line_cache.cr[1] == cr[1] && line_cache.cr[2] == cr[2]) {
        *b = line_cache.b;
        sft = line_cache.sft;
        mq = line_cache.mq;
        b->tau0 = 0;
        if (b->c == 0 || b->c == 0xffffffffu) {
            return;
        }
    } else {
        {
            /* slope bound parts (levels per radian, Q.8): C kd; 255 ks times g(n) = max_g n
             * cos^(n-1) g sin g <= 0.61 sqrt(n) + 0.4 (Q16.16); budget 4 eps = 2.8 delta */
            uint32_t dif = m->dif[0] > m->dif[1] ? m->dif[0] : m->dif[1];

            b->m = m;
            b->dif = (dif > m->dif[2] ? dif : m->dif[2]) >> 15;
            b->spec = m->spec >> 15;
            b->g = fx_isqrt32((uint32_t)m->p.n) * 157u + 26214u;
            b->n = (uint32_t)m->p.n >> 16;
            b->eps4 =
                (uint32_t)(((uint64_t)(uint32_t)(env->delta > 0 ? env->delta : 1) * 717u) >> 16);
        }
        for (c = 0; c < 3; c++) {
            uint64_t a = (uint64_t)(cr[c] < 0 ? -cr[c] : cr[c]);

            big = a > big ? a : big;
        }
        sft = big >> 31 ? 64 - q_clz64(big) - 31 : 0;
        for (c = 0; c < 3; c++) {
            int64_t v = cr[c] >> sft;

            mm += (uint64_t)(v * v);
        }
        mq = fx_isqrt64(mm); /* m = |n0 x dn| = mq 2^sft (Q4.60): line distance times |dn| */
        b->tau0 = 0;
        if (e2 == 0) {
            b->c = 0; /* constant normal */
        } else if (mq == 0 || (e2 >> sft) >= mq) {
            b->c = 0xffffffffu; /* dtau/dj >= 1 (or the line through 0): every pixel exact */
        } else {
            b->c = (uint32_t)(((e2 >> sft) << 32) / mq); /* tau' = |dn|^2 / m, UQ0.32 */
        }
        line_cache.m = m;
        line_cache.mat[0] = m->dif[0];
        line_cache.mat[1] = m->dif[1];
        line_cache.mat[2] = m->dif[2];
        line_cache.mat[3] = m->spec;
        line_cache.mat[4] = (uint32_t)m->p.n;
        line_cache.delta = env->delta;
        for (c = 0; c < 3; c++) {
            line_cache.dn[c] = d[c];
            line_cache.cr[c] = cr[c];
        }
        line_cache.b = *b;
        line_cache.sft = sft;
        line_cache.mq = mq;
        {
            /* mm = |n0 x dn|^2 2^-2sft = mn 2^(32 - zm) */
            int zm = mm ? q_clz64(mm) : 0;

            line_cache.mn = (uint32_t)((mm << zm) >> 32);
            line_cache.mz = 2 * sft - zm - 92;
        }
        line_cache.valid = 1;
        if (b->c == 0 || b->c == 0xffffffffu) {
            return;
        }
    }
    {
        int64_t num = t0 >> sft; /* tau(0) = (n0 . dn) / m, Q16.16 clamped to +-2^14 */
        int64_t lim = (int64_t)mq << 14;

        if (num >= lim) {
            b->tau0 = 1 << 30;
        } else if (num <= -lim) {
            b->tau0 = -(1 << 30);
        } else {
            b->tau0 = (int32_t)((num * 65536) / (int64_t)mq);
        }
    }
}

/* The steepest slope (levels per radian, Q.8) on a piece starting at N.H = xh = cos(gamma)
 * (sin gamma = sg, Q16.16) and turning by at most dth (Q16.16) rad: N.H <= xh + sg dth + dth^2/2
 * there; the specular part n x^(n-1) from the power table (n x^n / x <= 2 n x^n for x >= 1/2,
 * <= 1 below), never above g(n). */
static uint32_t
slope_q8(const struct arc_bound *b, int32_t xh, uint32_t sg, uint64_t dth)
{
    int64_t xm = (int64_t)xh + (int64_t)((sg * dth) >> 2) + (int64_t)((dth * dth) >> 3);
    uint32_t g = b->g;

    if (xm <= 0) {
        return b->dif;
    }
    if (xm < Q30_ONE) {
        uint32_t gl = 1u << 16;

        if (xm >= Q30_ONE / 2) {
            int32_t t = brdf_table_lookup(b->m->pow_lut, b->m->pow_mult, Q30_ONE - (int32_t)xm);

            gl = 2u * b->n * (uint32_t)(t >> 14);
        }
        g = gl < g ? gl : g;
    }
    return b->dif + (uint32_t)(((uint64_t)b->spec * g) >> 16);
}

/* The bound's two sides for the piece [p0, p0 + len] (N.H = xh, sin gamma = sg at p0): the
 * deviation times the slope *lhs against the budget *rhs (2^-40 units, < 2^60); the piece fits
 * when *lhs <= *rhs. */
static inline __attribute__((always_inline)) void
piece_sides(const struct arc_bound *b, int p0, int len, int32_t xh, uint32_t sg, uint64_t *lhs,
            uint64_t *rhs)
{
    uint64_t dtau = ((uint64_t)b->c * (uint32_t)len) >> 16; /* Q16.16 */
    int64_t ta = (int64_t)b->tau0 + (int64_t)(((uint64_t)b->c * (uint32_t)p0) >> 16);
    int64_t tb = ta + (int64_t)dtau;
    int64_t lo;
    int64_t hi;
    uint64_t ts;
    uint64_t u;
    uint64_t ul;

    if (ta < 0 && tb > 0) {
        lo = 0;
        hi = -ta > tb ? -ta : tb;
    } else {
        lo = ta < 0 ? -tb : ta;
        hi = ta < 0 ? -ta : tb;
    }
    /* f = |tau| / (1 + tau^2)^2 is largest at 1/sqrt 3 (clamped: f falls beyond it) */
    ts = (uint64_t)(TAU_PEAK_Q16 < lo ? lo : (TAU_PEAK_Q16 > hi ? hi : TAU_PEAK_Q16));
    ts = ts > TAU_CAP_Q16 ? TAU_CAP_Q16 : ts;
    u = 65536u + ((ts * ts) >> 16); /* 1 + tau^2, Q16.16 (< 2^25) */
    /* the piece turns by <= dtau cos^2(theta) <= dtau / (1 + lo^2) */
    ul = lo > TAU_CAP_Q16 ? (uint64_t)TAU_CAP_Q16 : (uint64_t)lo;
    ul = 65536u + ((ul * ul) >> 16);
    /* dtau^2 tau S <= 4 eps (1 + tau^2)^2 */
    *lhs = ((dtau * dtau * ts) >> 16) *
           slope_q8(b, xh, sg, (uint32_t)(dtau << 16) / (uint32_t)ul);
    *rhs = u * u * b->eps4;
}

/* |tau| range of the piece [p0, p0 + len] -> is its deviation times the slope within budget? */
static int
piece_fits(const struct arc_bound *b, int p0, int len, int32_t xh, uint32_t sg)
{
    uint64_t lhs;
    uint64_t rhs;

    if ((((uint64_t)b->c * (uint32_t)len) >> 16) > DTAU_MAX_Q16) {
        return len == 1;
    }
    piece_sides(b, p0, len, xh, sg, &lhs, &rhs);
    return lhs <= rhs;
}

/* sin gamma = sqrt((1 - x)(1 + x)) (x = N.H = cos gamma, Q2.30) by the LUT rsqrt (2^-15), plus
 * 2^-12 of margin, Q16.16 */
static uint32_t
sin_gamma(int32_t xh)
{
    uint32_t sg = 1u << 16;

    if (xh > -Q30_ONE && xh < Q30_ONE) {
        uint32_t v = (uint32_t)(((uint64_t)(Q30_ONE - xh) * (uint64_t)(Q30_ONE + xh)) >> 30);
        int hs;
        uint32_t r = v ? fx_rsqrt32(v, &hs) : 0;

        sg = v ? (uint32_t)(((uint64_t)v * r) >> (45 - hs)) + 16u : 16u;
        sg = sg > (1u << 16) ? 1u << 16 : sg;
    }
    return sg;
}

int
span_arc_piece(const struct arc_bound *b, int p0, int lmax, int32_t xh)
{
    int len = lmax;
    uint32_t sg;

    if (b->c == 0) {
        return lmax;
    }
    sg = sin_gamma(xh);
    while (len > 1 && !piece_fits(b, p0, len, xh, sg)) {
        len >>= 1;
    }
    return len;
}

/* Slerp's piece length without the powers of two (span_arc_piece halves, so its pieces are 1/2 to 1
 * of the longest that fits, and usually costs two tries): one evaluation of the bound at the guess
 * *g. It grows like len^2 at a nearly constant f and slope, so the length where it would be met is
 * len sqrt(rhs / lhs). When the guess fits it is taken, and that length is the next piece's guess
 * (with no margin: README.md). When it does not, the shorter length L' = floor(len sqrt(rhs / lhs))
 * is taken without another evaluation: f's maximum over [tau_a, tau_b] and the slope's bound at N.H
 * <= xh + sg dth + dth^2/2 (dth the turn) bound those of any shorter piece from the same start, so
 * the guess's deviation times slope scaled by (L' / len)^2 <= the budget is the bound for L' (the
 * ratio is rounded down: rhs truncated, lhs rounded up, floor isqrt), and at least 1/16 shorter
 * than the guess (as when the shorter length was evaluated again; README.md). lmax <= the series'
 * range (DTAU_MAX_Q16) and <= 256. */
static int
slerp_piece_len(const struct arc_bound *b, int p0, int lmax, int32_t xh, int *g)
{
    uint32_t sg = sin_gamma(xh);
    int len = *g < lmax ? *g : lmax;
    uint64_t lhs;
    uint64_t rhs;
    uint32_t x;

    len = len < 1 ? 1 : len;
    piece_sides(b, p0, len, xh, sg, &lhs, &rhs);
    if (rhs >= 4 * lhs) {
        *g = 2 * len; /* fits with room to spare: twice as long next */
        return len;
    }
    {
        /* q = rhs / lhs in Q8 from 22-bit parts (32-bit division; lhs rounded up, so q never
         * exceeds the ratio), nn = len^2 q <= len^2 rhs / lhs, x = floor(sqrt(nn)) by Newton
         * from above (x decreases to the floor root, then x^2 <= nn stops it) */
        int sh = 64 - q_clz64(lhs) - 22;
        uint32_t l = (uint32_t)(sh > 0 ? lhs >> sh : lhs) + 1u;
        uint32_t r = (uint32_t)(sh > 0 ? rhs >> sh : rhs);
        uint32_t nn = ((uint32_t)(len * len) * ((r << 8) / l)) >> 8;

        x = (uint32_t)(lhs <= rhs ? 2 * len : len);
        while (x * x > nn) {
            x = (x + nn / x) >> 1;
        }
    }
    if (lhs <= rhs || len == 1) {
        *g = x < 1 ? 1 : (int)x;
        return len;
    }
    /* x < len (q < 1); at least 1/16 shorter (above); a 1-px piece is exact */
    len = (int)x < len - 1 - (len >> 4) ? (int)x : len - 1 - (len >> 4);
    len = len < 1 ? 1 : len;
    *g = len;
    return len;
}

/* The exact N.L, N.H at pixel j, and 1/|N| of the lerp normal there (r 2^-(32 - sh/2) =
 * 2^30 / |N|, for the seeds' sin^2 psi). */
struct end {
    int32_t x[2];
    uint32_t r;
    int sh;
};

/* The span's lerp normal N(j) = n0 + j dn without its components: N.L and N.H are affine and
 * |N|^2 quadratic in j, exact in 64 bits (Q4.60; the span's normals do not wrap: the plane's
 * values inside the triangle), so an end costs two multiply-adds and a Horner step instead of
 * three components and three dot products. */
struct line {
    int64_t l0, l1; /* N.L = l0 + j l1 */
    int64_t h0, h1; /* N.H = h0 + j h1 */
    uint64_t q0, q1, q2; /* |N|^2 = q0 + j (q1 + j q2) */
    int32_t vl, vh; /* -V's N.L, N.H (a zero lerp normal) */
};

static void
line_init(const struct shade_env *env, const struct shade_span_in *s, struct line *ln)
{
    static const int32_t mv[3] = {0, 0, -Q30_ONE};

    ln->l0 = q_dot3_64(s->n0, env->lt->l);
    ln->l1 = q_dot3_64(s->dn, env->lt->l);
    ln->h0 = q_dot3_64(s->n0, env->lt->h);
    ln->h1 = q_dot3_64(s->dn, env->lt->h);
    ln->q0 = (uint64_t)q_dot3_64(s->n0, s->n0);
    ln->q1 = (uint64_t)q_dot3_64(s->n0, s->dn) << 1;
    ln->q2 = (uint64_t)q_dot3_64(s->dn, s->dn);
    ln->vl = q30_dot3(mv, env->lt->l);
    ln->vh = q30_dot3(mv, env->lt->h);
}

/* v 2^-k as int32 for 0 <= k <= 31 (the caller knows it fits): no 64-bit shift call */
static inline int32_t
shr64_32(int64_t v, int k)
{
    uint32_t lo = (uint32_t)v;
    uint32_t hi = (uint32_t)((uint64_t)v >> 32);

    return (int32_t)((lo >> k) | ((hi << 1) << (31 - k)));
}

/* (d r) 2^-31 (d signed, r < 2^31): the full product, as (int64 d r) >> 31 */
static inline int32_t
mul_r31(int32_t d, uint32_t r)
{
    int64_t p = (int64_t)d * (int64_t)r;

    return (int32_t)((uint32_t)(p >> 32) << 1 | (uint32_t)p >> 31);
}

static void
end_at(const struct line *ln, int j, struct end *e)
{
    uint64_t ju = (uint32_t)j; /* j >= 0: unsigned products, the same bits as signed */
    uint64_t q = ln->q0 + ju * (ln->q1 + ju * ln->q2);
    uint32_t hi = (uint32_t)(q >> 32);
    uint32_t lo = (uint32_t)q;
    int sh = 0;

    if (hi == 0) {
        if (lo == 0) {
            /* a zero lerp normal: -V, as span_unit_normal (only where every pixel is exact:
             * the line through 0 has n0 x dn = 0, so r is never read) */
            e->x[0] = ln->vl;
            e->x[1] = ln->vh;
            e->r = 0;
            e->sh = 0;
            return;
        }
        hi = lo;
        lo = 0;
        sh = 32;
    }
    {
        /* 1/|n| from the 32-bit mantissa m = q 2^(sh-32) in [1, 4) (UQ2.30, sh even): the LUT
         * rsqrt with one Newton step (2^-15), then one more in 32-bit mulhu arithmetic
         * (~2^-29): a third of fx_normalize3's cost (2 Newton steps in 64 bits), each
         * component within ~3 ulp */
        int z = q_clz32(hi) & ~1;
        uint32_t m = z ? hi << z | lo >> (32 - z) : hi;
        uint32_t r = fx_rsqrt_lut[(m >> 24) - 64]; /* UQ1.31 */
        int k;

        r = q_mulhu(r, (3u << 28) - q_mulhu(m, q_mulhu(r, r))) << 3;
        r = r > 0x7fffffffu ? 0x7fffffffu : r;
        r = q_mulhu(r, (3u << 28) - q_mulhu(m, q_mulhu(r, r))) << 3;
        r = r > 0x7fffffffu ? 0x7fffffffu : r;
        sh += z;
        e->r = r;
        e->sh = sh;
        /* N.V / |N| without the unit vector: |N.V| 2^(sh/2) < 2^62 (|N| 2^(sh/2) < 2^32,
         * |V| = 2^30), so the dot is scaled up first (full precision at any |N|), then
         * times r: x = dot r 2^-(62 - sh/2), Q2.30 */
        k = 31 - sh / 2;
        e->x[0] = mul_r31(shr64_32((int64_t)((uint64_t)ln->l0 + ju * (uint64_t)ln->l1), k), r);
        e->x[1] = mul_r31(shr64_32((int64_t)((uint64_t)ln->h0 + ju * (uint64_t)ln->h1), k), r);
    }
}

/* 4 sin^2(psi/2) = c2 as a mantissa and exponent: c2 = m 2^ex, m in [2^31, 2^32) (m = 0: c2 = 0).
 * Keeping it normalized spares the seeds a 64-bit value and its renormalization. */
struct chord {
    uint32_t m;
    int ex;
};

/* c2 between the ends a (pixel p) and b (pixel p + len) of one lerp line: N_a x N_b = len
 * (n0 x dn), so sin^2 psi = len^2 |n0 x dn|^2 / (|N_a|^2 |N_b|^2) from the line's invariant
 * (|n0 x dn|^2 = mn 2^(mz + 124), mn normalized) and the ends' 1/|N|, no unit vectors; then
 * 2 (1 - cos psi) = s + s^2/4 + s^3/8 + 5 s^4/64 + 7 s^5/128 (s <= 0.118: the dropped terms
 * < 1e-6 relative). */
static struct chord
chord2_line(uint32_t mn, int mz, const struct end *a, const struct end *b, int len)
{
    struct chord c = {0, 0};
    uint32_t rq;
    uint64_t pr;
    int zp;
    uint32_t sm;
    int ex;
    int s32sh;
    uint32_t s32;
    uint32_t s2;
    uint32_t f;

    if (mn == 0 || a->r == 0 || b->r == 0) {
        return c;
    }
    rq = q_mulhu(a->r, b->r) << 2;       /* ra rb = rq 2^30 (r < 2^31) */
    pr = (uint64_t)q_mulhu(mn, q_mulhu(rq, rq)) * (uint32_t)(len * len);
    zp = q_clz64(pr);
    sm = (uint32_t)((pr << zp) >> 32);
    /* s = pr 2^(mz + sha + shb) = sm 2^ex */
    ex = mz + a->sh + b->sh + 32 - zp;
    s32sh = -(ex + 32); /* s in UQ0.32 = sm >> s32sh */
    s32 = s32sh <= 0 ? 0xffffffffu : (s32sh >= 32 ? 0 : sm >> s32sh);
    s2 = q_mulhu(s32, s32);
    f = 0x80000000u + (((s32 >> 2) + (s2 >> 3) + q_mulhu(q_mulhu(s2, s32), 0x14000000u) +
                        q_mulhu(q_mulhu(s2, s2), 0x0e000000u)) >>
                       1); /* UQ1.31 */
    c.m = q_mulhu(sm, f); /* c2 = m 2^(ex + 1), m in [2^30, 2^32) (sm, f >= 2^31) */
    c.ex = ex + 1;
    if (c.m < 0x80000000u) {
        c.m <<= 1;
        c.ex--;
    }
    return c;
}

/* x 2^-k for any k >= 0 (floor, as the 64-bit shift would give) */
static inline int32_t
sra_sat(int32_t x, int k)
{
    return x >> (k < 31 ? k : 31);
}

/* One pixel from exact N.L, N.H (not through shade_tail_pixel: its only call must stay the
 * piece loop's, so that the compiler inlines it there). */
static void
put_exact(const struct shade_env *env, const struct end *e, uint8_t *p)
{
    q8_16_t out[3];

    shade_combine(env->m, e->x[0], brdf_spec(env->m, env->brdf, q30_one_minus_sat(e->x[1])),
                  out);
    span_put(p, out);
}

/* Pixels p0 .. p0 + len - 1 of the arc from a (pixel p0) to b (pixel p0 + len). */
/* The pixel loop: x_l = N.L and x_h = N.H by the recurrence. Inlined twice, once with the
 * table BRDF as a constant (the bench's and the default: no per-pixel BRDF test, two registers
 * fewer), once for the others. */
static inline __attribute__((always_inline)) void
piece_loop(const struct shade_tail *tail, enum shade_brdf brdf, int32_t xl, int32_t dl, int32_t xh,
           int32_t dh, int32_t km, int e, int len, uint8_t *p)
{
    /* locals, so the byte stores cannot force reloads (they may alias anything) */
    struct shade_tail t = *tail;
    uint8_t *end = p + 3 * len;

    t.brdf = brdf;
    while (p != end) {
        shade_tail_pixel(&t, xl, Q30_ONE - xh, p);
        p += 3;
        xl += dl >> e;
        dl -= q_mulh(km, xl) >> e;
        xh += dh >> e;
        dh -= q_mulh(km, xh) >> e;
    }
}

/* flatten: both copies of the pixel loop get shade_tail_pixel inlined */
static __attribute__((flatten)) void
piece(const struct shade_env *env, const struct shade_tail *tail, const struct end *a,
      const struct end *b, struct chord c2, int len, uint8_t *p)
{
    uint32_t cq = 0;
    uint32_t c31 = 0;
    uint32_t p1;
    uint32_t psi2;
    uint32_t w2;
    uint32_t rl;
    uint32_t rho;
    int32_t km = 0;
    int32_t kq;
    int ks = 0;
    int shift = 0;
    int e = 0;
    int32_t dq[2];
    int v;

    if (len == 1) {
        put_exact(env, a, p);
        return;
    }
    if (c2.m != 0 && c2.ex > -64) {
        /* c2 in UQ0.32 (the series) and 2^31 c2 (cos psi); c2 <= 0.125: ex <= -34 */
        int sq = -(c2.ex + 32);

        cq = sq < 32 ? c2.m >> sq : 0;
        c31 = sq < 31 ? c2.m >> (sq + 1) : 0;
    }
    /* c2 = |N_a - N_b|^2 = 4 sin^2(psi/2) (<= 0.125: psi <= 0.35); the series in UQ0.32 (their
     * terms need no more): psi^2 = c2 (1 + c2/12 + c2^2/90), phi^2 = psi^2 / len^2,
     * k = phi^2 (1 - phi^2/12), psi / sin psi = 1 + psi^2/6 + 7 psi^4/360 + 31 psi^6/15120,
     * sin phi / phi = 1 - phi^2/6 + phi^4/120 */
    p1 = 0x80000000u + ((q_mulhu(cq, 0x15555555u) + q_mulhu(q_mulhu(cq, cq), 0x02d82d83u)) >> 1);
    psi2 = q_mulhu(cq, p1) << 1;
    w2 = psi2 / (uint32_t)(len * len);
    rl = 0xffffffffu / (uint32_t)len + 1u; /* 2^32 / len, UQ0.32 (>= 24 bits) */
    {
        uint32_t q2 = q_mulhu(psi2, psi2);
        uint32_t a1 = 0x80000000u + ((q_mulhu(psi2, 0x2aaaaaabu) + q_mulhu(q2, 0x04fa4fa5u) +
                                      q_mulhu(q_mulhu(q2, psi2), 0x00865dbbu)) >>
                                     1);
        uint32_t b1 =
            0x80000000u - ((q_mulhu(w2, 0x2aaaaaabu) - q_mulhu(q_mulhu(w2, w2), 0x02222222u)) >> 1);

        rho = q_mulhu(a1, b1) << 1; /* rho len = (psi / sin psi)(sin phi / phi), UQ1.31 */
    }
    if (c2.m != 0) {
        /* k at full relative precision: c2's mantissa times the series factor times 1/len^2
         * (normalized): km in [2^28, 2^30.02), k = km 2^-ks */
        uint32_t r2 = 0xffffffffu / (uint32_t)(len * len) + 1u;
        int zr = q_clz32(r2);
        uint32_t pk = q_mulhu(p1, 0xffffffffu - q_mulhu(w2, 0x15555555u)); /* UQ1.31 */

        km = (int32_t)(q_mulhu(q_mulhu(c2.m, pk), r2 << zr) >> 1);
        ks = -2 - c2.ex + zr;
        /* e: D 2^(30+e) < 2^29 with |D| <= phi < 2^((30.02 - ks) / 2) */
        e = (ks - 32) / 2 - 1;
        e = e < 0 ? 0 : e;
        shift = ks - 32 - e;
        if (shift < 0 || shift > 31) {
            /* phi too small for k to matter (k < 2^-62): a straight line, e = 0 too (shift
             * <= 31 keeps e <= 29, so x += D >> e never shifts by 32 or more) */
            km = 0;
            shift = 0;
            e = 0;
        }
    }
    /* the loop's k: km 2^-(shift - e) (shift - e <= 3: 27 bits or more), so that D and k x
     * share the one shift by e (a register fewer in the pixel loop) */
    kq = km >> (shift - e);
    for (v = 0; v < 2; v++) {
        int32_t xa = a->x[v];
        /* x_b - x_a cos(psi), with 1 - cos psi = c2 / 2 (2^31 c2 <= 2^28: a signed mulh);
         * |bb| < 2^29 */
        int32_t bb = b->x[v] - xa + q_mulh(xa, (int32_t)c31);
        /* k x_a / 2 in D's units: (x_a km) 2^-(ks + 1 - e), ks + 1 - e >= 33 */
        int32_t t1 = km ? sra_sat(q_mulh(xa, km), ks - 31 - e) : 0;
        /* bb rho / len in D's units (e < 32; |bb rho| 2^-31 < 2^30) */
        int32_t br = (int32_t)(((int64_t)bb * (int64_t)(uint64_t)rho) >> 31);
        int64_t pl = (int64_t)br * (int64_t)(uint64_t)rl;
        int32_t t2 = e > 0 ? shr64_32(pl, 32 - e) : (int32_t)(pl >> 32);

        /* + half an x ulp: x += D >> e then rounds to nearest instead of down (no bias that
         * grows with the piece length); the updates of D keep the offset */
        dq[v] = t2 - t1 + (e > 0 ? 1 << (e - 1) : 0);
    }
    {
        int32_t xh = a->x[1];
        int32_t dh = dq[1];

        /* lambda = 1 - N.H below needs N.H > -1 (no int32 overflow): an end below -0.9 puts
         * the whole piece (<= 0.35 rad, ends <= 0.35 apart) below -0.5, where the specular
         * term is 0 anyway, so N.H is replaced by -0.5 (the recurrence keeps it in
         * [-0.5, -0.46]); else the arc stays above -0.97 */
        if (a->x[1] < -(Q30_ONE / 10) * 9 || b->x[1] < -(Q30_ONE / 10) * 9) {
            xh = -(Q30_ONE / 2);
            dh = e > 0 ? 1 << (e - 1) : 0;
        }
        if (tail->brdf == SHADE_BRDF_TABLE) {
            piece_loop(tail, SHADE_BRDF_TABLE, a->x[0], dq[0], xh, dh, kq, e, len, p);
        } else {
            piece_loop(tail, tail->brdf, a->x[0], dq[0], xh, dh, kq, e, len, p);
        }
    }
}

void
span_slerp_arc(struct shade_env *env, const int32_t na[3], const int32_t nb[3], int len,
               uint8_t *rgb)
{
    struct shade_tail tail;
    struct end ends[2];
    int64_t c2 = 0;
    int k;

    for (k = 0; k < 3; k++) {
        int64_t dd = (int64_t)na[k] - nb[k];

        c2 += dd * dd; /* unit ends: |N_a - N_b|^2 = 4 sin^2(psi/2) directly */
    }
    ends[0].x[0] = q30_dot3(na, env->lt->l);
    ends[0].x[1] = q30_dot3(na, env->lt->h);
    ends[1].x[0] = q30_dot3(nb, env->lt->l);
    ends[1].x[1] = q30_dot3(nb, env->lt->h);
    shade_tail_load(&tail, env);
    {
        struct chord ch = {0, 0};

        if (c2 != 0) {
            int z = q_clz64((uint64_t)c2);

            ch.m = (uint32_t)(((uint64_t)c2 << z) >> 32); /* c2 = m 2^(32 - z - 60) */
            ch.ex = -28 - z;
        }
        piece(env, &tail, &ends[0], &ends[1], ch, len, rgb);
    }
}

void
span_slerp(struct shade_env *env, const struct shade_span_in *s, uint8_t *rgb)
{
    struct arc_bound bd;
    struct shade_tail tail;
    struct line ln;
    struct end ends[2];
    int w = s->w;
    int p0 = 0;
    int len;
    int guess = SHADE_SLERP_RESTART;
    int lmax = SHADE_SLERP_RESTART;
    int cur = 0;

    if (w <= 4) {
        /* Too short for two seeds plus a recurrence: every pixel exact (H7). */
        int j;

        for (j = 0; j < w; j++) {
            int32_t n[3];
            q8_16_t out[3];

            span_unit_normal(s, j, n);
            shade_eval_unit(env, n, out);
            span_put(rgb + 3 * j, out);
        }
        return;
    }
    span_arc_bound_init(env, s, &bd);
    if (bd.c != 0) {
        /* the series' range: dtau = c len <= DTAU_MAX_Q16 (c saturated: 1 px) */
        uint32_t lt = bd.c == 0xffffffffu ? 1u : ((uint32_t)DTAU_MAX_Q16 << 16) / bd.c;

        lmax = lt < (uint32_t)lmax ? (lt < 1 ? 1 : (int)lt) : lmax;
    }
    shade_tail_load(&tail, env);
    line_init(env, s, &ln);
    end_at(&ln, 0, &ends[0]);
    env->exact_evals++;
    while (p0 < w - 1) {
        int rem = w - 1 - p0;

        /* the next piece: the longest the bound allows, from the last one's guess */
        len = bd.c == 0 ? (rem < lmax ? rem : lmax)
                        : slerp_piece_len(&bd, p0, rem < lmax ? rem : lmax, ends[cur].x[1], &guess);
        end_at(&ln, p0 + len, &ends[cur ^ 1]);
        env->exact_evals++;
        piece(env, &tail, &ends[cur], &ends[cur ^ 1],
              len > 1 ? chord2_line(line_cache.mn, line_cache.mz, &ends[cur], &ends[cur ^ 1], len)
                      : (struct chord){0, 0},
              len, rgb + 3 * p0);
        cur ^= 1;
        p0 += len;
    }
    put_exact(env, &ends[cur], rgb + 3 * (w - 1));
}
