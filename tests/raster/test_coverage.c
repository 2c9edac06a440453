/*
 * tests/raster/test_coverage.c (host): coverage of setup + driver + model against the
 * independent brute-force reference (rtest_ref_covered) on thousands of random triangles and on
 * the hard cases of docs/METHODS.md §14 (H1-H4, H19); colour accuracy against the exact plane
 * (double precision, bound: 1 level); the setup span iterator against the same reference.
 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "hal/gen/rast_regs.h"
#include "model/rast_model.h"
#include "tests/raster/rtest.h"
#include "tests/target/check.h"

struct result {
    long tris, pixels, wrong, outside, color_off, span_wrong;
    long nothing, nothing_wrong; /* setup_draws_nothing: rejections, wrong decisions */
    long nothing_scanned;        /* rejections of a non-empty bbox (the centre scan) */
    int max_color_err;
};

/* Exact Gouraud value of channel ch at the centre of (i, j). */
static double
exact(const struct setup_vertex v[3], int ch, int i, int j)
{
    double px = (16.0 * i + 8.0), py = (16.0 * j + 8.0);
    double d = (double)(v[1].x - v[0].x) * (v[2].y - v[0].y) - (double)(v[2].x - v[0].x) * (v[1].y - v[0].y);
    double l1 = ((px - v[0].x) * (v[2].y - v[0].y) - (v[2].x - v[0].x) * (py - v[0].y)) / d;
    double l2 = ((v[1].x - v[0].x) * (py - v[0].y) - (px - v[0].x) * (v[1].y - v[0].y)) / d;
    double c0 = ch == 0 ? v[0].r : ch == 1 ? v[0].g : v[0].b;
    double c1 = ch == 0 ? v[1].r : ch == 1 ? v[1].g : v[1].b;
    double c2 = ch == 0 ? v[2].r : ch == 1 ? v[2].g : v[2].b;
    double c = c0 + l1 * (c1 - c0) + l2 * (c2 - c0);

    return c < 0 ? 0 : c > 255 ? 255 : c;
}

/*
 * setup_draws_nothing() against what was drawn: it rejects only triangles that cover no centre,
 * and every one whose set-up bbox has at most SETUP_SCAN_BOX px (or is empty, or culled);
 * under SETUP_CULL_BACK it adds exactly the triangles setup_triangle() culls.
 */
static void
early_reject(const struct rtest *r, const struct setup_vertex v[3], long covered,
             struct result *res)
{
    struct setup_cfg back = r->cfg;
    struct setup_tri t;
    const int32_t x[3] = {v[0].x, v[1].x, v[2].x}, y[3] = {v[0].y, v[1].y, v[2].y};
    int nothing = setup_draws_nothing(x, y, &r->cfg, SETUP_SCAN_BOX);
    int err = setup_triangle(&t, v, &r->cfg);
    int small = err != 0 || (t.bx1 - t.bx0) * (t.by1 - t.by0) <= SETUP_SCAN_BOX;

    res->nothing += nothing;
    res->nothing_scanned += nothing && err == 0 && t.bx0 < t.bx1 && t.by0 < t.by1;
    if ((nothing && (covered != 0 || err < 0)) ||
        (!nothing && covered == 0 && small && err >= 0)) {
        res->nothing_wrong++;
    }
    back.cull = SETUP_CULL_BACK;
    if (setup_draws_nothing(x, y, &back, SETUP_SCAN_BOX) !=
        (nothing || setup_triangle(&t, v, &back) == SETUP_CULLED)) {
        res->nothing_wrong++;
    }
}

/*
 * Draws v alone (marker bit 24 set in every written pixel, so black counts), compares the
 * written set with the reference over the whole framebuffer region that can be touched, checks
 * colours, checks the span iterator, and clears what it drew.
 */
