/*
 * tests/ref/test_metrics.c - host tests of the metrics, the difference image and PNG I/O
 * (host-tools/ref/metrics.h, png_io.h). The images are crafted so every expected number is
 * worked out by hand in the comment next to it.
 */
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>
#include <errno.h>
#include <math.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "host-tools/ref/metrics.h"
#include "host-tools/ref/png_io.h"

#define W 4
#define H 4

/* A 4x4 reference, every pixel covered, value v in every channel (exact = v), owned by
 * triangle 0 on the left half (x < 2) and triangle 1 on the right half. */
static void
make_ref(struct ref_image *ref, double v)
{
    size_t p;

    assert_int_equal(ref_image_alloc(ref, W, H, REF_PLANES_ALL), 0);
    for (p = 0; p < W * H; p++) {
        int c;

        ref->mask[p] = 1;
        ref->tri_id[p] = (p % W) < 2 ? 0 : 1;
        for (c = 0; c < 3; c++) {
            ref->exact[p * 3 + c] = v;
            ref->rgb[p * 3 + c] = ref_round8(v);
        }
    }
}

static void
fill(uint8_t *img, uint8_t v)
{
    memset(img, v, W * H * 3);
}

static void
assert_near(double got, double want, double tol)
{
    if (!(fabs(got - want) <= tol)) {
        fail_msg("got %.9f, want %.9f (tolerance %g)", got, want, tol);
    }
}

/* One channel of one pixel off by 3: max 3; RMSE over all 48 samples sqrt(9/48);
 * red RMSE over 16 samples sqrt(9/16) = 0.75; 1 pixel of 16 over 1 level = 6.25 %. */
static void
test_metrics_known_values(void **state)
{
    struct ref_image ref;
    struct ref_metrics m;
    uint8_t img[W * H * 3];

    (void)state;
    make_ref(&ref, 100.0);
    fill(img, 100);
    img[5 * 3 + 0] = 103;
    assert_int_equal(ref_metrics_compute(&ref, img, W, H, NULL, &m), 0);
    assert_int_equal(m.pixels, 16);
    assert_near(m.max_err[0], 3.0, 0);
    assert_near(m.max_err[1], 0.0, 0);
    assert_near(m.max_err[3], 3.0, 0);
    assert_near(m.rmse[0], 0.75, 1e-12);
    assert_near(m.rmse[3], sqrt(9.0 / 48.0), 1e-12);
    assert_near(m.psnr[3], 20.0 * log10(255.0 / sqrt(9.0 / 48.0)), 1e-9);
    assert_true(isinf(m.psnr[1]) && m.psnr[1] > 0);
    assert_near(m.pct_over_1[3], 6.25, 1e-12);
    assert_near(m.pct_over_1[1], 0.0, 0);
    assert_near(m.pct_over_4[3], 0.0, 0);
    /* Red overshoots its peak (100 - 103 = -3), green and blue lose 0: the max is 0. */
    assert_near(m.peak_loss, 0.0, 0);
    assert_int_equal(m.stray_px, 0);
    ref_image_free(&ref);
}

/* Identical images: RMSE 0, PSNR +inf; against the exact 100.4 every sample is 0.4 off. */
static void
test_metrics_identical_and_exact(void **state)
{
    struct ref_image ref;
    struct ref_metrics m;
    struct ref_metrics_opts o = {1, {0, 0, 0}};
    uint8_t img[W * H * 3];

    (void)state;
    make_ref(&ref, 100.4);
    fill(img, 100);
    assert_int_equal(ref_metrics_compute(&ref, img, W, H, &o, &m), 0);
    assert_near(m.max_err[3], 0.0, 0);
    assert_near(m.rmse[3], 0.0, 0);
    assert_true(isinf(m.psnr[3]));
    assert_int_equal(ref_metrics_compute(&ref, img, W, H, NULL, &m), 0);
    assert_near(m.max_err[3], 0.4, 1e-12);
    assert_near(m.rmse[3], 0.4, 1e-12);
    assert_near(m.peak_loss, 0.4, 1e-12);
    /* A constant error has no jump across the seam between the two halves. */
    assert_near(m.seam_err, 0.0, 1e-12);
    assert_int_equal(m.seam_pairs, 4); /* rows 0..3, between x = 1 and x = 2 */
    ref_image_free(&ref);
}

