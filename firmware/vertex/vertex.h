/*
 * firmware/vertex/vertex.h - the device's vertex stage: an indexed mesh, a model-view matrix and
 * a perspective projection in, screen-space triangles (struct msg_tri, the records frame_draw()
 * renders) out through a callback. Integer only, bit-identical on rv32 and the host.
 *
 * Stages, one a file: prepare.c (per draw: mesh check, normal matrix, projection constants,
 * range checks), transform.h (positions and normals to view space; transform.c its wide path),
 * project.h (perspective divide, viewport, depth, guard-band outcode; project.c its wide path),
 * clip.c (near, far and guard planes in homogeneous space, then the fan), cache.c (each vertex
 * once a frame), draw.c (the driver; back faces dropped on the projected Q12.4 vertices with
 * vx_front, stage.h) and clz.h (a byte-table count of leading zeros).
 *
 * Conventions (those of host-tools/tristream/view.c, so that retained frames match immediate
 * ones): view space is the screen-aligned frame, x right, y DOWN, z forward (away from the
 * viewer), the eye at the origin; the projection is X = focal x, Y = focal y, W = z, a pixel is
 * (w/2 + X/W, h/2 + Y/W); depth = far/(far-near) (1 - near/W), linear across the screen in 1/W,
 * 0 at the near plane, 1 at the far plane; normals are in view space (the viewer's direction
 * is (0, 0, -1)). A face is front-facing when it is counter-clockwise as seen on the screen:
 * D = (x1-x0)(y2-y0) - (x2-x0)(y1-y0) < 0 on the Q12.4 vertices, the rule of firmware/setup
 * (setup.h); D >= 0 is dropped here, before triangle setup.
 *
 * Formats and ranges:
 *   positions    int32 model units, |p| <= VX_POS_MAX on each axis
 *   normals      int16 Q1.14 unit vectors (the wire's format)
 *   model-view   m[3][3] Q2.30 (each entry in [-2, 2)), t[3] int32 view units:
 *                    view_i = t_i + sum_j m_ij p_j / 2^30
 *                z rounded to nearest, x and y within 2 units (transform.h).
 *                The view unit is free (the projection is invariant under a common scale of
 *                view space, near and far): the host picks it so that every view coordinate of
 *                the mesh's bounding box is below VX_VIEW_MAX (checked by vx_view_prepare), and
 *                large: depth resolves W to the unit, so its error grows as the unit coarsens
 *                (a mesh of 2^26 units across at 3 radii: about 2^-27; README.md).
 *   projection   focal UQ16.16 px (1 <= focal < 2^15 px), near and far int32 view units,
 *                VX_NEAR_MIN <= near < far <= VX_VIEW_MAX; viewport w x h px, 1..VX_VIEWPORT_MAX
 *   output       x, y Q12.4 px (rounded to nearest), z Q0.32 (rounded, in [0, 2^32 - 1]),
 *                normals Q1.14 (rounded, each in [-16384, 16384])
 *   guard band   VX_GUARD_PX px beyond each viewport edge, the host tool's VIEW_GUARD; with
 *                the viewport limit every emitted vertex is inside the rasterizer's bbox limits
 *                [-2048, 2048] px (hal/rast_cmd.h, "Guard band"; when that header names its
 *                limits, VX_GUARD_PX and VX_VIEWPORT_MAX should be checked against them).
 *
 * Measured error (tests/vertex/test_vertex.c, against a double-precision transform of the same
 * integer mesh under the same matrices: WusonOBJ, Wuson.off, torus:96, sphere:512 and the hard
 * cases): positions within 0.0321 px (1/32 of rounding to Q12.4, plus arithmetic), normals
 * within 0.87 ulp of Q1.14, depth within its bound A near / (2 W^2) + 9 A + 1 units of Q0.32
 * (A = far / (far - near); W's rounding plus the arithmetic): 33 units (2^-27) at most on the
 * meshes quantized to 2^26 units. Cost on rv32 (tests/vertex/test_target.c, QEMU -icount):
 * 249 instructions a vertex, 32 a culled back face. README.md has the figures and the method.
 */
