/*
 * firmware/shade/span.h - the per-span kernels: one row of covered pixels in, 8-bit RGB out.
 *
 * The CPU span loop (spans.c) walks the rasterizer's exact coverage (firmware/setup) and calls
 * one of these per span; tests and the bench call them directly. Inputs are the screen-space
 * linearly interpolated normal (not unit) at the first pixel centre and its per-pixel
 * increment, both Q2.30 (setup's plane of Q1.14 normals scaled by 2^16), so the normal at pixel
 * j is n0 + j * dn (wrapping adds). Output: rgb[3 * w] bytes R, G, B per pixel, as the PIXELS
 * writer takes them. w >= 1; w <= SHADE_SPAN_MAX.
 *
 * Each kernel's accuracy against the double reference (per-pixel renormalized Blinn-Phong, same
 * normals; random spans <= 300 px, spread <= 0.5 rad, highlights present, table BRDF) and its
 * retired instructions per pixel on rv32imac (QEMU -icount shift=0, n = 40 / 1000, RGB tail)
 * are stated at its declaration: MEASURED by tests/shade/test_span.c and test_target.c.
 */
#ifndef FIRMWARE_SHADE_SPAN_H
#define FIRMWARE_SHADE_SPAN_H

#include <stdint.h>

#include "firmware/fixed/q.h"
#include "firmware/shade/eval.h"

#define SHADE_SPAN_MAX 4096

struct shade_span_in {
    int w;         /* pixels, 1..SHADE_SPAN_MAX */
    q2_30_t n0[3]; /* interpolated normal at the first pixel centre, Q2.30, not unit */
    q2_30_t dn[3]; /* per-pixel increment, Q2.30 */
};

/*
 * Gouraud span (docs/METHODS.md 1): I = i0 + j di per channel, Q8.16, wrapping adds, output rounded
 * half up and clamped (the rasterizer's convention: S carries the half LSB, so pass the plane
 * value + 0x8000, see spans.c). Bit-identical to the rasterizer's TRI for the same planes
 * (test_shade_tri). 25 instructions per pixel.
 */
void span_gouraud(const q8_16_t i0[3], const q8_16_t di[3], int w, uint8_t *rgb);

/*
 * Classic per-pixel Phong baseline: N += dN; |N|^2 from 16-bit components; rsqrt by LUT + one
 * Newton step without 32-bit overflow (H16); N.L and lambda = |N/|N| - H|^2 / 2 from Q1.15
 * unit components; the BRDF of env. Max error 0.51 / 0.51 / 0.54 / 0.56 levels at
 * n = 1 / 10 / 100 / 1000. 145 / 140 instructions per pixel.
 */
void span_phong(struct shade_env *env, const struct shade_span_in *s, uint8_t *rgb);

/*
 * Exact per-pixel Phong by Duff's reformulation (Duff 1979): N.L, N.H and |N|^2 of the lerp
 * normal forward-differenced along the span (restarted every 64 px), 1/|N| by one or two
 * Newton steps from the previous pixel's, lambda = |N/|N| - H|^2 / 2 from the scalars. Chunks
 * with |N|^2 <= 1/16 or changing by > 1/16 of it a pixel go to span_phong. Max error 0.50 /
 * 0.51 / 0.51 / 0.53 levels at n = 1 / 10 / 100 / 1000 (the classic baseline: 0.51-0.56).
 * 78.6 / 73.0 instructions per pixel at n = 40 / 1000 (span_phong: 144.4 / 138.8). The adaptive
 * plan's per-pixel kernel.
 */
void span_duff(struct shade_env *env, const struct shade_span_in *s, uint8_t *rgb);
/* The same in two steps for many spans of one normal plane (the same dn, env and light): what
 * they share once, then each span from its first normal (the rows of one triangle). */