/* Five pixels 5 levels off in blue: > 4 levels in 5 of 16 pixels = 31.25 %. */
static void
test_metrics_over_4(void **state)
{
    struct ref_image ref;
    struct ref_metrics m;
    uint8_t img[W * H * 3];
    int k;

    (void)state;
    make_ref(&ref, 50.0);
    fill(img, 50);
    for (k = 0; k < 5; k++) {
        img[k * 3 + 2] = 45;
    }
    img[15 * 3 + 1] = 52; /* a sixth pixel 2 off in green: over 1, not over 4 */
    assert_int_equal(ref_metrics_compute(&ref, img, W, H, NULL, &m), 0);
    assert_near(m.pct_over_4[3], 31.25, 1e-12);
    assert_near(m.pct_over_4[2], 31.25, 1e-12);
    assert_near(m.pct_over_1[3], 37.5, 1e-12);
    assert_near(m.max_err[2], 5.0, 0);
    ref_image_free(&ref);
}

/* A highlight of 250 at pixel (1, 1) in the reference; the image peaks at 200 at (3, 2):
 * peak_loss 50, position error sqrt(2^2 + 1^2). Per triangle: triangle 0 loses 250 - 100 = 150
 * (the image has no peak there), triangle 1 gains 100: the worst is 150. */
static void
test_metrics_peak_loss(void **state)
{
    struct ref_image ref;
    struct ref_metrics m;
    uint8_t img[W * H * 3];
    int c;

    (void)state;
    make_ref(&ref, 100.0);
    fill(img, 100);
    for (c = 0; c < 3; c++) {
        ref.exact[(1 * W + 1) * 3 + c] = 250.0;
        ref.rgb[(1 * W + 1) * 3 + c] = 250;
        img[(2 * W + 3) * 3 + c] = 200;
    }
    assert_int_equal(ref_metrics_compute(&ref, img, W, H, NULL, &m), 0);
    assert_near(m.peak_loss, 50.0, 1e-12);
    assert_near(m.peak_pos_err, sqrt(5.0), 1e-12);
    assert_near(m.peak_loss_tri, 150.0, 1e-12);
    ref_image_free(&ref);
}

/* Error +2 on the left triangle only: the error jumps by 2 across the seam; an error of 2
 * within one triangle (a vertical step at x = 0|1) is not a seam. */
static void
test_metrics_seam(void **state)
{
    struct ref_image ref;
    struct ref_metrics m;
    uint8_t img[W * H * 3];
    int x, y, c;

    (void)state;
    make_ref(&ref, 100.0);
    fill(img, 100);
    for (y = 0; y < H; y++) {
        for (x = 0; x < 2; x++) {
            for (c = 0; c < 3; c++) {
                img[(y * W + x) * 3 + c] = 102;
            }
        }
    }
    assert_int_equal(ref_metrics_compute(&ref, img, W, H, NULL, &m), 0);
    assert_near(m.seam_err, 2.0, 1e-12);
    assert_near(m.inner_jump, 0.0, 1e-12);
    fill(img, 100);
    for (y = 0; y < H; y++) {
        img[(y * W + 0) * 3 + 1] = 102;
    }
    assert_int_equal(ref_metrics_compute(&ref, img, W, H, NULL, &m), 0);
    assert_near(m.seam_err, 0.0, 1e-12);
    assert_near(m.inner_jump, 2.0, 1e-12);
    assert_near(m.max_err[3], 2.0, 0);
    /* Without a triangle-id plane the seam error is undefined (NAN), not 0. */
    free(ref.tri_id);
    ref.tri_id = NULL;
    assert_int_equal(ref_metrics_compute(&ref, img, W, H, NULL, &m), 0);
    assert_true(isnan(m.seam_err));
    assert_true(isnan(m.inner_jump));
    assert_true(isnan(m.peak_loss_tri));
    ref_image_free(&ref);
}