#ifndef FIRMWARE_VERTEX_VERTEX_H
#define FIRMWARE_VERTEX_VERTEX_H

#include <stddef.h>
#include <stdint.h>

#include "firmware/link/msg.h"

#define VX_POS_MAX      ((1 << 29) - 1)
#define VX_VIEW_MAX     ((1 << 30) - 1)
#define VX_NEAR_MIN     16
#define VX_GUARD_PX     256
#define VX_VIEWPORT_MAX 1536 /* + VX_GUARD_PX stays inside the rasterizer's 2048 px */
#define VX_FOCAL_MAX    ((uint32_t)1 << 31) /* UQ16.16: 2^15 px, exclusive */

/* An indexed triangle mesh. vx_mesh_check() must accept it before vx_draw() uses it. */
struct vx_mesh {
    uint32_t nvert, ntri;
    const int32_t (*pos)[3];   /* model units */
    const int16_t (*nrm)[3];   /* Q1.14 unit normals */
    const void *idx;           /* 3 * ntri indices, counter-clockwise seen from the front */
    uint8_t idx_bits;          /* 16 or 32 */
    const uint16_t *material;  /* per triangle, or NULL: material 0 for all */
    /* Filled by vx_mesh_check(): max |pos| per axis, and the verdict. */
    int32_t bound[3];
    uint8_t checked;
};

/*
 * Checks every index (< nvert), every position (|p| <= VX_POS_MAX) and the index width, and
 * records the bounding box. Returns 0, or -EINVAL (bad width, no vertices or no pointers),
 * -ERANGE (*bad = the first triangle with an index out of range, or 0x80000000 | the first
 * vertex out of range). The mesh is then unchanged and not usable.
 */
int vx_mesh_check(struct vx_mesh *m, uint32_t *bad);

struct vx_modelview {
    int32_t m[3][3]; /* Q2.30 */
    int32_t t[3];    /* view units */
};

struct vx_projection {
    uint32_t focal;     /* UQ16.16 px: half the viewport height / tan(half the vertical fov) */
    int32_t near, far;  /* view units */
    uint16_t width, height; /* viewport, px */
};

/* Everything a draw needs, derived once from the matrices (vx_view_prepare). */
struct vx_view {
    int32_t m[3][3], t[3];  /* model-view as given */
    int32_t nm[3][3];       /* normal matrix Q2.30: the cofactors of m times the sign of its
                               determinant (the inverse transpose up to a positive factor, which
                               the renormalization removes), largest entry in [2^29, 2^30) */
    int32_t near, far;
    uint32_t focal;         /* UQ16.16 px, as given (the exact clip planes) */
    uint32_t focal_n;       /* focal << focal_sh, in [2^31, 2^32) (the projection) */
    int32_t focal_sh;
    uint32_t depth_n;       /* far / (far - near) = depth_n 2^-depth_sh, in [2^31, 2^32) */
    int32_t depth_sh;       /* in [1, 31] */
    uint32_t depth_half;    /* 2^(depth_sh - 1): the rounding of the depth product */
    int32_t cx, cy;         /* viewport centre, Q12.4 */
    int32_t gx0, gy0, gx1, gy1; /* guard band, Q12.4 (inclusive) */
    uint32_t gw, gh;        /* gx1 - gx0, gy1 - gy0 */
    int32_t tb[2];          /* t[0] + 1, t[1] + 1: x and y's rounding (transform.h) */
};

/*
 * Validates and prepares a draw of mesh m with mv and pr. Returns 0, or -EINVAL: m was not
 * accepted by vx_mesh_check; -EDOM: the
 * linear part of mv is singular (its determinant is 0) or maps the mesh's bounding box beyond
 * VX_VIEW_MAX; -ERANGE: focal, near, far or the viewport outside the ranges above.
 */
int vx_view_prepare(struct vx_view *v, const struct vx_mesh *m, const struct vx_modelview *mv,
                    const struct vx_projection *pr);

