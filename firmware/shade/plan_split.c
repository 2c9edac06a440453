/*
 * firmware/shade/plan_split.c - the adaptive method's subdivision (plan_split.h): split points
 * placed at their rounded positions and lit, shared through the midpoint cache; the children of
 * a split; a zipped triangle's chains; the pieces with their edges on the input triangle's.
 */
#include "firmware/shade/plan_split.h"

#include <string.h>

#include "firmware/fixed/fxmath.h"
#include "hal/rast_cmd.h"

/* The midpoint cache: edge (pool index pair) -> its split point, valid in generation mid_gen. */
static struct {
    uint32_t key;
    uint16_t mid;
    uint16_t gen;
} mids[PLAN_HASH];
static uint16_t mid_gen;

void
plan_split_begin(struct plan_run *r)
{
    struct tri_job *j = r->j;
    int k;

    for (k = 0; k < 3; k++) {
        /* root setup edge k runs from rsv[a] to rsv[b]: input edge min(a, b) unless {0, 2} */
        int a = (int)(r->root.v[k] - r->rsv);
        int b = (int)(r->root.v[(k + 1) % 3] - r->rsv);

        r->redge[(a + 1) % 3 == b ? a : b] = k;
    }
    r->cfg = *j->cfg;
    r->cfg.cull = SETUP_CULL_NONE;
    for (k = 0; k < 3; k++) {
        struct pv *p = &r->pool[k];
        int c;

        p->x = j->v[k].x * (1 << 12);
        p->y = j->v[k].y * (1 << 12);
        p->z = j->v[k].z;
        p->zq = p->z;
        p->on = (uint8_t)(1u << k | 1u << (k + 2) % 3);
        for (c = 0; c < 3; c++) {
            p->ns[c] = (int32_t)j->v[k].n[c] * (1 << PLAN_NS_SHIFT);
            p->nu[c] = j->nu[k][c];
        }
        plan_pv_light(j, p, 1, NULL);
    }
    r->npool = 3;
    if (++mid_gen == 0) {
        memset(mids, 0, sizeof(mids));
        mid_gen = 1;
    }
}

/* Q12.16 -> Q12.4, rounded to nearest (ties up): the device's position of a split point */
static int32_t
to_q4(int32_t x16)
{
    return (x16 + (1 << 11)) >> 12;
}

/* The root's normal planes (Q1.14 x 2^16 per px), set up once needed. */
static void
need_planes(struct plan_run *r)
{
    int c;

    if (!r->have_npl) {
        int32_t a[3][3];

        for (c = 0; c < 3; c++) {
            a[0][c] = r->j->v[0].n[c];
            a[1][c] = r->j->v[1].n[c];
            a[2][c] = r->j->v[2].n[c];
        }
        setup_planes3_orig(&r->root, a[0], a[1], a[2], r->npl);
        {
            const int32_t dx[3] = {r->npl[0].dx, r->npl[1].dx, r->npl[2].dx};

            span_duff_prepare(&r->dpl, &r->j->env, dx);
        }
        r->have_npl = 1;
    }
}

/*
 * A split point p at its exact Q12.16 position with the lerp z and ns there: the rounded
 * position's offset (Q.16 px) moves z along the depth plane (Q24.7 per px = Q0.32 / 2) to the
 * device's depth zq and gives the normal correction dns (planes Q1.30 per px, ns Q1.28); then
 * light it. z and ns stay those of the exact position, so a split point of split points is
 * still the lerp at its own exact position: averaging rounded depths instead put the crease of
 * two meeting faces off by ~1/32 px of depth a level, enough to win the z test there.
 */