static void
one(struct rtest *r, const struct setup_vertex v[3], struct result *res)
{
    struct setup_tri t;
    struct setup_span_iter it;
    struct setup_span s;
    uint32_t before = rast_host_model.regs[RAST_PERF_PIXELS / 4];
    long ref_count = 0, span_count = 0;
    int err = setup_draw(&r->dev, v, &r->cfg);

    res->tris++;
    if (err < 0 || rast_finish(&r->dev) < 0) {
        res->wrong += 1000000;
        return;
    }
    for (int j = 0; j < r->h; j++) {
        for (int i = 0; i < r->w; i++) {
            uint32_t *p = &r->fb[j * r->w + i];
            int ref = rtest_ref_covered(v, i, j);
            int got = *p != 0;

            ref_count += ref;
            if (ref != got) {
                res->wrong++;
                if (res->wrong < 5) {
                    printf("# mismatch at (%d,%d) ref %d got %d: v (%d,%d) (%d,%d) (%d,%d)\n", i, j,
                           ref, got, v[0].x, v[0].y, v[1].x, v[1].y, v[2].x, v[2].y);
                }
            }
            if (got) {
                for (int ch = 0; ch < 3; ch++) {
                    int out = (int)((*p >> (16 - 8 * ch)) & 0xffu);
                    int e = (int)fabs(out - exact(v, ch, i, j));

                    if (e > res->max_color_err) {
                        res->max_color_err = e;
                    }
                    if (fabs(out - exact(v, ch, i, j)) > 1.0) {
                        res->color_off++;
                    }
                }
                *p = 0;
            }
        }
    }
    res->pixels += ref_count;
    if ((long)(rast_host_model.regs[RAST_PERF_PIXELS / 4] - before) != ref_count) {
        res->outside++;
    }
    /* The span iterator must yield exactly the reference's pixels, row by row. */
    if (setup_triangle(&t, v, &r->cfg) == 0) {
        int last_y = -1;

        setup_span_begin(&it, &t);
        while (setup_span_next(&it, &s)) {
            if (s.y <= last_y || s.x0 >= s.x1) {
                res->span_wrong++;
            }
            last_y = s.y;
            for (int x = s.x0; x < s.x1; x++) {
                if (!rtest_ref_covered(v, x, s.y) || x < 0 || x >= r->w || s.y < 0 || s.y >= r->h) {
                    res->span_wrong++;
                }
            }
            span_count += s.x1 - s.x0;
        }
    }
    if (span_count != ref_count) {
        res->span_wrong++;
    }
    early_reject(r, v, ref_count, res);
}

/*
 * setup_plane_orig for arbitrary attributes (e.g. Q1.14 normals, |a| < 2^15) against the exact
 * plane in double, at every covered centre: bound 1/64 of an attribute unit (1024 LSB of the
 * 2^16-scaled value) on triangles at least 1 px high.
 */
static void
test_planes(struct rtest *r, uint32_t *seed)
{
    int bad = 0, n = 0;
    double worst = 0;

    for (int k = 0; k < 2000; k++) {
        struct setup_vertex v[3];
        struct setup_tri t;
        struct setup_plane p;
        struct setup_span_iter it;
        struct setup_span sp;
        int32_t a[3];
        double d;

        rtest_random_tri(seed, v, r->w, r->h, 10, 4 + k % 60);
        for (int q = 0; q < 3; q++) {
            a[q] = (int32_t)(rtest_rand(seed) % 32767u) - 16383;
        }
        d = (double)(v[1].x - v[0].x) * (v[2].y - v[0].y) - (double)(v[2].x - v[0].x) * (v[1].y - v[0].y);
        if (setup_triangle(&t, v, &r->cfg) != 0 || fabs(d) < 16.0 * 16.0 * 8) {
            continue; /* culled, or too thin for the stated bound */
        }
        n++;
        setup_plane_orig(&t, a, &p);
        setup_span_begin(&it, &t);
        while (setup_span_next(&it, &sp)) {
            for (int x = sp.x0; x < sp.x1; x++) {
                double px = 16.0 * x + 8, py = 16.0 * sp.y + 8;
                double l1 = ((px - v[0].x) * (v[2].y - v[0].y) - (v[2].x - v[0].x) * (py - v[0].y)) / d;
                double l2 = ((v[1].x - v[0].x) * (py - v[0].y) - (px - v[0].x) * (v[1].y - v[0].y)) / d;
                double want = a[0] + l1 * (a[1] - a[0]) + l2 * (a[2] - a[0]);
                double got = setup_plane_at(&p, x - t.bx0, sp.y - t.by0) / 65536.0;
                double e = fabs(got - want);

                worst = e > worst ? e : worst;
                bad += e > 1.0 / 64;
            }
        }
    }
    CHECK(bad == 0 && n > 1000, "setup_plane_orig: %d triangles, Q1.14-range attributes within 1/64 "
          "unit of the exact plane (%d off, worst %.5f)", n, bad, worst);
}

