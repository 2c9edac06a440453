/*
 * firmware/shade/duff.c - exact per-pixel Phong by Duff's reformulation (Duff 1979; docs/METHODS.md
 * §12's "exact reformulation" anchor): along a span the lerp normal N(j) = n0 + j dn gives N.L
 * and N.H affine in j and |N|^2 quadratic, so the kernel forward-differences those three scalars
 * (4 adds a pixel) instead of stepping and normalizing N's components.
 *
 * 1/|N| (r) follows from the previous pixel's r by two Newton steps: |N|^2 changes from one pixel
 * to the next by at most 1/16 of its least value on the chunk (duff_chunk_ok), so the seed is
 * within 2^-5, the first step leaves 1.5 2^-10 and the second 3.4 2^-20 (a diffuse error of
 * 0.001 level; the torus's 27-px triangles change by 2^-7.5 a pixel). Chunks that change by
 * <= 1/256 take one step (1.5 2^-18, 0.002 level). lambda is taken as
 * (1 + |N|^2 r^2) / 2 - N.H r, which is |N r - H|^2 / 2: first-order insensitive to r's error
 * near the highlight, as span_phong's Q1.15 form is (H12), so n = 1000 peaks stay exact.
 *
 * The three scalars restart (mulh dot products at the chunk's first normal, within 3 ulp of
 * 2^-28) every DUFF_CHUNK pixels: rounded Q2.30 increments drift by j/2 ulp and the quadratic's
 * second difference by j^2/4 ulp, <= 2^-20 at 64 px (a lambda error <= 0.12 level at n = 1000
 * in the worst case; test_span's random spans: <= 0.533 levels).
 * A chunk whose |N|^2 could reach 1/16 or change faster than that (normals near opposite, or a
 * few pixels with a huge spread) takes each pixel on its own (duff_each: a fresh seed and two
 * Newton steps); a pixel whose own |N|^2 <= 1/16 is left to span_phong.
 */
#include "firmware/shade/duff.h"

/* Pixels j .. j + n - 1 of out's run, from the levels of pixel j and on (the fallbacks'
 * bytes, packed where out takes words). */
static void
duff_out_bytes(struct duff_out out, int j, const uint8_t *rgb, int n)
{
    int i;

    if (out.words != NULL) {
        for (i = 0; i < n; i++) {
            out.words[j + i] = setup_pixel_word(rgb[3 * i], rgb[3 * i + 1], rgb[3 * i + 2]);
        }
    }
}

/* Pixels j .. j + len - 1 of out's run. */
static void
duff_chunk(const struct duff_plane *pl, struct duff_run *u, int slow, int len, struct duff_out out,
           int j)
{
    if (out.words != NULL) {
        duff_chunk_to(pl, u, slow, len, 1, NULL, out.words + j);
    } else {
        duff_chunk_to(pl, u, slow, len, 0, out.rgb + 3 * j, NULL);
    }
}

void
span_duff_prepare(struct duff_plane *pl, struct shade_env *env, const int32_t dn[3])
{
    uint32_t q2_36;
    int c;

    pl->env = env;
    shade_tail_load(&pl->tail, env);
    if ((dn[0] | dn[1] | dn[2]) == 0) {
        /* runs of single pixels (plan_few_pixels), or a normal that does not change along x */
        for (c = 0; c < 3; c++) {
            pl->dn[c] = pl->dn16[c] = 0;
        }
        pl->dl = pl->dh = pl->d2 = pl->q2 = pl->big = 0;
        return;
    }
    pl->big = DN_BIG(dn[0]) || DN_BIG(dn[1]) || DN_BIG(dn[2]);
    for (c = 0; c < 3; c++) {
        pl->dn[c] = dn[c];
        pl->dn16[c] = pl->big ? 0 : dn[c] * 16; /* dn.V by mulh at 2^-32, |dn|^2 at 2^-36 */
    }
    /* the increments accumulate over a chunk: rounded, 2^-31 + 3 2^-32 each */
    pl->dl = (dot_mulh(pl->dn16, env->lt->l) + 2) >> 2;
    pl->dh = (dot_mulh(pl->dn16, env->lt->h) + 2) >> 2;
    q2_36 = (uint32_t)q_mulh(pl->dn16[0], pl->dn16[0]) +
            (uint32_t)q_mulh(pl->dn16[1], pl->dn16[1]) +
            (uint32_t)q_mulh(pl->dn16[2], pl->dn16[2]); /* < 3 2^30 */
    pl->d2 = (int32_t)((q2_36 + 16) >> 5);
    pl->q2 = (int32_t)((q2_36 + 32) >> 6);
}