static void
place(struct plan_run *r, struct pv *p, uint64_t zlerp)
{
    int64_t ox = (int64_t)to_q4(p->x) * 4096 - p->x; /* not << 12: x < 0 is valid */
    int64_t oy = (int64_t)to_q4(p->y) * 4096 - p->y;
    int64_t z = (int64_t)zlerp + ((r->root.z.dx * ox + r->root.z.dy * oy) >> 15);
    int32_t dns[3];
    int c;

    p->z = (uint32_t)zlerp;
    p->zq = (uint32_t)(z < 0 ? 0 : (z > (int64_t)UINT32_MAX ? (int64_t)UINT32_MAX : z));
    need_planes(r);
    for (c = 0; c < 3; c++) {
        dns[c] = (int32_t)((r->npl[c].dx * ox + r->npl[c].dy * oy) >> 18);
    }
    plan_pv_light(r->j, p, 0, dns);
}

/* The midpoint of edge (a, b), shared through the cache so both sides evaluate it once. */
static int
midpoint(struct plan_run *r, int a, int b)
{
    uint32_t key = a < b ? (uint32_t)a << 16 | (uint32_t)b : (uint32_t)b << 16 | (uint32_t)a;
    uint32_t h = (key * 2654435761u) >> (32 - 13);
    const struct pv *p = &r->pool[a];
    const struct pv *q = &r->pool[b];
    struct pv *m;
    int32_t sx = p->x + q->x;
    int32_t sy = p->y + q->y;
    int c;

    while (mids[h].gen == mid_gen) {
        if (mids[h].key == key) {
            return mids[h].mid;
        }
        h = (h + 1) & (PLAN_HASH - 1);
    }
    m = &r->pool[r->npool];
    m->x = sx >> 1; /* exact: Q12.16 holds 12 halvings of Q12.4 */
    m->y = sy >> 1;
    m->on = p->on & q->on;
    for (c = 0; c < 3; c++) {
        m->ns[c] = (int32_t)(((int64_t)p->ns[c] + q->ns[c]) >> 1);
    }
    place(r, m, ((uint64_t)p->z + q->z) >> 1);
    mids[h].key = key;
    mids[h].mid = (uint16_t)r->npool;
    mids[h].gen = mid_gen;
    return r->npool++;
}

static int
centroid(struct plan_run *r, const int v[3])
{
    const struct pv *a = &r->pool[v[0]];
    const struct pv *b = &r->pool[v[1]];
    const struct pv *d = &r->pool[v[2]];
    struct pv *m = &r->pool[r->npool];
    int32_t sx = a->x + b->x + d->x;
    int32_t sy = a->y + b->y + d->y;
    int c;

    m->x = sx / 3; /* interior: any deterministic rounding */
    m->y = sy / 3;
    m->on = 0;
    for (c = 0; c < 3; c++) {
        m->ns[c] = (int32_t)(((int64_t)a->ns[c] + b->ns[c] + d->ns[c]) / 3);
    }
    place(r, m, ((uint64_t)a->z + b->z + d->z) / 3);
    return r->npool++;
}

static void
to_sv(const struct pv *p, struct setup_vertex *sv)
{
    sv->x = to_q4(p->x);
    sv->y = to_q4(p->y);
    sv->z = p->zq >> 8;
    sv->r = sv->g = sv->b = 0;
}

int
plan_per_pixel(struct plan_run *r, const struct setup_tri *t)
{
    struct duff_target o = {r->j->dev, &r->root, r->clip_root ? &r->root : NULL, r->j->st};

    need_planes(r);
    r->j->t = &r->root;
    return span_duff_tri(&r->dpl, r->npl, t, &o);
}

/*
 * Split points are rounded to 1/16 px, so a piece's side on an input edge may leave that edge
 * by <= 1/32 px. Outline pixels must not move (the reference covers exactly the input
 * triangles), so such a side takes the input edge's own function (top-left bit included), on a
 * bbox grown by a pixel within the root's: inside the input triangle the pieces still tile
 * exactly (their interior edges are shared), and its outline is the unsplit one.
 */