/* Uncovered pixels are not compared, but a non-background one counts as stray and is magenta in
 * the difference image; covered pixels show gain * |diff|, saturating at 255. */
static void
test_metrics_stray_and_diff_image(void **state)
{
    struct ref_image ref;
    struct ref_metrics m;
    uint8_t img[W * H * 3], diff[W * H * 3];
    int c;

    (void)state;
    make_ref(&ref, 100.0);
    ref.mask[0] = 0;
    ref.mask[1] = 0;
    fill(img, 100);
    img[0 * 3] = 0;
    img[0 * 3 + 1] = 0;
    img[0 * 3 + 2] = 0; /* pixel 0 is background: not stray */
    img[5 * 3 + 0] = 103;
    img[6 * 3 + 1] = 0; /* 100 off: 100 * 16 saturates */
    assert_int_equal(ref_metrics_compute(&ref, img, W, H, NULL, &m), 0);
    assert_int_equal(m.pixels, 14);
    assert_int_equal(m.stray_px, 1); /* pixel 1 is uncovered and 100, 100, 100 */
    assert_int_equal(ref_diff_image(&ref, img, W, H, 16, NULL, diff), 0);
    for (c = 0; c < 3; c++) {
        assert_int_equal(diff[0 * 3 + c], 0);
    }
    assert_int_equal(diff[1 * 3 + 0], 255);
    assert_int_equal(diff[1 * 3 + 1], 0);
    assert_int_equal(diff[1 * 3 + 2], 255);
    assert_int_equal(diff[5 * 3 + 0], 48);
    assert_int_equal(diff[5 * 3 + 1], 0);
    assert_int_equal(diff[6 * 3 + 1], 255);
    assert_int_equal(diff[7 * 3 + 2], 0);
    ref_image_free(&ref);
}

static void
test_metrics_bad_args(void **state)
{
    struct ref_image ref;
    struct ref_metrics m;
    uint8_t img[W * H * 3], diff[W * H * 3];

    (void)state;
    make_ref(&ref, 10.0);
    fill(img, 10);
    assert_int_equal(ref_metrics_compute(&ref, img, W + 1, H, NULL, &m), -EINVAL);
    assert_int_equal(ref_metrics_compute(&ref, NULL, W, H, NULL, &m), -EINVAL);
    assert_int_equal(ref_metrics_compute(&ref, img, W, H, NULL, NULL), -EINVAL);
    assert_int_equal(ref_diff_image(&ref, img, W, H - 1, 1, NULL, diff), -EINVAL);
    assert_int_equal(ref_diff_image(&ref, img, W, H, 1, NULL, NULL), -EINVAL);
    ref_image_free(&ref);
}

static void
test_metrics_csv_and_json(void **state)
{
    struct ref_image ref;
    struct ref_metrics m;
    uint8_t img[W * H * 3];
    char buf[2048];
    FILE *f;
    size_t n;

    (void)state;
    make_ref(&ref, 100.0);
    fill(img, 100);
    assert_int_equal(ref_metrics_compute(&ref, img, W, H, NULL, &m), 0);
    f = tmpfile();
    assert_non_null(f);
    ref_metrics_fprint_csv(f, &m);
    rewind(f);
    n = fread(buf, 1, sizeof(buf) - 1, f);
    buf[n] = 0;
    assert_string_equal(buf, "0.0000,0.0000,inf,0.0000,0.0000,0.0000");
    fclose(f);
    f = tmpfile();
    assert_non_null(f);
    ref_metrics_fprint_json(f, &m);
    rewind(f);
    n = fread(buf, 1, sizeof(buf) - 1, f);
    buf[n] = 0;
    assert_non_null(strstr(buf, "\"psnr\":{\"r\":null")); /* JSON has no infinity */
    assert_null(strstr(buf, "inf"));
    assert_non_null(strstr(buf, "\"seam_pairs\":4"));
    fclose(f);
    ref_image_free(&ref);
}

/* ---- PNG ---- */

static void
tmp_path(char *buf, size_t len, const char *name)
{
    const char *dir = getenv("TMPDIR");

    snprintf(buf, len, "%s/test_metrics_%ld_%s", dir ? dir : "/tmp", (long)getpid(), name);
}

