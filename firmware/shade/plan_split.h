/*
 * firmware/shade/plan_split.h - the adaptive method's subdivision (plan.c): the run's state (the
 * input triangle's setup, the vertex pool, the midpoint cache), the children of a split, the
 * zipper, the centroid, and the pieces drawn (a TRI of Q9.6 vertex colours, or per pixel).
 *
 * Subdivision (crack-free): an edge is split iff its own test fails (a function of its two
 * endpoints only, symmetric, so both triangles of a shared edge decide alike) and it is at least
 * PLAN_SPLIT_MIN long; the new vertex is the midpoint of the Q12.4 positions (floor), its normal
 * the midpoint of the endpoints' unnormalized lerp normals (the reference's normal at that
 * point, renormalized: not a slerp), its z the lerp corrected to the rounded position by the
 * triangle's depth plane. 1, 2 or 3 split edges give 2, 3 or 4 children; a triangle whose edges
 * all pass but which fails as a whole (a highlight inside) gets its centroid (interior edges
 * only). An input triangle with two failing sides and one passing (the normals change along one
 * direction: long thin triangles, cylinders) is zipped instead: both failing sides get their
 * split points by the same edge rule (so its neighbours' match), and triangles between the two
 * chains run parallel to the passing side (zipper; halving would keep the triangle's shape in
 * every piece, thousands on the bench's `large`; only the input triangle is zipped, README.md
 * says why). Depth <= PLAN_DEPTH_MAX, explicit stack, static vertex pool; what cannot be split
 * further goes per pixel over its own coverage (span_duff_tri: exact per-pixel Phong, Duff's
 * reformulation; reported as SHADE_PHONG), normals from the triangle's planes.
 */
#ifndef FIRMWARE_SHADE_PLAN_SPLIT_H
#define FIRMWARE_SHADE_PLAN_SPLIT_H

#include <stdint.h>

#include "firmware/shade/plan_pass.h"
#include "firmware/shade/span.h"

/* Every split at least halves the area (>= 1/512 px^2 in Q12.4), so depth stays below 32 from
 * 2048 px; the limit is a backstop. Pool: vertices of one input triangle. */
#define PLAN_DEPTH_MAX 32
#define PLAN_ZIP_MAX   1024 /* split points on one side of a zipped triangle */
#define PLAN_STACK     (3 * PLAN_DEPTH_MAX + 2 + 2 * PLAN_ZIP_MAX) /* a zipped one's triangles */
#define PLAN_POOL      4096
#define PLAN_HASH      8192 /* midpoint cache, power of two, > PLAN_POOL */

/* One input triangle's subdivision. */
struct plan_run {
    struct tri_job *j;
    const int32_t *tab;
    uint32_t rsqrt_n;
    struct setup_tri root;       /* the input triangle's setup (coverage, z plane) */
    struct setup_vertex rsv[3];
    struct setup_plane npl[3];   /* its normal planes (Q1.14 -> Q2.30), once needed */
    struct duff_plane dpl;       /* and span_duff's per-plane part (their dx) */
    int have_npl;
    struct setup_cfg cfg;        /* pieces: no culling (their facing is the root's) */
    int redge[3];                /* input edge i -> the root setup's edge index */
    int clip_root;               /* per-pixel runs clipped to the input triangle (PIECE_WIDE) */
    int npool;
    struct pv pool[PLAN_POOL];   /* 0..2: the input vertices, then the split points */
};

/* A (sub-)triangle on the stack: pool indices, subdivision depth. */
struct plan_tri {
    uint16_t v[3];
    uint8_t depth;
};

static inline int
plan_push(struct plan_tri *stk, int sp, int a, int b, int c, int depth)
{
    stk[sp].v[0] = (uint16_t)a;
    stk[sp].v[1] = (uint16_t)b;
    stk[sp].v[2] = (uint16_t)c;
    stk[sp].depth = (uint8_t)depth;
    return sp + 1;
}

/* st->pieces is 8 bits: saturate (a subdivided triangle may have thousands). */
static inline void
plan_count_piece(struct tri_job *j)
{
    j->st->pieces += j->st->pieces < UINT8_MAX;
}

/* Start the subdivision of r->root (set up, j->nu set): the input vertices in the pool with
 * their decision data (not yet their colours), the root's edge order, an empty midpoint cache. */
void plan_split_begin(struct plan_run *r);

/* Per pixel (span_duff) over the coverage of t (setup's span iterator: the rasterizer's rule;
 * for small boxes too, since it has no 64-bit division left, measured cheaper than scanning
 * the box), z-tested with the root's plane. */
int plan_per_pixel(struct plan_run *r, const struct setup_tri *t);

/* One piece v (pool indices): a TRI with the vertices' Q9.6 colours (PIECE_GOURAUD), or per
 * pixel (PIECE_PIXELS; PIECE_WIDE: the sides in split_mask widened, see plan_split.c). */
enum piece_kind { PIECE_PIXELS, PIECE_GOURAUD, PIECE_WIDE };
int plan_piece(struct plan_run *r, const int v[3], enum piece_kind kind, unsigned split_mask);

/* Split the edges of v in mask (bit k: edge v[k] -> v[k+1]) at their midpoints and push the
 * 2-4 children at depth d. Returns the new stack depth. */
int plan_split_edges(struct plan_run *r, struct plan_tri *stk, int sp, const int v[3],
                     unsigned mask, int d);

/* Two sides of the input triangle v fail (mask: two bits), the third passes: zip it between the
 * failing sides' split points (plan_split.c), the triangles pushed at depth d. */
int plan_zip(struct plan_run *r, struct plan_tri *stk, int sp, const int v[3], unsigned mask,
             int d);

/* Every edge of v passes, the whole does not (a highlight inside): its centroid, three children
 * at depth d. */
int plan_centroid_split(struct plan_run *r, struct plan_tri *stk, int sp, const int v[3], int d);

#endif /* FIRMWARE_SHADE_PLAN_SPLIT_H */