/* A run of one pixel (a third of the rows of 27-px triangles, most of those of the tiny ones):
 * no chunk, no loop set-up, and few registers to save. */
static __attribute__((noinline)) void
duff_one(const struct duff_plane *pl, const int32_t n[3], struct duff_out out)
{
    int32_t n2 = norm2_mulh_q30(n);
    int32_t nh = dot_mulh(n, pl->env->lt->h) * 4;
    int32_t d, lam;
    uint32_t lv[3];
    uint32_t r;

    if (n2 <= DUFF_N2_MIN) {
        struct shade_span_in sub = {1, {n[0], n[1], n[2]}, {0, 0, 0}};
        uint8_t rgb[3];

        span_phong(pl->env, &sub, out.rgb != NULL ? out.rgb : rgb);
        duff_out_bytes(out, 0, rgb, 1);
        return;
    }
    r = duff_seed((uint32_t)n2);
    duff_pixel((uint32_t)n2, nh < 0 ? 0 : nh, dot_mulh(n, pl->env->lt->l) * 4, 2, &r, &d, &lam);
    shade_tail_levels(&pl->tail, pl->tail.brdf, d, lam, lv);
    if (out.words != NULL) {
        out.words[0] = setup_pixel_word(lv[0], lv[1], lv[2]);
    } else {
        out.rgb[0] = (uint8_t)lv[0];
        out.rgb[1] = (uint8_t)lv[1];
        out.rgb[2] = (uint8_t)lv[2];
    }
}

/* Pixels j .. j + len - 1 of out, from normal n0 at pixel j, each on its own (duff_one: |N|^2 and
 * r afresh from the LUT seed and two Newton steps): for a chunk whose |N|^2 changes too fast
 * for the forward differences (the few-pixel triangles' 2-3 px runs, whose normals turn by
 * > 1/8 rad a pixel). Exact like span_phong, at about half its cost a pixel. */
static void
duff_each(const struct duff_plane *pl, const int32_t n0[3], int len, struct duff_out out, int j)
{
    int32_t n[3] = {n0[0], n0[1], n0[2]};
    int i;
    int c;

    for (i = j; i < j + len; i++) {
        duff_one(pl, n, (struct duff_out){out.rgb != NULL ? out.rgb + 3 * i : NULL,
                                          out.words != NULL ? out.words + i : NULL});
        for (c = 0; c < 3; c++) {
            n[c] = q_add_wrap(n[c], pl->dn[c]);
        }
    }
}

static __attribute__((noinline)) void
duff_rows(const struct duff_plane *pl, const int32_t n0[3], int w, struct duff_out out)
{
    int32_t n[3];
    uint32_t r = 0;
    int p = 0;
    int c;

    for (c = 0; c < 3; c++) {
        n[c] = n0[c];
    }
    for (;;) {
        int len = w - p < DUFF_CHUNK ? w - p : DUFF_CHUNK;
        struct duff_run u;
        int ok;

        ok = duff_chunk_start(pl, n, len, &u);
        if (ok == 0) {
            duff_each(pl, n, len, out, p);
            r = 0;
        } else {
            if (r == 0) {
                /* a fresh seed takes one step here: the loop may take only one a pixel */
                r = duff_newton((uint32_t)u.n2, duff_seed((uint32_t)u.n2));
            }
            u.r = r;
            duff_chunk(pl, &u, ok == DUFF_TWO_STEPS, len, out, p);
            r = u.r;
        }
        p += len;
        if (p >= w) {
            return;
        }
        for (c = 0; c < 3; c++) {
            n[c] = q_add_wrap(n[c], (int32_t)((uint32_t)pl->dn[c] * DUFF_CHUNK));
        }
    }
}

void
duff_run(const struct duff_plane *pl, const int32_t n0[3], int w, struct duff_out out)
{
    if (w == 1) {
        duff_one(pl, n0, out);
    } else {
        duff_rows(pl, n0, w, out);
    }
}

void
span_duff_run(const struct duff_plane *pl, const int32_t n0[3], int w, uint8_t *rgb)
{
    duff_run(pl, n0, w, (struct duff_out){rgb, NULL});
}

void
span_duff(struct shade_env *env, const struct shade_span_in *s, uint8_t *rgb)
{
    struct duff_plane pl;

    span_duff_prepare(&pl, env, s->dn);
    span_duff_run(&pl, s->n0, s->w, rgb);
}