/* A transformed vertex, as the cache keeps it (32 bytes). */
struct vx_vert {
    uint32_t key;     /* which vertex and frame this slot holds (vx_cache_key) */
    int16_t x, y;     /* Q12.4, valid when out has neither NEAR nor FAR */
    uint32_t z;       /* Q0.32, likewise */
    int16_t n[3];     /* Q1.14 view-space unit normal */
    uint8_t out;      /* VX_OUT_* bits: outside those planes */
    uint8_t pad;
    int32_t v[3];     /* view coordinates (for clipping) */
};

#define VX_OUT_NEAR   0x01u
#define VX_OUT_FAR    0x02u
#define VX_OUT_LEFT   0x04u
#define VX_OUT_RIGHT  0x08u
#define VX_OUT_TOP    0x10u
#define VX_OUT_BOTTOM 0x20u
#define VX_PLANES     6

/*
 * The vertex cache: slots[nslots], nslots a power of two >= 2. Vertex i lives in slot
 * i & (nslots - 1).
 *   - nslots >= nvert: the per-frame array. vx_draw transforms every vertex once, in order,
 *     then reads the triangles' vertices by index: no lookup, no eviction.
 *   - nslots < nvert: a direct-mapped cache, filled on demand; a slot's key holds the high
 *     bits of its vertex index and the frame number modulo nslots, so a new frame invalidates
 *     every slot by one increment (all keys are cleared when that number wraps). A vertex whose
 *     slot was taken in between is transformed again (README.md measures both).
 */
struct vx_cache {
    struct vx_vert *slots;
    uint32_t mask;
    uint32_t frame;
};

/* Returns 0, or -EINVAL when nslots is not a power of two >= 2. Clears the slots. */
int vx_cache_init(struct vx_cache *c, struct vx_vert *slots, uint32_t nslots);

/* The slot key of vertex i in the cache's current frame. */
static inline uint32_t
vx_cache_key(const struct vx_cache *c, uint32_t i)
{
    return (i & ~c->mask) | (c->frame & c->mask);
}

/* Vertex i as transformed by the last vx_draw with c, or NULL when c does not hold it. */
static inline const struct vx_vert *
vx_cache_lookup(const struct vx_cache *c, uint32_t i)
{
    const struct vx_vert *e = &c->slots[i & c->mask];

    return e->key == vx_cache_key(c, i) ? e : NULL;
}

/* Counts of one vx_draw (tris = outside + clipped + the unclipped culled and emitted). */
struct vx_stats {
    uint32_t tris;        /* triangles read */
    uint32_t culled;      /* back-facing or zero area on the screen (fan pieces included) */
    uint32_t outside;     /* every vertex outside one plane (nothing to draw) */
    uint32_t clipped;     /* crossed a plane and were clipped */
    uint32_t emitted;     /* msg_tri records passed to the callback */
    uint32_t transformed; /* vertex transforms (misses of the cache) */
};

/* Receives each screen-space triangle; a non-zero return stops the draw and is returned. */
typedef int (*vx_emit_fn)(void *ctx, const struct msg_tri *t);

/*
 * Draws mesh m (checked by vx_mesh_check) under the prepared view v: a new frame of cache c
 * (every cached vertex of an earlier draw is stale; with the per-frame array every vertex is
 * transformed first), then every triangle in index order: its vertices from the cache,
 * trivially rejected, culled, clipped (a triangle cut by the planes becomes a fan of 1 to 7
 * triangles, attributes interpolated in homogeneous space) and emitted as MSG_TRI_FMT_LIT
 * records. Returns 0, -EINVAL (mesh not checked) or the callback's first non-zero value, which
 * stops the draw. st (may be NULL) gets the counts of the triangles read.
 */
int vx_draw(const struct vx_mesh *m, const struct vx_view *v, struct vx_cache *c,
            vx_emit_fn emit, void *ctx, struct vx_stats *st);

#endif /* FIRMWARE_VERTEX_VERTEX_H */
