/*
 * tests/ref/test_metrics.c - host tests of the metrics, the difference image and PNG I/O
 * (host-tools/ref/metrics.h, png_io.h). The images are crafted so every expected number is
 * worked out by hand in the comment next to it.
 */
#include <errno.h>
#include <math.h>
#include <png.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "host-tools/ref/metrics.h"
#include "host-tools/ref/png_io.h"
#include "tests/target/check.h"

#define W 4
#define H 4

/* A 4x4 reference, every pixel covered, value v in every channel (exact = v), owned by
 * triangle 0 on the left half (x < 2) and triangle 1 on the right half. */
static void
make_ref(struct ref_image *ref, double v)
{
    size_t p;

    if (!CHECK(ref_image_alloc(ref, W, H, REF_PLANES_ALL) == 0,
               "the reference image is allocated")) {
        exit(check_done()); /* every test below needs it */
    }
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

/* |got - want| <= tol; prints both when not (the CHECK line that follows names the check). */
static int
near(double got, double want, double tol)
{
    if (fabs(got - want) <= tol) {
        return 1;
    }
    printf("  got %.9f, want %.9f (tolerance %g)\n", got, want, tol);
    return 0;
}

/* One channel of one pixel off by 3: max 3; RMSE over all 48 samples sqrt(9/48);
 * red RMSE over 16 samples sqrt(9/16) = 0.75; 1 pixel of 16 over 1 level = 6.25 %. */
static void
test_metrics_known_values(void)
{
    struct ref_image ref;
    struct ref_metrics m;
    uint8_t img[W * H * 3];

    make_ref(&ref, 100.0);
    fill(img, 100);
    img[5 * 3 + 0] = 103;
    CHECK(ref_metrics_compute(&ref, img, W, H, NULL, &m) == 0,
          "metrics_known_values: ref_metrics_compute(&ref, img, W, H, NULL, &m) == 0");
    CHECK(m.pixels == 16, "metrics_known_values: m.pixels == 16");
    CHECK(near(m.max_err[0], 3.0, 0), "metrics_known_values: near(m.max_err[0], 3.0, 0)");
    CHECK(near(m.max_err[1], 0.0, 0), "metrics_known_values: near(m.max_err[1], 0.0, 0)");
    CHECK(near(m.max_err[3], 3.0, 0), "metrics_known_values: near(m.max_err[3], 3.0, 0)");
    CHECK(near(m.rmse[0], 0.75, 1e-12), "metrics_known_values: near(m.rmse[0], 0.75, 1e-12)");
    CHECK(near(m.rmse[3], sqrt(9.0 / 48.0), 1e-12),
          "metrics_known_values: near(m.rmse[3], sqrt(9.0 / 48.0), 1e-12)");
    CHECK(near(m.psnr[3], 20.0 * log10(255.0 / sqrt(9.0 / 48.0)), 1e-9),
          "metrics_known_values: near(m.psnr[3], 20.0 * log10(255.0 / sqrt(9.0 / 48.0)), 1e-9)");
    CHECK(isinf(m.psnr[1]) && m.psnr[1] > 0,
          "metrics_known_values: isinf(m.psnr[1]) && m.psnr[1] > 0");
    CHECK(near(m.pct_over_1[3], 6.25, 1e-12),
          "metrics_known_values: near(m.pct_over_1[3], 6.25, 1e-12)");
    CHECK(near(m.pct_over_1[1], 0.0, 0), "metrics_known_values: near(m.pct_over_1[1], 0.0, 0)");
    CHECK(near(m.pct_over_4[3], 0.0, 0), "metrics_known_values: near(m.pct_over_4[3], 0.0, 0)");
    /* Red overshoots its peak (100 - 103 = -3), green and blue lose 0: the max is 0. */
    CHECK(near(m.peak_loss, 0.0, 0), "metrics_known_values: near(m.peak_loss, 0.0, 0)");
    CHECK(m.stray_px == 0, "metrics_known_values: m.stray_px == 0");
    ref_image_free(&ref);
}

/* Identical images: RMSE 0, PSNR +inf; against the exact 100.4 every sample is 0.4 off. */
static void
test_metrics_identical_and_exact(void)
{
    struct ref_image ref;
    struct ref_metrics m;
    struct ref_metrics_opts o = {1, {0, 0, 0}};
    uint8_t img[W * H * 3];

    make_ref(&ref, 100.4);
    fill(img, 100);
    CHECK(ref_metrics_compute(&ref, img, W, H, &o, &m) == 0,
          "metrics_identical_and_exact: ref_metrics_compute(&ref, img, W, H, &o, &m) == 0");
    CHECK(near(m.max_err[3], 0.0, 0), "metrics_identical_and_exact: near(m.max_err[3], 0.0, 0)");
    CHECK(near(m.rmse[3], 0.0, 0), "metrics_identical_and_exact: near(m.rmse[3], 0.0, 0)");
    CHECK(isinf(m.psnr[3]), "metrics_identical_and_exact: isinf(m.psnr[3])");
    CHECK(ref_metrics_compute(&ref, img, W, H, NULL, &m) == 0,
          "metrics_identical_and_exact: ref_metrics_compute(&ref, img, W, H, NULL, &m) == 0");
    CHECK(near(m.max_err[3], 0.4, 1e-12),
          "metrics_identical_and_exact: near(m.max_err[3], 0.4, 1e-12)");
    CHECK(near(m.rmse[3], 0.4, 1e-12), "metrics_identical_and_exact: near(m.rmse[3], 0.4, 1e-12)");
    CHECK(near(m.peak_loss, 0.4, 1e-12),
          "metrics_identical_and_exact: near(m.peak_loss, 0.4, 1e-12)");
    /* A constant error has no jump across the seam between the two halves. */
    CHECK(near(m.seam_err, 0.0, 1e-12),
          "metrics_identical_and_exact: near(m.seam_err, 0.0, 1e-12)");
    /* rows 0..3, between x = 1 and x = 2 */
    CHECK(m.seam_pairs == 4, "metrics_identical_and_exact: m.seam_pairs == 4");
    ref_image_free(&ref);
}

/* Five pixels 5 levels off in blue: > 4 levels in 5 of 16 pixels = 31.25 %. */
static void
test_metrics_over_4(void)
{
    struct ref_image ref;
    struct ref_metrics m;
    uint8_t img[W * H * 3];
    int k;

    make_ref(&ref, 50.0);
    fill(img, 50);
    for (k = 0; k < 5; k++) {
        img[k * 3 + 2] = 45;
    }
    img[15 * 3 + 1] = 52; /* a sixth pixel 2 off in green: over 1, not over 4 */
    CHECK(ref_metrics_compute(&ref, img, W, H, NULL, &m) == 0,
          "metrics_over_4: ref_metrics_compute(&ref, img, W, H, NULL, &m) == 0");
    CHECK(near(m.pct_over_4[3], 31.25, 1e-12),
          "metrics_over_4: near(m.pct_over_4[3], 31.25, 1e-12)");
    CHECK(near(m.pct_over_4[2], 31.25, 1e-12),
          "metrics_over_4: near(m.pct_over_4[2], 31.25, 1e-12)");
    CHECK(near(m.pct_over_1[3], 37.5, 1e-12), "metrics_over_4: near(m.pct_over_1[3], 37.5, 1e-12)");
    CHECK(near(m.max_err[2], 5.0, 0), "metrics_over_4: near(m.max_err[2], 5.0, 0)");
    ref_image_free(&ref);
}

/* A highlight of 250 at pixel (1, 1) in the reference; the image peaks at 200 at (3, 2):
 * peak_loss 50, position error sqrt(2^2 + 1^2). Per triangle: triangle 0 loses 250 - 100 = 150
 * (the image has no peak there), triangle 1 gains 100: the worst is 150. */
static void
test_metrics_peak_loss(void)
{
    struct ref_image ref;
    struct ref_metrics m;
    uint8_t img[W * H * 3];
    int c;

    make_ref(&ref, 100.0);
    fill(img, 100);
    for (c = 0; c < 3; c++) {
        ref.exact[(1 * W + 1) * 3 + c] = 250.0;
        ref.rgb[(1 * W + 1) * 3 + c] = 250;
        img[(2 * W + 3) * 3 + c] = 200;
    }
    CHECK(ref_metrics_compute(&ref, img, W, H, NULL, &m) == 0,
          "metrics_peak_loss: ref_metrics_compute(&ref, img, W, H, NULL, &m) == 0");
    CHECK(near(m.peak_loss, 50.0, 1e-12), "metrics_peak_loss: near(m.peak_loss, 50.0, 1e-12)");
    CHECK(near(m.peak_pos_err, sqrt(5.0), 1e-12),
          "metrics_peak_loss: near(m.peak_pos_err, sqrt(5.0), 1e-12)");
    CHECK(near(m.peak_loss_tri, 150.0, 1e-12),
          "metrics_peak_loss: near(m.peak_loss_tri, 150.0, 1e-12)");
    ref_image_free(&ref);
}

/* Error +2 on the left triangle only: the error jumps by 2 across the seam; an error of 2
 * within one triangle (a vertical step at x = 0|1) is not a seam. */
static void
test_metrics_seam(void)
{
    struct ref_image ref;
    struct ref_metrics m;
    uint8_t img[W * H * 3];
    int x, y, c;

    make_ref(&ref, 100.0);
    fill(img, 100);
    for (y = 0; y < H; y++) {
        for (x = 0; x < 2; x++) {
            for (c = 0; c < 3; c++) {
                img[(y * W + x) * 3 + c] = 102;
            }
        }
    }
    CHECK(ref_metrics_compute(&ref, img, W, H, NULL, &m) == 0,
          "metrics_seam: ref_metrics_compute(&ref, img, W, H, NULL, &m) == 0");
    CHECK(near(m.seam_err, 2.0, 1e-12), "metrics_seam: near(m.seam_err, 2.0, 1e-12)");
    CHECK(near(m.inner_jump, 0.0, 1e-12), "metrics_seam: near(m.inner_jump, 0.0, 1e-12)");
    fill(img, 100);
    for (y = 0; y < H; y++) {
        img[(y * W + 0) * 3 + 1] = 102;
    }
    CHECK(ref_metrics_compute(&ref, img, W, H, NULL, &m) == 0,
          "metrics_seam: ref_metrics_compute(&ref, img, W, H, NULL, &m) == 0");
    CHECK(near(m.seam_err, 0.0, 1e-12), "metrics_seam: near(m.seam_err, 0.0, 1e-12)");
    CHECK(near(m.inner_jump, 2.0, 1e-12), "metrics_seam: near(m.inner_jump, 2.0, 1e-12)");
    CHECK(near(m.max_err[3], 2.0, 0), "metrics_seam: near(m.max_err[3], 2.0, 0)");
    /* Without a triangle-id plane the seam error is undefined (NAN), not 0. */
    free(ref.tri_id);
    ref.tri_id = NULL;
    CHECK(ref_metrics_compute(&ref, img, W, H, NULL, &m) == 0,
          "metrics_seam: ref_metrics_compute(&ref, img, W, H, NULL, &m) == 0");
    CHECK(isnan(m.seam_err), "metrics_seam: isnan(m.seam_err)");
    CHECK(isnan(m.inner_jump), "metrics_seam: isnan(m.inner_jump)");
    CHECK(isnan(m.peak_loss_tri), "metrics_seam: isnan(m.peak_loss_tri)");
    ref_image_free(&ref);
}

/* Uncovered pixels are not compared, but a non-background one counts as stray and is magenta in
 * the difference image; covered pixels show gain * |diff|, saturating at 255. */
static void
test_metrics_stray_and_diff_image(void)
{
    struct ref_image ref;
    struct ref_metrics m;
    uint8_t img[W * H * 3], diff[W * H * 3];
    int c;

    make_ref(&ref, 100.0);
    ref.mask[0] = 0;
    ref.mask[1] = 0;
    fill(img, 100);
    img[0 * 3] = 0;
    img[0 * 3 + 1] = 0;
    img[0 * 3 + 2] = 0; /* pixel 0 is background: not stray */
    img[5 * 3 + 0] = 103;
    img[6 * 3 + 1] = 0; /* 100 off: 100 * 16 saturates */
    CHECK(ref_metrics_compute(&ref, img, W, H, NULL, &m) == 0,
          "metrics_stray_and_diff_image: ref_metrics_compute(&ref, img, W, H, NULL, &m) == 0");
    CHECK(m.pixels == 14, "metrics_stray_and_diff_image: m.pixels == 14");
    /* pixel 1 is uncovered and 100, 100, 100 */
    CHECK(m.stray_px == 1, "metrics_stray_and_diff_image: m.stray_px == 1");
    CHECK(ref_diff_image(&ref, img, W, H, 16, NULL, diff) == 0,
          "metrics_stray_and_diff_image: ref_diff_image(&ref, img, W, H, 16, NULL, diff) == 0");
    for (c = 0; c < 3; c++) {
        CHECK(diff[0 * 3 + c] == 0, "metrics_stray_and_diff_image: diff[0 * 3 + c] == 0");
    }
    CHECK(diff[1 * 3 + 0] == 255, "metrics_stray_and_diff_image: diff[1 * 3 + 0] == 255");
    CHECK(diff[1 * 3 + 1] == 0, "metrics_stray_and_diff_image: diff[1 * 3 + 1] == 0");
    CHECK(diff[1 * 3 + 2] == 255, "metrics_stray_and_diff_image: diff[1 * 3 + 2] == 255");
    CHECK(diff[5 * 3 + 0] == 48, "metrics_stray_and_diff_image: diff[5 * 3 + 0] == 48");
    CHECK(diff[5 * 3 + 1] == 0, "metrics_stray_and_diff_image: diff[5 * 3 + 1] == 0");
    CHECK(diff[6 * 3 + 1] == 255, "metrics_stray_and_diff_image: diff[6 * 3 + 1] == 255");
    CHECK(diff[7 * 3 + 2] == 0, "metrics_stray_and_diff_image: diff[7 * 3 + 2] == 0");
    ref_image_free(&ref);
}

static void
test_metrics_bad_args(void)
{
    struct ref_image ref;
    struct ref_metrics m;
    uint8_t img[W * H * 3], diff[W * H * 3];

    make_ref(&ref, 10.0);
    fill(img, 10);
    CHECK(ref_metrics_compute(&ref, img, W + 1, H, NULL, &m) == -EINVAL,
          "metrics_bad_args: ref_metrics_compute(&ref, img, W + 1, H, NULL, &m) == -EINVAL");
    CHECK(ref_metrics_compute(&ref, NULL, W, H, NULL, &m) == -EINVAL,
          "metrics_bad_args: ref_metrics_compute(&ref, NULL, W, H, NULL, &m) == -EINVAL");
    CHECK(ref_metrics_compute(&ref, img, W, H, NULL, NULL) == -EINVAL,
          "metrics_bad_args: ref_metrics_compute(&ref, img, W, H, NULL, NULL) == -EINVAL");
    CHECK(ref_diff_image(&ref, img, W, H - 1, 1, NULL, diff) == -EINVAL,
          "metrics_bad_args: ref_diff_image(&ref, img, W, H - 1, 1, NULL, diff) == -EINVAL");
    CHECK(ref_diff_image(&ref, img, W, H, 1, NULL, NULL) == -EINVAL,
          "metrics_bad_args: ref_diff_image(&ref, img, W, H, 1, NULL, NULL) == -EINVAL");
    ref_image_free(&ref);
}

static void
test_metrics_csv_and_json(void)
{
    struct ref_image ref;
    struct ref_metrics m;
    uint8_t img[W * H * 3];
    char buf[2048];
    FILE *f;
    size_t n;

    make_ref(&ref, 100.0);
    fill(img, 100);
    CHECK(ref_metrics_compute(&ref, img, W, H, NULL, &m) == 0,
          "metrics_csv_and_json: ref_metrics_compute(&ref, img, W, H, NULL, &m) == 0");
    f = tmpfile();
    if (!CHECK(f != NULL, "metrics_csv_and_json: f != NULL")) {
        return;
    }
    ref_metrics_fprint_csv(f, &m);
    rewind(f);
    n = fread(buf, 1, sizeof(buf) - 1, f);
    buf[n] = 0;
    CHECK(strcmp(buf, "0.0000,0.0000,inf,0.0000,0.0000,0.0000") == 0,
          "metrics_csv_and_json: the CSV row of identical images (%s)", buf);
    fclose(f);
    f = tmpfile();
    if (!CHECK(f != NULL, "metrics_csv_and_json: f != NULL")) {
        return;
    }
    ref_metrics_fprint_json(f, &m);
    rewind(f);
    n = fread(buf, 1, sizeof(buf) - 1, f);
    buf[n] = 0;
    CHECK(strstr(buf, "\"psnr\":{\"r\":null") != NULL,
          "metrics_csv_and_json: the JSON has \"psnr\":{\"r\":null (JSON has no infinity)");
    CHECK(strstr(buf, "inf") == NULL, "metrics_csv_and_json: the JSON has no \"inf\"");
    CHECK(strstr(buf, "\"seam_pairs\":4") != NULL,
          "metrics_csv_and_json: the JSON has \"seam_pairs\":4");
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
test_png_round_trip(void)
{
    enum { PW = 37, PH = 23 };
    uint8_t src[PW * PH * 3], *back = NULL;
    char path[512];
    int w = 0, h = 0;
    size_t k;

    for (k = 0; k < sizeof(src); k++) {
        src[k] = (uint8_t)(k * 131u + (k >> 3));
    }
    tmp_path(path, sizeof(path), "rt.png");
    CHECK(ref_png_write(path, src, PW, PH) == 0,
          "png_round_trip: ref_png_write(path, src, PW, PH) == 0");
    if (!CHECK(ref_png_read(path, &back, &w, &h, 4096) == 0,
               "png_round_trip: ref_png_read(path, &back, &w, &h, 4096) == 0")) {
        return;
    }
    CHECK(w == PW, "png_round_trip: w == PW");
    CHECK(h == PH, "png_round_trip: h == PH");
    CHECK(memcmp(back, src, sizeof(src)) == 0,
          "png_round_trip: memcmp(back, src, sizeof(src)) == 0");
    free(back);
    /* A side above the caller's limit is refused before any allocation. */
    CHECK(ref_png_read(path, &back, &w, &h, 30) == -EFBIG,
          "png_round_trip: ref_png_read(path, &back, &w, &h, 30) == -EFBIG");
    CHECK(back == NULL, "png_round_trip: back == NULL");
    unlink(path);
}

/* A grey PNG with alpha (written by libpng directly) reads back as RGB8. */
static void
test_png_read_converts_grey(void)
{
    png_image pi;
    uint8_t ga[8 * 2 * 2], *back = NULL;
    char path[512];
    int w, h, k, bad = 0;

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
    CHECK(png_image_write_to_file(&pi, path, 0, ga, 0, NULL) != 0,
          "png_read_converts_grey: png_image_write_to_file(&pi, path, 0, ga, 0, NULL) != 0");
    if (!CHECK(ref_png_read(path, &back, &w, &h, 4096) == 0,
               "png_read_converts_grey: ref_png_read(path, &back, &w, &h, 4096) == 0")) {
        return;
    }
    CHECK(w == 8, "png_read_converts_grey: w == 8");
    CHECK(h == 2, "png_read_converts_grey: h == 2");
    for (k = 0; k < 16; k++) {
        bad += back[3 * k] != k * 16 || back[3 * k + 1] != k * 16 || back[3 * k + 2] != k * 16;
    }
    CHECK(bad == 0,
          "png_read_converts_grey: all 16 pixels read back as RGB (k * 16) x 3 (%d differ)",
          bad);
    free(back);
    unlink(path);
}

static void
test_png_errors(void)
{
    uint8_t *back = (uint8_t *)&back, px[3] = {1, 2, 3};
    char path[512];
    int w, h;
    FILE *f;

    tmp_path(path, sizeof(path), "missing.png");
    CHECK(ref_png_read(path, &back, &w, &h, 4096) == -ENOENT,
          "png_errors: ref_png_read(path, &back, &w, &h, 4096) == -ENOENT");
    CHECK(back == NULL, "png_errors: back == NULL");
    tmp_path(path, sizeof(path), "notpng.png");
    f = fopen(path, "wb");
    if (!CHECK(f != NULL, "png_errors: f != NULL")) {
        return;
    }
    fputs("this is not a png file at all", f);
    fclose(f);
    CHECK(ref_png_read(path, &back, &w, &h, 4096) == -EIO,
          "png_errors: ref_png_read(path, &back, &w, &h, 4096) == -EIO");
    /* A truncated PNG: the signature and part of the header only. */
    CHECK(ref_png_write(path, px, 1, 1) == 0, "png_errors: ref_png_write(path, px, 1, 1) == 0");
    CHECK(truncate(path, 20) == 0, "png_errors: truncate(path, 20) == 0");
    CHECK(ref_png_read(path, &back, &w, &h, 4096) == -EIO,
          "png_errors: ref_png_read(path, &back, &w, &h, 4096) == -EIO");
    CHECK(back == NULL, "png_errors: back == NULL");
    unlink(path);
    CHECK(ref_png_write("/nonexistent-dir/x.png", px, 1, 1) == -ENOENT,
          "png_errors: ref_png_write(\"/nonexistent-dir/x.png\", px, 1, 1) == -ENOENT");
    CHECK(ref_png_write(path, px, 0, 1) == -EINVAL,
          "png_errors: ref_png_write(path, px, 0, 1) == -EINVAL");
}

int
main(void)
{
    test_metrics_known_values();
    test_metrics_identical_and_exact();
    test_metrics_over_4();
    test_metrics_peak_loss();
    test_metrics_seam();
    test_metrics_stray_and_diff_image();
    test_metrics_bad_args();
    test_metrics_csv_and_json();
    test_png_round_trip();
    test_png_read_converts_grey();
    test_png_errors();
    return check_done();
}