struct duff_plane {
    struct shade_env *env;
    struct shade_tail tail;
    int32_t dn[3];
    int32_t dn16[3]; /* dn 2^4 (0 when big) */
    int32_t dl, dh;  /* dn.L, dn.H, Q2.30 */
    int32_t d2, q2;  /* 2 |dn|^2 and |dn|^2, Q2.30 */
    int big;         /* a component of dn >= 1/8: spans of w > 1 go to span_phong */
};
void span_duff_prepare(struct duff_plane *pl, struct shade_env *env, const int32_t dn[3]);
void span_duff_run(const struct duff_plane *pl, const int32_t n0[3], int w, uint8_t *rgb);

/*
 * The rows of a triangle, each one PIXELS command (z-tested like o->zt's TRI) written straight
 * into the ring where it fits: span_duff_emit() one run of w pixels at (x, y) from its first
 * normal n0; span_duff_tri() every covered pixel of t (setup's span iterator, the rasterizer's
 * rule), each run clipped to o->clip's coverage unless NULL, its first normal from the planes
 * np (origin: o->zt's bbox corner). Each row queued is counted in o->st. 0 or -errno.
 */
struct setup_tri;
struct setup_plane;
struct rast_dev;
struct duff_target {
    struct rast_dev *dev;
    const struct setup_tri *zt;   /* the depth plane and flags of the PIXELS */
    const struct setup_tri *clip; /* NULL, or the coverage every run is clipped to */
    struct shade_tri_stats *st;
};
int span_duff_emit(const struct duff_plane *pl, const int32_t n0[3], int y, int x, int w,
                   struct duff_target *o);
int span_duff_tri(const struct duff_plane *pl, const struct setup_plane *np,
                  const struct setup_tri *t, struct duff_target *o);

/*
 * Spherical-angular interpolation (docs/METHODS.md 10), piecewise: exact unit normals (renormalized
 * lerp) at the ends of pieces of at most SHADE_SLERP_RESTART pixels; on each piece N.L and N.H
 * follow x(j+1) = 2 cos(phi) x(j) - x(j-1), run as D -= k x, x += D with k = 2 (1 - cos phi)
 * in a normalized fixed-point format (Q2.30 data, mulh), seeded without trigonometry from the
 * two end normals; the piece length meets span_arc_piece()'s bound (the uniform-angle vs
 * renormalized-lerp deviation times the material's steepest slope <= 0.7 delta; one evaluation
 * per piece, not a power of two), so the result follows the reference, not only exact slerp.
 * w <= 4: every pixel exact. Takes whole spans (spans.c): a cut span costs a bound
 * set-up, an exact first end and a cut piece. Measured numbers: firmware/shade/README.md
 * (tests/shade/test_slerp.c, test_target.c).
 */
#define SHADE_SLERP_RESTART 256
void span_slerp(struct shade_env *env, const struct shade_span_in *s, uint8_t *rgb);
/* One piece alone (tests): pixels 0 .. len - 1 of the arc from the unit normal na (pixel 0) to
 * nb (pixel len), psi <= 0.35 rad, no restart. */
void span_slerp_arc(struct shade_env *env, const int32_t na[3], const int32_t nb[3], int len,
                    uint8_t *rgb);

/*
 * Gouraud/Phong segments of 2^m pixels (docs/METHODS.md 8): exact model at the ends, Q8.16 linear
 * fill between; m from the bound 2^(2m) omega^2 B <= 8 delta with B = 255 (C kd + ks n R^n),
 * R of the span's great circle; a segment whose ends disagree in the sign of N.L (terminator,
 * H18) is shaded per pixel. Max error <= 0.94 level (delta = 0.5) with 4 / 6 / 11 / 16 % exact
 * evaluations at n = 1 / 10 / 100 / 1000. 47 / 94 instructions per pixel (amortized exact
 * evaluations included in the per-span figure 6500-10700).
 */
#define SHADE_SEG_M_MAX 6
void span_segments(struct shade_env *env, const struct shade_span_in *s, uint8_t *rgb);

