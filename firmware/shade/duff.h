/*
 * firmware/shade/duff.h - the inside of span_duff (duff.c), shared with duff_tri.c, which runs
 * a triangle's rows through the same pixel loop inline: the formats, the per-chunk scalars and
 * the pixel loop (duff.c's opening comment explains the method and its bounds). Not an API:
 * span.h's span_duff*() are.
 */
#ifndef FIRMWARE_SHADE_DUFF_H
#define FIRMWARE_SHADE_DUFF_H

#include <stdint.h>

#include "firmware/fixed/fxmath.h"
#include "firmware/setup/setup.h"
#include "firmware/shade/span.h"

#define DUFF_CHUNK  64
#define DUFF_N2_MIN (1 << 26) /* |N|^2 > 1/16 (Q2.30): r < 4 fits UQ3.29 below 2^31 */
#define DUFF_D_RANGE (1 << 25) /* |d1|, d2 below this: the chunk's products fit int32 */
/* A component of dn >= 1/8 a pixel: |N|^2 then changes too fast for any chunk (and below it
 * dn 2^4, the operand of the mulh dot products, fits int32) */
#define DN_BIG(d) ((uint32_t)(d) + (1u << 27) >= (1u << 28))

/* sum of the three mulh(a_i, b_i): a.b 2^(sa + sb - 32) for inputs at scales 2^sa, 2^sb, within
 * 3 ulp (rounded down); wrapping adds (callers keep the sum in range, or check it after) */
static inline int32_t
dot_mulh(const int32_t a[3], const int32_t b[3])
{
    return (int32_t)((uint32_t)q_mulh(a[0], b[0]) + (uint32_t)q_mulh(a[1], b[1]) +
                     (uint32_t)q_mulh(a[2], b[2]));
}

/* |n|^2 of a Q2.30 n in Q2.30, saturated at 2 (the squares' sum is unsigned: any n) */
static inline int32_t
norm2_mulh_q30(const int32_t n[3])
{
    uint32_t q = (uint32_t)q_mulh(n[0], n[0]) + (uint32_t)q_mulh(n[1], n[1]) +
                 (uint32_t)q_mulh(n[2], n[2]);

    return q >= 1u << 29 ? INT32_MAX : (int32_t)(q << 2);
}

/* One chunk's scalars, Q2.30, and r = 2^29 / |N| (UQ3.29, < 2^31). */
struct duff_run {
    int32_t nl, nh, n2, d1;
    uint32_t r;
};

/* One Newton step of r = 2^29 / |N| (UQ3.29) for n2 = |N|^2 (Q2.30): r (3 - n2 r^2) / 2, n2 r^2
 * in UQ8.24. */
static inline __attribute__((always_inline)) uint32_t
duff_newton(uint32_t n2, uint32_t r)
{
    return q_mulhu(r, (3u << 24) - q_mulhu(n2, q_mulhu(r, r))) << 7;
}

/* One pixel: r (2^29 / |N|) by `steps` (1, 2) Newton steps for this |N|^2 from the last pixel's
 * r (n2 r^2 is UQ8.24), then N.L r and lambda = (1 + n2 r^2) / 2 - N.H r, Q2.30 (mulh of 2^30
 * and r's 2^29 is 2^27). nh >= 0. */
static inline __attribute__((always_inline)) void
duff_pixel(uint32_t n2, int32_t nh, int32_t nl, int steps, uint32_t *rp, int32_t *d, int32_t *lam)
{
    uint32_t r = duff_newton(n2, *rp);
    uint32_t tt;

    if (steps == 2) {
        r = duff_newton(n2, r);
    }
    tt = q_mulhu(n2, q_mulhu(r, r));
    *lam = (int32_t)(((1u << 24) + tt) << 5) - q_mulh(nh, (int32_t)r) * 8;
    *d = q_mulh(nl, (int32_t)r) * 8;
    *rp = r;
}

/* The first seed of r for n2 in (1/16, 2): the LUT alone (2^-8), after one even shift to a
 * mantissa in [1, 4); duff_pixel's steps make it ~2^-22. */
static inline uint32_t
duff_seed(uint32_t n2)
{
    int sh = n2 >= (uint32_t)Q30_ONE ? 0 : n2 >= 1u << 28 ? 2 : 4;

    return fx_rsqrt_lut[((n2 << sh) >> 24) - 64] >> (2 - sh / 2);
}

/* Where a run's pixels go: three bytes each at rgb, or one PIXELS data word each at words
 * (duff_tri.c's rows: straight into the rasterizer's ring). One of the two is NULL. */
struct duff_out {
    uint8_t *rgb;
    uint32_t *words;
};


/* The pixel loop, inlined six times: with the table BRDF as a constant and N.H >= 0 known (the
 * bench's and the default case: no per-pixel tests), with one Newton step or two; and for the
 * rest (N.H clamped at 0, which leaves lambda >= 1 - 2^-25 and the highlight at 0, where lambda
 * would overflow Q2.30); each writing bytes or words. */