static struct setup_vertex
vtx(double x, double y, int r, int g, int b)
{
    struct setup_vertex v = {(int32_t)lround(x * 16), (int32_t)lround(y * 16), 0x800000,
                             (uint8_t)r, (uint8_t)g, (uint8_t)b};

    return v;
}

static void
report(const char *what, const struct result *res)
{
    CHECK(res->wrong == 0, "%s: coverage equals the reference (%ld triangles, %ld px, %ld wrong)",
          what, res->tris, res->pixels, res->wrong);
    CHECK(res->outside == 0, "%s: PERF_PIXELS equals the reference count (%ld off)", what,
          res->outside);
    CHECK(res->color_off == 0, "%s: colours within 1 level of the exact plane (%ld off, max %d)",
          what, res->color_off, res->max_color_err);
    CHECK(res->span_wrong == 0, "%s: span iterator equals the reference (%ld wrong)", what,
          res->span_wrong);
    CHECK(res->nothing_wrong == 0, "%s: setup_draws_nothing rejects exactly what draws nothing "
          "(%ld rejected, %ld by the centre scan, %ld wrong)", what, res->nothing,
          res->nothing_scanned, res->nothing_wrong);
}

int
main(int argc, char **argv)
{
    struct rtest r;
    struct result res;
    uint32_t seed = 12345;
    int n = argc > 1 ? atoi(argv[1]) : 3000;

    CHECK(rtest_open(&r, 96, 80, 4096) == 0, "bring-up 96x80");
    for (int i = 0; i < 96 * 80; i++) {
        r.fb[i] = 0;
    }

    /* Random triangles: tiny, medium, large, partly off screen (clipped at the scissor). */
    static const int sizes[] = {2, 6, 20, 60, 200};
    memset(&res, 0, sizeof(res));
    for (int k = 0; k < n; k++) {
        struct setup_vertex v[3];

        rtest_random_tri(&seed, v, r.w, r.h, 30, sizes[k % 5]);
        for (int q = 0; q < 3; q++) {
            v[q].r |= 1; /* the marker: never black */
        }
        one(&r, v, &res);
    }
    report("random", &res);
    CHECK(res.nothing_scanned > 10, "random: the early reject's centre scan was exercised (%ld)",
          res.nothing_scanned);

    /* Snapped to the pixel grid and half-pixel grid: many centres exactly on edges. */
    memset(&res, 0, sizeof(res));
    for (int k = 0; k < n / 2; k++) {
        struct setup_vertex v[3];

        rtest_random_tri(&seed, v, r.w, r.h, 10, sizes[k % 4]);
        for (int q = 0; q < 3; q++) {
            v[q].x = (v[q].x & ~7) | 0; /* multiples of 1/2 px: centres fall on edges */
            v[q].y = (v[q].y & ~7) | 0;
            v[q].r |= 1;
        }
        one(&r, v, &res);
    }
    report("half-pixel grid", &res);
    test_planes(&r, &seed);

    /* H1: zero area is culled before any division; D = +-1 subpixel^2 draws what the rule says. */
    {
        struct setup_vertex v[3] = {vtx(10, 10, 255, 0, 0), vtx(20, 20, 0, 255, 0), vtx(30, 30, 0, 0, 255)};
        struct setup_tri t;
        struct setup_vertex w[3] = {{160, 160, 0, 255, 1, 1}, {161, 160, 0, 255, 1, 1}, {160, 161, 0, 255, 1, 1}};

        CHECK(setup_triangle(&t, v, &r.cfg) == SETUP_CULLED, "H1: collinear triangle is culled");
        memset(&res, 0, sizeof(res));
        one(&r, w, &res);
        w[1].x = 160, w[1].y = 161, w[2].x = 161, w[2].y = 160; /* D = -1 */
        one(&r, w, &res);
        report("H1 D=+-1", &res);
    }
    /* H4: two triangles sharing a diagonal through 8 centres: 36 + 28 = 64, no overlap. */
    {
        struct setup_vertex a[3] = {vtx(0, 0, 9, 9, 9), vtx(8, 8, 9, 9, 9), vtx(8, 0, 9, 9, 9)};
        struct setup_vertex b[3] = {vtx(0, 0, 9, 9, 9), vtx(0, 8, 9, 9, 9), vtx(8, 8, 9, 9, 9)};
        int hits[8][8] = {{0}}, na = 0, nb = 0, bad = 0;

        for (int pass = 0; pass < 2; pass++) {
            CHECK(setup_draw(&r.dev, pass ? b : a, &r.cfg) == 0 && rast_finish(&r.dev) == 0,
                  "H4: triangle %d drawn", pass);
            for (int j = 0; j < 8; j++) {
                for (int i = 0; i < 8; i++) {
                    if (r.fb[j * r.w + i]) {
                        hits[j][i]++;
                        *(pass ? &nb : &na) += 1;
                        r.fb[j * r.w + i] = 0;
                    }
                }
            }
        }
        for (int j = 0; j < 8; j++) {
            for (int i = 0; i < 8; i++) {
                bad += hits[j][i] != 1;
            }
        }
        CHECK(na + nb == 64 && bad == 0 && ((na == 36 && nb == 28) || (na == 28 && nb == 36)),
              "H4: %d + %d = 64 pixels, each hit once (%d not)", na, nb, bad);
    }
    /* H3: vertices at the Q12.4 limits (int64 setup, no overflow), clipped to the screen. */
    {
        struct setup_vertex v[3] = {{-32767, -32767, 0, 255, 0, 1},
                                    {32767, -32767, 0xffffff, 0, 255, 1},
                                    {-32767, 32767, 0x7fffff, 0, 0, 255}};
        struct setup_vertex big[3] = {{-32767, 32767, 0, 10, 200, 1}, {32767, -32767, 0, 200, 10, 1},
                                      {32767, 32767, 0, 100, 100, 100}};

        memset(&res, 0, sizeof(res));
        one(&r, v, &res);
        one(&r, big, &res);
        report("H3 range limits", &res);
    }
    /* H2 + H19: the 2000-px sliver, ~2040 levels/px vertically, on a 2048-px-wide framebuffer,
     * and the same with the bbox origin far from the plane's in-range region (start wraps). */
    {
        struct rtest wide;
        struct setup_vertex s[3] = {vtx(0, 0, 1, 1, 1), vtx(2000, 1, 255, 255, 255),
                                    vtx(1000, 0.5 + 1.0 / 16, 1, 1, 1)};

        CHECK(rtest_open(&wide, 2048, 2, 4096) == 0, "bring-up 2048x2");
        memset(wide.fb, 0, 2048 * 2 * 4);
        memset(&res, 0, sizeof(res));
        one(&wide, s, &res);
        CHECK(res.pixels == 111, "H2: the sliver covers 111 px (%ld)", res.pixels);
        s[0] = vtx(0, 0, 255, 1, 1);
        s[1] = vtx(2000, 2, 1, 255, 1);
        s[2] = vtx(1999, 1.5 + 1.0 / 16, 1, 1, 255);
        one(&wide, s, &res);
        report("H2/H19 slivers", &res);
        CHECK(rtest_open(&r, 96, 80, 4096) == 0, "bring-up 96x80 again");
        memset(r.fb, 0, 96 * 80 * 4);
    }
    return check_done();
}