/* The same with the segment length 2^m chosen once per triangle (m_fixed >= 0; -1 = per span):
 * span_segments_m() gives m from the per-pixel normal increment dn (omega ~ |dN/dx|, with a
 * 25 % margin for |N| < 1 inside the triangle) and a bound R^2 (Q2.30) of N.H over the
 * triangle (1 when the highlight touches it). Saves the per-span bound (~6000 instructions). */
int span_segments_m(const struct shade_env *env, const q2_30_t dn[3], q2_30_t r2);
/* span_segments_m() for a whole triangle of unit vertex normals nu (Q2.30) whose normal plane
 * has the x increment dn: R = 1 if the highlight cap touches the triangle (cone.h), else the
 * vertices' largest N.H. */
int span_segments_tri_m(const struct shade_env *env, const int32_t nu[3][3], const q2_30_t dn[3]);
void span_segments_fixed(struct shade_env *env, const struct shade_span_in *s, int m_fixed,
                         uint8_t *rgb);

/*
 * Adaptive normalization by bisection (docs/METHODS.md 9), scalar form: N.L and N.H at dyadic nodes
 * x_mid = (x_l + x_r) / z_i with z_i = 2 cos(psi / 2^i), plain averaging below the level i* where
 * the length deficit d_i drops under delta; spans are cut into power-of-two segments of at most
 * 2^SHADE_BIS_LEVELS pixels whose ends are exact; nodes are slerp points, so a segment is also
 * no longer than span_arc_piece() allows for the renormalized-lerp reference (delta / 2; plain
 * averaging at delta / 4). Measured numbers: firmware/shade/README.md.
 */
#define SHADE_BIS_LEVELS 8
void span_bisection(struct shade_env *env, const struct shade_span_in *s, uint8_t *rgb);

/* The vector variant of the same bisection (N_mid = (N_l + N_r) / z_i, full model per pixel):
 * the method "bisection" uses the cheaper scalar variant; this one is for tests and the bench. */
void span_bisection_vec(struct shade_env *env, const struct shade_span_in *s, uint8_t *rgb);

/* The piece-length bound of slerp and bisection (slerp.c): tau = tan(theta) of the lerp
 * normal's angle from the line's closest point is affine in the pixel; a piece of len px
 * between exact normals deviates from the renormalized lerp by <= dtau^2 max|tau|/(1+tau^2)^2/4
 * rad; that times the steepest shading slope on the piece (C kd + 255 ks n x^(n-1) near the
 * highlight, x <= N.H at the start + dtau) stays below 0.7 delta. */
struct arc_bound {
    const struct shade_material *m;
    int32_t tau0;  /* tan(theta) at pixel 0, Q16.16, clamped to +-2^14 */
    uint32_t c;    /* d tau / d pixel, UQ0.32 (saturated: every piece 1 px) */
    uint32_t dif;  /* max C kd, levels Q.8 */
    uint32_t spec; /* 255 ks, levels Q.8 */
    uint32_t g;    /* max n cos^(n-1) sin bound, Q16.16 */
    uint32_t n;    /* integer part of the shininess */
    uint32_t eps4; /* 4 x the level budget (2.8 delta), Q.8 */
};
void span_arc_bound_init(const struct shade_env *env, const struct shade_span_in *s,
                         struct arc_bound *b);
/* The longest piece from pixel p0 (N.H there = xh, Q2.30; Q30_ONE: anywhere), lmax halved
 * until it fits (>= 1). */
int span_arc_piece(const struct arc_bound *b, int p0, int lmax, int32_t xh);

/* The unit normal at pixel j of s (lerp, then normalized with 2 Newton steps). */
void span_unit_normal(const struct shade_span_in *s, int j, int32_t out[3]);

/* Write one pixel from Q8.16 intensities. */
static inline void
span_put(uint8_t *rgb, const q8_16_t v[3])
{
    rgb[0] = (uint8_t)q8_16_to_u8_sat(v[0]);
    rgb[1] = (uint8_t)q8_16_to_u8_sat(v[1]);
    rgb[2] = (uint8_t)q8_16_to_u8_sat(v[2]);
}

#endif /* FIRMWARE_SHADE_SPAN_H */
