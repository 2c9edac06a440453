/*
 * firmware/shade/plan.c - the adaptive method (docs/METHODS.md 11 with method 4's refinement): per
 * triangle, Gouraud wherever a bound proves it within delta, else adaptive subdivision into
 * sub-triangles that meet the bound (the CPU evaluates the exact model only at the new
 * vertices), per pixel only where subdivision stops (terminator, highlight cores at high n).
 *
 * plan_draw runs the steps in order: set up the input triangle; a triangle of <= PLAN_FEW_PIXELS
 * pixel centres skips all the rest: each pixel by span_duff, its normal from the barycentrics
 * (plan_few.h; no vertex normalization, lighting or planes); one under PLAN_QUICK_AREA px that
 * fails the bound even at lower bounds taken from its Q1.14 normals goes per pixel before any
 * of it (surely_per_pixel); else the subdivision (plan_split.h) from the input triangle, a
 * stack of (sub-)triangles, each tested (plan_pass.h, against the thresholds of plan_table.h)
 * and decided (decide) into one of the steps of enum plan_step, which a switch carries out.
 * A (sub-)triangle whose pieces would cost more than its pixels (plan_cheaper_per_pixel:
 * highlight cores at high n, the kink, wide spreads) goes per pixel at once; below the input
 * triangle it widens the sides its neighbours split (PIECE_WIDE), so the rounded split points
 * leave no gap.
 */
#include "firmware/shade/methods.h"

#include <string.h>

#include "firmware/shade/plan_few.h"
#include "firmware/shade/plan_split.h"

/* What becomes of one (sub-)triangle, in the order decide() tries them. */
enum plan_step {
    /* a highlight core or the kink: per pixel beats the pieces it would take (the input
     * triangle: all of it, before its vertices are lit; below it: PIECE_WIDE) */
    PLAN_CHEAPER_PER_PIXEL,
    /* the input triangle's two sides fail, the third passes: zipped (plan_zip) */
    PLAN_ZIP,
    /* an edge that fails its own test is split, whatever the triangle: its neighbour across it
     * decides the same (or, drawn per pixel, overlaps it: PIECE_WIDE) */
    PLAN_SPLIT,
    /* the whole meets the bound: one Gouraud piece */
    PLAN_GOURAUD,
    /* every edge passes, the whole does not (a highlight inside): its centroid */
    PLAN_CENTROID,
    /* nothing left to split (short edges, no room): per pixel */
    PLAN_PER_PIXEL,
};

/* One (sub-)triangle as the tests see it. */
struct plan_look {
    int v[3];                /* pool indices */
    const struct pv *pv3[3];
    struct pe e[3];          /* edge k: v[k] -> v[k + 1] */
    unsigned mask;           /* bit k: edge k fails its own test and is long enough to split */
    int room;                /* depth and pool allow children */
    int zip;                 /* the input triangle, room, two failing sides */
};

/* The input triangle's setup (no colours: the pieces carry theirs). 0, 1 when nothing is
 * visible, or a negative errno. */
static int
set_up_root(struct plan_run *r, struct tri_job *j)
{
    int err;
    int k;

    r->j = j;
    r->have_npl = 0;
    for (k = 0; k < 3; k++) {
        r->rsv[k] = (struct setup_vertex){j->v[k].x, j->v[k].y, j->v[k].z >> 8, 0, 0, 0};
    }
    err = setup_triangle(&r->root, r->rsv, j->cfg);
    if (err != 0) {
        return err < 0 ? err : 1;
    }
    return r->root.bx0 >= r->root.bx1 || r->root.by0 >= r->root.by1;
}

/* The whole input triangle per pixel over its own coverage (reported as SHADE_PHONG). */
static int
whole_per_pixel(struct plan_run *r)
{
    r->j->st->method = SHADE_PHONG;
    r->j->st->pieces = 1;
    return plan_per_pixel(r, &r->root);
}

/*
 * The edges of t and which fail their own test. A spread over 90 degrees (H11) has its wide
 * edges split without a test (plan_edge_pass) until the pieces' bound, skew included, holds;
 * what stays small and wide, or costs more in pieces than per pixel, goes per pixel
 * (plan_cheaper_per_pixel).
 */