static inline __attribute__((always_inline)) void
duff_loop(const struct shade_tail *__restrict tail, enum shade_brdf brdf, int clamp_nh, int steps,
          int words, struct duff_run *u, int32_t dl, int32_t dh, int32_t d2, int len,
          uint8_t *__restrict p, uint32_t *__restrict wp)
{
    /* restrict: the stores cannot force the tail's fields to be reloaded; the unused one of p
     * and wp is NULL (no arithmetic on it) */
    uint8_t *end = words ? p : p + 3 * len;
    uint32_t *wend = words ? wp + len : wp;
    int32_t nl = u->nl;
    int32_t nh = u->nh;
    uint32_t n2 = (uint32_t)u->n2;
    int32_t d1 = u->d1;
    uint32_t r = u->r;

    while (words ? wp != wend : p != end) {
        int32_t d, lam;
        uint32_t lv[3];

        duff_pixel(n2, clamp_nh && nh < 0 ? 0 : nh, nl, steps, &r, &d, &lam);
        shade_tail_levels(tail, brdf, d, lam, lv);
        if (words) {
            *wp++ = setup_pixel_word(lv[0], lv[1], lv[2]);
        } else {
            p[0] = (uint8_t)lv[0];
            p[1] = (uint8_t)lv[1];
            p[2] = (uint8_t)lv[2];
            p += 3;
        }
        nl += dl;
        nh += dh;
        n2 += (uint32_t)d1;
        d1 += d2;
    }
    u->r = r;
}

static inline __attribute__((always_inline)) void
duff_chunk_to(const struct duff_plane *pl, struct duff_run *u, int slow, int len, int words,
              uint8_t *p, uint32_t *wp)
{
    if (pl->tail.brdf != SHADE_BRDF_TABLE || u->nh < 0 ||
        u->nh + (int64_t)(len - 1) * pl->dh < 0) {
        duff_loop(&pl->tail, pl->tail.brdf, 1, 2, words, u, pl->dl, pl->dh, pl->d2, len, p, wp);
    } else if (slow) {
        duff_loop(&pl->tail, SHADE_BRDF_TABLE, 0, 2, words, u, pl->dl, pl->dh, pl->d2, len, p, wp);
    } else {
        duff_loop(&pl->tail, SHADE_BRDF_TABLE, 0, 1, words, u, pl->dl, pl->dh, pl->d2, len, p, wp);
    }
}

/* Is |N|^2 > 1/16 on the whole chunk, changing by <= 1/16 of its least value a pixel? d1 is
 * affine and rising (d2 >= 0), so its ends bound it; |N|^2 is convex, so it stays above
 * n2 + j min(d1, 0). 0: no; DUFF_TWO_STEPS: yes; DUFF_ONE_STEP: even by <= 1/256, where one
 * Newton step a pixel leaves <= 1.5 2^-18 (the seed within 2^-9), a diffuse error of 0.002
 * level. */
#define DUFF_TWO_STEPS 1
#define DUFF_ONE_STEP  2
static inline int
duff_chunk_ok(const struct duff_run *u, int32_t d2, int len)
{
    int32_t lb;
    int32_t hi;

    if (len == 1) {
        return u->n2 > DUFF_N2_MIN ? DUFF_TWO_STEPS : 0;
    }
    if (d2 >= DUFF_D_RANGE || u->d1 <= -DUFF_D_RANGE || u->d1 >= DUFF_D_RANGE) {
        return 0;
    }
    lb = u->n2 + (len - 1) * (u->d1 < 0 ? u->d1 : 0);
    hi = u->d1 + (len - 2) * d2;
    if (lb <= DUFF_N2_MIN || -u->d1 > lb >> 4 || hi > lb >> 4) {
        return 0;
    }
    return -u->d1 <= lb >> 8 && hi <= lb >> 8 ? DUFF_ONE_STEP : DUFF_TWO_STEPS;
}


/* The chunk of len pixels from normal n: its scalars in *u (all but r) and duff_chunk_ok's
 * verdict (0: the chunk is span_phong's, and only n2 and d1 are set). */
static inline __attribute__((always_inline)) int
duff_chunk_start(const struct duff_plane *pl, const int32_t n[3], int len, struct duff_run *u)
{
    int ok;

    u->n2 = norm2_mulh_q30(n);
    /* 2 n.dn + |dn|^2 (n.dn 2^32 by mulh: in range once n2 < 2, checked next) */
    u->d1 = (int32_t)((uint32_t)((dot_mulh(n, pl->dn16) + 1) >> 1) + (uint32_t)pl->q2);
    ok = pl->big && len > 1 ? 0 : duff_chunk_ok(u, pl->d2, len);
    if (ok != 0) {
        u->nl = dot_mulh(n, pl->env->lt->l) * 4; /* Q.28 to Q2.30 */
        u->nh = dot_mulh(n, pl->env->lt->h) * 4;
    }
    return ok;
}

/* One run of w pixels from n0 into out (any w, any normals: chunks, fallbacks). */
void duff_run(const struct duff_plane *pl, const int32_t n0[3], int w, struct duff_out out);

#endif /* FIRMWARE_SHADE_DUFF_H */
