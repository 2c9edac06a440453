/*
 * host-tools/ref/metrics.h - error metrics of an 8-bit image against the reference (host only).
 *
 * Owns the definitions of every accuracy number the project reports (docs/METHODS.md §15). All are
 * in 8-bit levels, per channel R, G, B, over the pixels the reference covers (ref.mask; every
 * pixel when the reference has no mask, e.g. one loaded from a PNG). The per-pixel error is
 *   e_c = img_c - ref_c
 * where ref_c is ref.exact (the unrounded double value) when present and opts.against_rounded
 * is 0, else the reference's 8-bit value. Against the exact value a perfectly rounded device
 * scores max_err <= 0.5; against the rounded one, 0.
 *
 *   max_err      max |e_c|
 *   rmse         sqrt(mean e_c^2); psnr = 20 log10(255 / rmse), +INFINITY when rmse == 0
 *   pct_over_1   percent of pixels with |e_c| > 1 (pct_over_4: > 4)
 *   The index [3] of each array is over all channels: max over channels, RMSE over all
 *   3 * pixels samples, percent of pixels where ANY channel exceeds the threshold.
 *
 *   peak_loss    max over channels of (max ref_c - max img_c) over the covered pixels: how
 *                much of the brightest highlight the method lost (Gouraud's failure mode).
 *                Signed: negative when the image overshoots the reference peak.
 *   peak_loss_tri  the same taken per triangle (pixels grouped by ref.tri_id), maximum over
 *                triangles; NAN when the reference has no tri_id plane.
 *   peak_pos_err distance in pixels between the argmax of ref and of img, where a pixel's
 *                brightness is R + G + B and ties go to the first pixel in raster order.
 *   seam_err     max over channels and over every pair of 4-adjacent covered pixels owned by
 *                different triangles (ref.tri_id) of |e_c(p) - e_c(q)|: a jump in ERROR across a
 *                triangle boundary that the reference does not have (recurrence end
 *                mismatch, non-matching highlight splits). The true image gradient cancels, so
 *                a smooth method scores about its local error, a cracked one its jump.
 *                seam_pairs counts the pairs; seam_err is 0 when there are none and NAN without
 *                tri_id.
 *   inner_jump   the same jump over pairs owned by the SAME triangle: what the method's own
 *                error does between neighbours (8-bit rounding alone gives up to 1.0), so
 *                seam_err - inner_jump is what a boundary adds; NAN without tri_id.
 *   stray_px     pixels the reference does NOT cover whose image colour differs from the
 *                background (coverage disagreements); 0 without a mask.
 */
#ifndef HOST_TOOLS_REF_METRICS_H
#define HOST_TOOLS_REF_METRICS_H

#include <stdint.h>
#include <stdio.h>

#include "host-tools/ref/ref.h"

struct ref_metrics {
    uint64_t pixels;       /* covered pixels compared */
    double max_err[4];     /* R, G, B, all */
    double rmse[4];
    double psnr[4];
    double pct_over_1[4];
    double pct_over_4[4];
    double peak_loss;
    double peak_loss_tri;
    double peak_pos_err;
    double seam_err;
    double inner_jump;
    uint64_t seam_pairs;
    uint64_t stray_px;
};

struct ref_metrics_opts {
    int against_rounded;   /* 1: compare with ref.rgb even when ref.exact exists */
    uint8_t background[3]; /* for stray_px */
};

/* Compare img (width * height * 3 bytes, same layout as ref.rgb) with ref.
 * opts may be NULL (exact reference, black background).
 * Return 0, -EINVAL (NULL planes, size mismatch). */
int ref_metrics_compute(const struct ref_image *ref, const uint8_t *img, int width, int height,
                        const struct ref_metrics_opts *opts, struct ref_metrics *m);

/* Difference image into out (width * height * 3 bytes): at covered pixels
 * min(255, gain * |img_c - ref.rgb_c|) per channel (against the ROUNDED reference, so a
 * perfect match is black); pixels the reference does not cover are black, except stray
 * pixels (image differs from background), which are magenta (255, 0, 255).
 * opts may be NULL. Return 0, -EINVAL. */
int ref_diff_image(const struct ref_image *ref, const uint8_t *img, int width, int height,
                   unsigned gain, const struct ref_metrics_opts *opts, uint8_t *out);

/* One human-readable line (no newline) summarizing m, e.g. for `tristream render`. */
void ref_metrics_fprint(FILE *f, const struct ref_metrics *m);

/* The bench's CSV error columns, in order: max_err,rmse,psnr,pct_over_1,peak_loss,seam_err
 * (the [3] entries; psnr "inf" when infinite; no leading or trailing comma). */
void ref_metrics_fprint_csv(FILE *f, const struct ref_metrics *m);

/* JSON object with every field (no newline). JSON has no infinity or NaN: an infinite PSNR
 * (rmse 0, a perfect match) and any NaN are written as null. */
void ref_metrics_fprint_json(FILE *f, const struct ref_metrics *m);

#endif /* HOST_TOOLS_REF_METRICS_H */