static void
look_at(const struct plan_run *r, const struct plan_tri *t, struct plan_look *lk)
{
    int k;

    lk->mask = 0;
    for (k = 0; k < 3; k++) {
        lk->v[k] = t->v[k];
        lk->pv3[k] = &r->pool[t->v[k]];
    }
    for (k = 0; k < 3; k++) {
        plan_edge_info(lk->pv3[k], lk->pv3[(k + 1) % 3], &lk->e[k], r->rsqrt_n);
    }
    for (k = 0; k < 3; k++) {
        if (lk->e[k].longish && !plan_edge_pass(r->tab, &lk->e[k])) {
            lk->mask |= 1u << k;
        }
    }
    lk->room = t->depth < PLAN_DEPTH_MAX && r->npool + 3 <= PLAN_POOL;
    lk->zip = t->depth == 0 && lk->room && (lk->mask == 3 || lk->mask == 5 || lk->mask == 6);
}

/* The step for t (enum plan_step, first that applies); without room, no edge is split. */
static enum plan_step
decide(const struct plan_run *r, const struct plan_tri *t, struct plan_look *lk)
{
    const struct pe *e = lk->e;

    if (t->depth == 0 && !plan_tri_pass(r->tab, lk->pv3, e) &&
        plan_cheaper_per_pixel(r->tab, lk->pv3, e, r->root.d, lk->zip)) {
        return PLAN_CHEAPER_PER_PIXEL;
    }
    if (t->depth > 0 && lk->mask != 0 && !plan_tri_pass(r->tab, lk->pv3, e) &&
        plan_cheaper_per_pixel(r->tab, lk->pv3, e, plan_area2(lk->pv3), 0)) {
        return PLAN_CHEAPER_PER_PIXEL;
    }
    if (!lk->room) {
        lk->mask = 0;
    }
    if (lk->zip) {
        return PLAN_ZIP;
    }
    if (lk->mask != 0) {
        return PLAN_SPLIT;
    }
    if (plan_tri_pass(r->tab, lk->pv3, e)) {
        return PLAN_GOURAUD;
    }
    if (lk->room && e[0].longish && e[1].longish && e[2].longish) {
        return PLAN_CENTROID;
    }
    return PLAN_PER_PIXEL;
}

/* The input triangle as one Gouraud piece: its own setup, the input vertices' Q9.6 colours. */
static int
root_gouraud(struct plan_run *r)
{
    int16_t q6[3][3];
    int err;
    int k;

    for (k = 0; k < 3; k++) {
        memcpy(q6[k], r->pool[k].q6, sizeof(q6[k]));
    }
    err = setup_emit_tri_q6(r->j->dev, &r->root, (const int16_t(*)[3])q6);
    if (err == 0) {
        plan_count_piece(r->j);
    }
    return err;
}

/* The subdivision from the input triangle: pop, look, decide, carry out. */
static int
subdivide(struct plan_run *r)
{
    static struct plan_tri stk[PLAN_STACK];
    struct tri_job *j = r->j;
    int sp = plan_push(stk, 0, 0, 1, 2, 0);
    int err;
    int k;

    while (sp > 0) {
        struct plan_tri t = stk[--sp];
        struct plan_look lk;
        enum plan_step step;

        look_at(r, &t, &lk);
        step = decide(r, &t, &lk);
        if (t.depth == 0 && step != PLAN_CHEAPER_PER_PIXEL) {
            for (k = 0; k < 3; k++) {
                plan_pv_colour(j, &r->pool[k], r->pool[k].nu);
            }
        }
        err = 0;
        switch (step) {
        case PLAN_CHEAPER_PER_PIXEL:
            if (t.depth == 0) {
                return whole_per_pixel(r);
            }
            err = plan_piece(r, lk.v, PIECE_WIDE, lk.mask);
            plan_count_piece(j);
            break;
        case PLAN_ZIP:
            j->st->method = SHADE_ADAPTIVE;
            sp = plan_zip(r, stk, sp, lk.v, lk.mask, t.depth + 1);
            break;
        case PLAN_SPLIT:
            j->st->method = SHADE_ADAPTIVE;
            sp = plan_split_edges(r, stk, sp, lk.v, lk.mask, t.depth + 1);
            break;
        case PLAN_GOURAUD:
            err = t.depth == 0 ? root_gouraud(r) : plan_piece(r, lk.v, PIECE_GOURAUD, 0);
            break;
        case PLAN_CENTROID:
            j->st->method = SHADE_ADAPTIVE;
            sp = plan_centroid_split(r, stk, sp, lk.v, t.depth + 1);
            break;
        case PLAN_PER_PIXEL:
            if (t.depth == 0) {
                return whole_per_pixel(r);
            }
            err = plan_piece(r, lk.v, PIECE_PIXELS, 0);
            plan_count_piece(j);
            break;
        }
        if (err != 0) {
            return err;
        }
    }
    return 0;
}