static void
test_png_round_trip(void **state)
{
    enum { PW = 37, PH = 23 };
    uint8_t src[PW * PH * 3], *back = NULL;
    char path[512];
    int w = 0, h = 0;
    size_t k;

    (void)state;
    for (k = 0; k < sizeof(src); k++) {
        src[k] = (uint8_t)(k * 131u + (k >> 3));
    }
    tmp_path(path, sizeof(path), "rt.png");
    assert_int_equal(ref_png_write(path, src, PW, PH), 0);
    assert_int_equal(ref_png_read(path, &back, &w, &h, 4096), 0);
    assert_int_equal(w, PW);
    assert_int_equal(h, PH);
    assert_memory_equal(back, src, sizeof(src));
    free(back);
    /* A side above the caller's limit is refused before any allocation. */
    assert_int_equal(ref_png_read(path, &back, &w, &h, 30), -EFBIG);
    assert_null(back);
    unlink(path);
}

/* A grey PNG with alpha (written by libpng directly) reads back as RGB8. */
static void
test_png_read_converts_grey(void **state)
{
    png_image pi;
    uint8_t ga[8 * 2 * 2], *back = NULL;
    char path[512];
    int w, h, k;

    (void)state;
    for (k = 0; k < 16; k++) {
        ga[2 * k] = (uint8_t)(k * 16);
        ga[2 * k + 1] = 128;
    }
    memset(&pi, 0, sizeof(pi));
    pi.version = PNG_IMAGE_VERSION;
    pi.width = 8;
    pi.height = 2;
    pi.format = PNG_FORMAT_GA;
    tmp_path(path, sizeof(path), "grey.png");
    assert_true(png_image_write_to_file(&pi, path, 0, ga, 0, NULL) != 0);
    assert_int_equal(ref_png_read(path, &back, &w, &h, 4096), 0);
    assert_int_equal(w, 8);
    assert_int_equal(h, 2);
    for (k = 0; k < 16; k++) {
        assert_int_equal(back[3 * k], k * 16);
        assert_int_equal(back[3 * k + 1], k * 16);
        assert_int_equal(back[3 * k + 2], k * 16);
    }
    free(back);
    unlink(path);
}

static void
test_png_errors(void **state)
{
    uint8_t *back = (uint8_t *)&back, px[3] = {1, 2, 3};
    char path[512];
    int w, h;
    FILE *f;

    (void)state;
    tmp_path(path, sizeof(path), "missing.png");
    assert_int_equal(ref_png_read(path, &back, &w, &h, 4096), -ENOENT);
    assert_null(back);
    tmp_path(path, sizeof(path), "notpng.png");
    f = fopen(path, "wb");
    assert_non_null(f);
    fputs("this is not a png file at all", f);
    fclose(f);
    assert_int_equal(ref_png_read(path, &back, &w, &h, 4096), -EIO);
    /* A truncated PNG: the signature and part of the header only. */
    assert_int_equal(ref_png_write(path, px, 1, 1), 0);
    assert_int_equal(truncate(path, 20), 0);
    assert_int_equal(ref_png_read(path, &back, &w, &h, 4096), -EIO);
    assert_null(back);
    unlink(path);
    assert_int_equal(ref_png_write("/nonexistent-dir/x.png", px, 1, 1), -ENOENT);
    assert_int_equal(ref_png_write(path, px, 0, 1), -EINVAL);
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_metrics_known_values),
        cmocka_unit_test(test_metrics_identical_and_exact),
        cmocka_unit_test(test_metrics_over_4),
        cmocka_unit_test(test_metrics_peak_loss),
        cmocka_unit_test(test_metrics_seam),
        cmocka_unit_test(test_metrics_stray_and_diff_image),
        cmocka_unit_test(test_metrics_bad_args),
        cmocka_unit_test(test_metrics_csv_and_json),
        cmocka_unit_test(test_png_round_trip),
        cmocka_unit_test(test_png_read_converts_grey),
        cmocka_unit_test(test_png_errors),
    };

    return cmocka_run_group_tests(tests, NULL, NULL);
}
