/*
 * firmware/shade/plan_pass.h - the adaptive method's tests (plan.c): the vertices and edges of
 * a (sub-)triangle as the tests see them, the edge test (a function of the edge alone, so both
 * triangles of a shared edge decide alike), the whole-triangle test, and the estimate whether
 * per pixel is cheaper than the pieces subdivision would take. The thresholds they compare
 * with: plan_table.h.
 *
 * The kink of max(0, N.L) (vertex N.L of both signs) never passes. The lerp normal's direction
 * sweeps the arc at a non-uniform rate where its length changes (split points, short input
 * normals): edge_skew adds that to psi^2. An edge over 90 degrees never passes: it is split.
 */
#ifndef FIRMWARE_SHADE_PLAN_PASS_H
#define FIRMWARE_SHADE_PLAN_PASS_H

#include <stdint.h>

#include "firmware/shade/plan_table.h"
#include "firmware/shade/tri_job.h"

/* Unnormalized normals carry Q1.14 << PLAN_NS_SHIFT (midpoints of sums stay exact enough). */
#define PLAN_NS_SHIFT 14

/* A vertex of the subdivision: an input vertex or a split point. */
struct pv {
    int32_t x, y;   /* Q12.16: split points exact (12 halvings of Q12.4 fit) */
    uint32_t z;     /* Q0.32 at the exact (x, y): what midpoints and centroids average */
    uint32_t zq;    /* Q0.32 at the rounded Q12.4 position: the device's depth of the vertex */
    int32_t ns[3];  /* unnormalized lerp normal */
    int32_t nu[3];  /* unit, Q2.30 */
    int32_t len;    /* |ns| (ns units): the lerp's skew between unequal lengths */
    q2_30_t d, h;   /* N.L, N.H */
    int16_t q6[3];  /* shaded colour, Q9.6 */
    uint8_t on;     /* bit i: on the input triangle's edge i (vertex i -> i + 1) */
};

/* An edge's data for the tests (plan_edge_info). */
struct pe {
    uint64_t psi2;   /* psi^2 upper bound, Q.60 */
    int64_t num;     /* interior maximum: R^2 = num (Q.60) / den (Q2.30) */
    int32_t den;     /* 0: no interior maximum, R^2 = r2 */
    int32_t r2;
    uint8_t term;    /* N.L changes sign along the edge */
    uint8_t longish; /* long enough to be split */
    uint8_t wide;    /* over 90 degrees: the psi^2 bound and the envelope's premises fail */
};

#ifndef PLAN_SPLIT_MIN
#define PLAN_SPLIT_MIN (6 << 16) /* Q12.16: edges shorter than 6 px (max |dx|, |dy|) stay whole */
#endif
#ifndef PLAN_EDGE_SLACK
#define PLAN_EDGE_SLACK 0 /* buckets: an edge passes with headroom, so its triangles mostly do */
#endif

/* An input normal (Q1.14 components a, b, c) of unit length within 2^-12 (the wire's
 * rounding): its length counts as exactly 1, so edges between two of them skip edge_skew. The
 * skew left out is <= slope psi 2^-13 (the slope: <= C kd, or E(R) / sqrt n <= 4100 levels/rad
 * at n = 1000, times the psi that pass there): < 0.01 level. */
static inline int
plan_unit_q14(int32_t a, int32_t b, int32_t c)
{
    int32_t d = (int32_t)((uint32_t)(a * a) + (uint32_t)(b * b) + (uint32_t)(c * c)) - (1 << 28);

    return d >= -(1 << 17) && d <= (1 << 17);
}

/* Twice the area of a (sub-)triangle in (1/16 px)^2, from its Q12.16 positions. */
static inline int64_t
plan_area2(const struct pv *v[3])
{
    int64_t d = (int64_t)(v[1]->x - v[0]->x) * (v[2]->y - v[0]->y) -
                (int64_t)(v[2]->x - v[0]->x) * (v[1]->y - v[0]->y);

    return (d < 0 ? -d : d) >> 24;
}

/* The colour of a vertex at unit normal u: the exact model, Q9.6. */
static inline void
plan_pv_colour(struct tri_job *j, struct pv *p, const int32_t u[3])
{
    q8_16_t val[3];
    int c;

    (void)shade_eval_unit(&j->env, u, val);
    for (c = 0; c < 3; c++) {
        int32_t v = (val[c] + (1 << 9)) >> 10;

        p->q6[c] = (int16_t)(v < 0 ? 0 : (v > 0x7fff ? 0x7fff : v));
    }
}

/*
 * The psi^2 at which the table's |f''| psi^2 / 6 bounds a triangle of squared sides A >= B >= C
 * (a = A, quarter_sum = (A + B + C) / 4): its smallest enclosing circle has r^2 <= max(A / 4,
 * (2A + B + C) / 12) (A / 4 when obtuse; A / 3 only when equilateral), and |f''| r^2 / 2 is that
 * at max(3A / 4, (A + A + B + C) / 4): a grid's right triangles get a quarter more room.
 */
static inline uint64_t
plan_enclosing_psi2(uint64_t a, uint64_t quarter_sum)
{
    uint64_t acute = (a >> 2) + quarter_sum;

    return acute > a - (a >> 2) ? acute : a - (a >> 2);
}


/*
 * The decision data of a vertex whose ns (and, if have_unit, nu) is set: nu, N.L, N.H, from ns
 * alone, so both sides of an edge see the same. dns: the colour's normal is ns + dns (the
 * reference's normal at the rounded position), lit here; NULL: an input vertex, lit only when
 * the triangle is not drawn per pixel as a whole (plan_pv_colour on nu).
 */
void plan_pv_light(struct tri_job *j, struct pv *p, int have_unit, const int32_t *dns);

/* The edge (p, q)'s data for the tests; rsqrt_n: the table's 1 / sqrt n. */
void plan_edge_info(const struct pv *p, const struct pv *q, struct pe *e, uint32_t rsqrt_n);

/* The edge's own test: it meets the bound (no kink, not wide). */
int plan_edge_pass(const int32_t *tab, const struct pe *e);

/* The whole (sub-)triangle meets the Gouraud bound. */
int plan_tri_pass(const int32_t *tab, const struct pv *v[3], const struct pe e[3]);

/* A failing (sub-)triangle of twice-area d ((1/16 px)^2): is per pixel cheaper than subdividing
 * it? zip: it will be zipped (plan_split.h). */
int plan_cheaper_per_pixel(const int32_t *tab, const struct pv *v[3], const struct pe e[3],
                           int64_t d, int zip);

#endif /* FIRMWARE_SHADE_PLAN_PASS_H */