static void
on_root_edges(const struct plan_run *r, struct setup_tri *t, const struct setup_vertex sv[3],
              const int v[3])
{
    const struct setup_tri *rt = &r->root;
    int16_t bx0 = t->bx0 - 1 > rt->bx0 ? t->bx0 - 1 : rt->bx0;
    int16_t by0 = t->by0 - 1 > rt->by0 ? t->by0 - 1 : rt->by0;
    int k;

    for (k = 0; k < 3; k++) {
        unsigned on = r->pool[v[t->v[k] - sv]].on & r->pool[v[t->v[(k + 1) % 3] - sv]].on;

        t->c[k] += (int64_t)t->a[k] * (bx0 - t->bx0) + (int64_t)t->b[k] * (by0 - t->by0);
        if (on != 0) {
            int kr = r->redge[on & 1 ? 0 : (on & 2 ? 1 : 2)];

            t->a[k] = rt->a[kr];
            t->b[k] = rt->b[kr];
            t->bias[k] = rt->bias[kr];
            t->c[k] = rt->c[kr] + (int64_t)rt->a[kr] * (bx0 - rt->bx0) +
                      (int64_t)rt->b[kr] * (by0 - rt->by0);
            t->tl = (t->tl & ~RAST_DRAW_TL(k)) | (rt->tl & RAST_DRAW_TL(kr) ? RAST_DRAW_TL(k) : 0);
        }
    }
    t->bx0 = bx0;
    t->by0 = by0;
    t->bx1 = t->bx1 + 1 < rt->bx1 ? t->bx1 + 1 : rt->bx1;
    t->by1 = t->by1 + 1 < rt->by1 ? t->by1 + 1 : rt->by1;
}

/*
 * A sub-triangle drawn per pixel instead of split (PIECE_WIDE) leaves whole the edges that fail
 * their test, while the neighbour across each of them splits it: the neighbour's split points,
 * rounded to 1/16 px, lie within 1/32 px per axis (sqrt 2 / 32 px) of the exact edge, and so do
 * the edge's own rounded ends: the neighbour's polyline stays within sqrt 2 / 16 = 0.088 px of
 * this side's line, and pixel centres between the two would belong to neither. Those sides
 * (never an input edge: a piece's side on one takes the input edge's own function) are widened
 * by (|a| + |b|) 3 / 32 >= 0.094 |grad E|, i.e. >= 0.094 px: such centres are drawn twice (both
 * within the bound, at the input triangle's depths), none is left out; the widened piece is
 * clipped to the input triangle (clip_root), so the outline stays the unsplit one.
 */
static void
widen_split_sides(struct setup_tri *t, const struct setup_vertex sv[3], unsigned split_mask)
{
    int k;

    for (k = 0; k < 3; k++) {
        int i = (int)(t->v[k] - sv);
        int n = (int)(t->v[(k + 1) % 3] - sv);
        int edge = (i + 1) % 3 == n ? i : n; /* v[edge] -> v[edge + 1] in v's order */
        int32_t a = t->a[k] < 0 ? -t->a[k] : t->a[k];
        int32_t b = t->b[k] < 0 ? -t->b[k] : t->b[k];

        if (split_mask & (1u << edge)) {
            t->c[k] += ((int64_t)a + b) * 3 / 32 + 1;
        }
    }
}

int
plan_piece(struct plan_run *r, const int v[3], enum piece_kind kind, unsigned split_mask)
{
    struct setup_vertex sv[3];
    struct setup_tri t;
    int16_t q6[3][3];
    int err;
    int k;

    for (k = 0; k < 3; k++) {
        to_sv(&r->pool[v[k]], &sv[k]);
        memcpy(q6[k], r->pool[v[k]].q6, sizeof(q6[k]));
    }
    /* a TRI piece needs no kept depth plane (the TRI writer computes it at the moved bbox) */
    err = kind == PIECE_GOURAUD ? setup_triangle_tri(&t, sv, &r->cfg)
                                : setup_triangle(&t, sv, &r->cfg);
    if (err != 0 || t.bx0 >= t.bx1 || t.by0 >= t.by1) {
        return err < 0 ? err : 0;
    }
    if (t.swapped == r->root.swapped) {
        on_root_edges(r, &t, sv, v); /* also grows the bbox by the pixel widening may need */
        if (kind == PIECE_WIDE) {
            widen_split_sides(&t, sv, split_mask);
        }
    }
    if (kind != PIECE_GOURAUD) {
        r->clip_root = kind == PIECE_WIDE;
        err = plan_per_pixel(r, &t);
        r->clip_root = 0;
        return err;
    }
    err = setup_emit_tri_q6(r->j->dev, &t, (const int16_t(*)[3])q6);
    if (err == 0) {
        plan_count_piece(r->j);
    }
    return err;
}