/*
 * A small input triangle's verdict before any normalization, from its Q1.14 normals when all three
 * are unit within 2^-12 (plan_unit_q14): lower bounds for what plan_tri_pass tests, the chords'
 * squares less 2^-10 for psi^2 (|u - n| <= 2^-12 per normal), the enclosing-circle psi^2 from
 * those, and R >= the largest vertex N.H less 2^-12. If R^2 exceeds the table's threshold even
 * there, plan_tri_pass fails, and a triangle this small goes per pixel: without the unit normals,
 * lighting and edge data (~1.5-2 k instructions). Under 2 PLAN_PIECE_MIN px that is what
 * plan_cheaper_per_pixel would choose anyway (>= 2 pieces); up to PLAN_QUICK_AREA it is a policy,
 * tuned on make bench (README.md); it must stay below test_plan's watertight spheres' triangles, or
 * they would never be subdivided and the crack test would test nothing.
 */
#ifndef PLAN_QUICK_AREA
#define PLAN_QUICK_AREA 128 /* px */
#endif

static int
surely_per_pixel(const int32_t *tab, const struct setup_tri *root, const struct tri_job *j)
{
    const int32_t *h = j->env.lt->h;
    uint64_t c2[3];
    uint64_t a = 0;
    uint64_t quarter_sum = 0;
    int64_t rmax = 0;
    int32_t t;
    int k;

    if ((root->d >> 9) >= PLAN_QUICK_AREA) {
        return 0;
    }
    for (k = 0; k < 3; k++) {
        const int16_t *p = j->v[k].n;

        if (!plan_unit_q14(p[0], p[1], p[2])) {
            return 0; /* also keeps the chords' squares below in range (|d| <= 2^15 + 2^3) */
        }
    }
    for (k = 0; k < 3; k++) {
        const int16_t *p = j->v[k].n;
        const int16_t *q = j->v[(k + 1) % 3].n;
        uint32_t d2 = 0;
        int64_t nh;
        int c;

        for (c = 0; c < 3; c++) {
            int32_t d = p[c] - q[c];

            d2 += (uint32_t)(d * d); /* Q.28, < 3 2^30 */
        }
        c2[k] = d2 > (1u << 18) ? (uint64_t)(d2 - (1u << 18)) << 32 : 0; /* Q.60 */
        nh = ((int64_t)p[0] * h[0] + (int64_t)p[1] * h[1] + (int64_t)p[2] * h[2]) >> 14;
        rmax = nh > rmax ? nh : rmax;
    }
    for (k = 0; k < 3; k++) {
        a = c2[k] > a ? c2[k] : a;
        quarter_sum += c2[k] >> 2;
    }
    t = plan_threshold(tab, plan_enclosing_psi2(a, quarter_sum), 0);
    rmax -= (int64_t)1 << 18; /* N.H of the unit normal >= the Q1.14 one's less 2^-12 */
    if (t >= Q30_ONE) {
        return 0;
    }
    return t < 0 || (rmax > 0 && ((rmax * rmax) >> 30) > t);
}

int
plan_draw(struct tri_job *j)
{
    static struct plan_run run;
    static struct plan_table table;
    struct plan_run *r = &run;
    uint8_t px[PLAN_SMALL_BOX];
    const struct plan_table *tb;
    int n;
    int err;

    j->st->method = SHADE_GOURAUD;
    err = set_up_root(r, j);
    if (err != 0) {
        return err < 0 ? err : 0;
    }
    n = plan_small_cover(&r->root, px);
    if (n == 0) {
        return 0; /* no pixel centre: nothing to draw, no evaluation at all */
    }
    if (n > 0 && n <= PLAN_FEW_PIXELS) {
        j->st->method = SHADE_PHONG;
        j->st->pieces = 1;
        return plan_few_pixels(j, &r->root, r->rsv, px, n);
    }
    tb = plan_table_get(&table, j->env.m, j->env.delta);
    r->tab = tb->t;
    r->rsqrt_n = tb->rsqrt_n;
    if (surely_per_pixel(r->tab, &r->root, j)) {
        return whole_per_pixel(r);
    }
    tri_unit_normals(j);
    plan_split_begin(r);
    return subdivide(r);
}