static int
len_q4(const struct pv *p, const struct pv *q)
{
    int32_t dx = p->x - q->x;
    int32_t dy = p->y - q->y;

    dx = dx < 0 ? -dx : dx;
    dy = dy < 0 ? -dy : dy;
    return dx > dy ? dx : dy;
}

/* Children of v by the split mask (bit k: edge v[k] -> v[k+1] split at m[k]). */
static int
split(const struct pv *pool, struct plan_tri *stk, int sp, const int v[3], const int m[3],
      unsigned mask, int d)
{
    int k;

    if (mask == 7) {
        sp = plan_push(stk, sp, v[0], m[0], m[2], d);
        sp = plan_push(stk, sp, m[0], v[1], m[1], d);
        sp = plan_push(stk, sp, m[2], m[1], v[2], d);
        return plan_push(stk, sp, m[0], m[1], m[2], d);
    }
    for (k = 0; k < 3; k++) {
        int a = v[k];
        int b = v[(k + 1) % 3];
        int c = v[(k + 2) % 3];

        if (mask == 1u << k) {
            sp = plan_push(stk, sp, a, m[k], c, d);
            return plan_push(stk, sp, m[k], b, c, d);
        }
        if (mask == ((1u << k) | (1u << (k + 1) % 3))) {
            int mk = m[k];
            int ml = m[(k + 1) % 3];

            sp = plan_push(stk, sp, mk, b, ml, d);
            /* the quad a, mk, ml, c along its shorter diagonal (an interior edge: free) */
            if (len_q4(&pool[a], &pool[ml]) <= len_q4(&pool[mk], &pool[c])) {
                sp = plan_push(stk, sp, a, mk, ml, d);
                return plan_push(stk, sp, a, ml, c, d);
            }
            sp = plan_push(stk, sp, a, mk, c, d);
            return plan_push(stk, sp, mk, ml, c, d);
        }
    }
    return sp;
}

/*
 * The split points of side (a, b) by the edges' own rule (split at the midpoint while the part
 * fails its test and is long enough: what subdivision gives that side, so the triangle across
 * it gets the same points), in order from a (a excluded, b included) at ch[], with their
 * parameters along the side (2^-31 units) at t[]. Returns how many.
 */
#define PLAN_T_ONE (1u << 31)
static int
side_points(struct plan_run *r, int a, int b, int depth, uint16_t *ch, uint32_t *t)
{
    struct {
        uint16_t p, q;
        uint8_t depth;
        uint32_t tp, tq;
    } st[PLAN_DEPTH_MAX + 2];
    int sp = 1;
    int n = 0;

    st[0].p = (uint16_t)a;
    st[0].q = (uint16_t)b;
    st[0].depth = (uint8_t)depth;
    st[0].tp = 0;
    st[0].tq = PLAN_T_ONE;
    while (sp > 0) {
        __typeof__(st[0]) s = st[--sp];
        struct pe e;

        plan_edge_info(&r->pool[s.p], &r->pool[s.q], &e, r->rsqrt_n);
        if (e.longish && !plan_edge_pass(r->tab, &e) && s.depth < PLAN_DEPTH_MAX &&
            r->npool + 3 <= PLAN_POOL && n + sp + 2 < PLAN_ZIP_MAX) {
            int m = midpoint(r, s.p, s.q);
            uint32_t tm = s.tp + ((s.tq - s.tp) >> 1);

            /* the far half below the near one: in order from a */
            st[sp].p = (uint16_t)m;
            st[sp].q = s.q;
            st[sp].depth = (uint8_t)(s.depth + 1);
            st[sp].tp = tm;
            st[sp].tq = s.tq;
            sp++;
            st[sp].p = s.p;
            st[sp].q = (uint16_t)m;
            st[sp].depth = (uint8_t)(s.depth + 1);
            st[sp].tp = s.tp;
            st[sp].tq = tm;
            sp++;
        } else {
            ch[n] = s.q;
            t[n] = s.tq;
            n++;
        }
    }
    return n;
}

/*
 * A triangle (b, v1, v2) whose two sides from b fail and whose third side passes: the normals
 * change along one direction (a band of a cylinder, a long thin triangle). Midpoint subdivision
 * would halve it in both directions at every level, into pieces as thin as the triangle is long
 * and thin; instead both failing sides get their own split points (side_points: the same as
 * subdivision would give them) and the triangle is zipped between the two chains, each new
 * triangle joining the points nearest in parameter, so its cross sides run parallel to the
 * passing side (e.g. the bench's `large`: vertical strips). The triangles are pushed at depth
 * d; every one goes through the usual tests (an interior side that fails is split, the same
 * way from both triangles that share it). (b, v1, v2) has the orientation of the triangle.
 * Returns the new stack depth (only the input triangle is zipped, on an empty stack: the
 * < 2 PLAN_ZIP_MAX triangles and the depth-first subdivision of each fit PLAN_STACK).
 */
static int
zipper(struct plan_run *r, struct plan_tri *stk, int sp, int b, int v1, int v2, int d)
{
    static uint16_t c1[PLAN_ZIP_MAX], c2[PLAN_ZIP_MAX];
    static uint32_t t1[PLAN_ZIP_MAX], t2[PLAN_ZIP_MAX];
    int n1 = side_points(r, b, v1, d - 1, c1, t1);
    int n2 = side_points(r, b, v2, d - 1, c2, t2);
    int i = 0;
    int k = 0;

    sp = plan_push(stk, sp, b, c1[0], c2[0], d);
    while (i < n1 - 1 || k < n2 - 1) {
        if (k == n2 - 1 || (i < n1 - 1 && t1[i + 1] <= t2[k + 1])) {
            sp = plan_push(stk, sp, c1[i], c1[i + 1], c2[k], d);
            i++;
        } else {
            sp = plan_push(stk, sp, c1[i], c2[k + 1], c2[k], d);
            k++;
        }
    }
    return sp;
}

int
plan_split_edges(struct plan_run *r, struct plan_tri *stk, int sp, const int v[3],
                 unsigned mask, int d)
{
    int m[3] = {0, 0, 0};
    int k;

    for (k = 0; k < 3; k++) {
        if (mask & (1u << k)) {
            m[k] = midpoint(r, v[k], v[(k + 1) % 3]);
        }
    }
    return split(r->pool, stk, sp, v, m, mask, d);
}

int
plan_zip(struct plan_run *r, struct plan_tri *stk, int sp, const int v[3], unsigned mask, int d)
{
    int kb = mask == 3 ? 1 : (mask == 6 ? 2 : 0); /* b: the failing sides' shared vertex */

    return zipper(r, stk, sp, v[kb], v[(kb + 1) % 3], v[(kb + 2) % 3], d);
}

int
plan_centroid_split(struct plan_run *r, struct plan_tri *stk, int sp, const int v[3], int d)
{
    int g = centroid(r, v);

    sp = plan_push(stk, sp, v[0], v[1], g, d);
    sp = plan_push(stk, sp, v[1], v[2], g, d);
    return plan_push(stk, sp, v[2], v[0], g, d);
}
