/*
 * host-tools/ref/metrics.c - error metrics and the difference image (definitions in metrics.h).
 */
#include "host-tools/ref/metrics.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

static const struct ref_metrics_opts default_opts = {0, {0, 0, 0}};

static int
covered(const struct ref_image *ref, size_t px)
{
    return ref->mask == NULL || ref->mask[px] != 0;
}

/* Reference value of channel c at pixel px, as chosen by opts. */
static double
ref_value(const struct ref_image *ref, const struct ref_metrics_opts *o, size_t px, int c)
{
    if (ref->exact != NULL && !o->against_rounded) {
        return ref->exact[px * 3 + (size_t)c];
    }
    return ref->rgb[px * 3 + (size_t)c];
}

static int
args_valid(const struct ref_image *ref, const uint8_t *img, int width, int height)
{
    return ref != NULL && ref->rgb != NULL && img != NULL && width == ref->width &&
           height == ref->height && width > 0 && height > 0;
}

static int
is_background(const uint8_t *p, const struct ref_metrics_opts *o)
{
    return p[0] == o->background[0] && p[1] == o->background[1] && p[2] == o->background[2];
}

/* Brightness used for the argmax: R + G + B. */
static double
brightness3(const double v[3])
{
    return v[0] + v[1] + v[2];
}

/* Largest |e_c(p) - e_c(q)| over channels. */
static double
error_jump(const struct ref_image *ref, const struct ref_metrics_opts *o, const uint8_t *img,
           size_t p, size_t q)
{
    double worst = 0.0;
    int c;

    for (c = 0; c < 3; c++) {
        double ep = img[p * 3 + (size_t)c] - ref_value(ref, o, p, c);
        double eq = img[q * 3 + (size_t)c] - ref_value(ref, o, q, c);
        double d = fabs(ep - eq);

        if (d > worst) {
            worst = d;
        }
    }
    return worst;
}

static void
seams(const struct ref_image *ref, const struct ref_metrics_opts *o, const uint8_t *img,
      struct ref_metrics *m)
{
    int w = ref->width, h = ref->height, i, j;

    if (ref->tri_id == NULL) {
        m->seam_err = NAN;
        m->inner_jump = NAN;
        return;
    }
    for (j = 0; j < h; j++) {
        for (i = 0; i < w; i++) {
            size_t p = (size_t)j * (size_t)w + (size_t)i;
            size_t nb[2];
            int k, count = 0;

            if (!covered(ref, p) || ref->tri_id[p] < 0) {
                continue;
            }
            if (i + 1 < w) {
                nb[count++] = p + 1;
            }
            if (j + 1 < h) {
                nb[count++] = p + (size_t)w;
            }
            for (k = 0; k < count; k++) {
                size_t q = nb[k];
                double d;

                if (!covered(ref, q) || ref->tri_id[q] < 0) {
                    continue;
                }
                d = error_jump(ref, o, img, p, q);
                if (ref->tri_id[q] == ref->tri_id[p]) {
                    m->inner_jump = fmax(m->inner_jump, d);
                    continue;
                }
                m->seam_pairs++;
                if (d > m->seam_err) {
                    m->seam_err = d;
                }
            }
        }
    }
}

/* Per-triangle peak loss: max over triangles and channels of max ref - max img. */
static int
peak_loss_per_tri(const struct ref_image *ref, const struct ref_metrics_opts *o,
                  const uint8_t *img, struct ref_metrics *m)
{
    size_t px = (size_t)ref->width * (size_t)ref->height, p;
    int32_t n_tri = -1;
    double *peaks; /* per triangle: ref R, G, B then img R, G, B */
    int c;

    m->peak_loss_tri = NAN;
    if (ref->tri_id == NULL) {
        return 0;
    }
    for (p = 0; p < px; p++) {
        if (covered(ref, p) && ref->tri_id[p] > n_tri) {
            n_tri = ref->tri_id[p];
        }
    }
    if (n_tri < 0) {
        return 0;
    }
    n_tri++;
    peaks = malloc((size_t)n_tri * 6 * sizeof(*peaks));
    if (peaks == NULL) {
        return -ENOMEM;
    }
    for (p = 0; p < (size_t)n_tri * 6; p++) {
        peaks[p] = -INFINITY;
    }
    for (p = 0; p < px; p++) {
        double *pk;

        if (!covered(ref, p) || ref->tri_id[p] < 0) {
            continue;
        }
        pk = &peaks[(size_t)ref->tri_id[p] * 6];
        for (c = 0; c < 3; c++) {
            double r = ref_value(ref, o, p, c);
            double v = img[p * 3 + (size_t)c];

            pk[c] = r > pk[c] ? r : pk[c];
            pk[3 + c] = v > pk[3 + c] ? v : pk[3 + c];
        }
    }
    for (p = 0; p < (size_t)n_tri; p++) {
        for (c = 0; c < 3; c++) {
            double loss = peaks[p * 6 + (size_t)c] - peaks[p * 6 + 3 + (size_t)c];

            if (isfinite(loss) && (isnan(m->peak_loss_tri) || loss > m->peak_loss_tri)) {
                m->peak_loss_tri = loss;
            }
        }
    }
    free(peaks);
    return 0;
}

int
ref_metrics_compute(const struct ref_image *ref, const uint8_t *img, int width, int height,
                    const struct ref_metrics_opts *opts, struct ref_metrics *m)
{
    const struct ref_metrics_opts *o = opts != NULL ? opts : &default_opts;
    size_t px, p;
    double sum2[4] = {0, 0, 0, 0}, over1[4] = {0, 0, 0, 0}, over4[4] = {0, 0, 0, 0};
    double ref_max[3] = {-INFINITY, -INFINITY, -INFINITY};
    double img_max[3] = {-INFINITY, -INFINITY, -INFINITY};
    double ref_best = -INFINITY, img_best = -INFINITY;
    size_t ref_arg = 0, img_arg = 0;
    int c;

    if (m == NULL || !args_valid(ref, img, width, height)) {
        return -EINVAL;
    }
    memset(m, 0, sizeof(*m));
    px = (size_t)width * (size_t)height;
    for (p = 0; p < px; p++) {
        double rv[3], iv[3];
        int any1 = 0, any4 = 0;

        if (!covered(ref, p)) {
            if (!is_background(&img[p * 3], o)) {
                m->stray_px++;
            }
            continue;
        }
        m->pixels++;
        for (c = 0; c < 3; c++) {
            double e;

            rv[c] = ref_value(ref, o, p, c);
            iv[c] = img[p * 3 + (size_t)c];
            e = fabs(iv[c] - rv[c]);
            m->max_err[c] = e > m->max_err[c] ? e : m->max_err[c];
            sum2[c] += e * e;
            over1[c] += e > 1.0;
            over4[c] += e > 4.0;
            any1 |= e > 1.0;
            any4 |= e > 4.0;
            ref_max[c] = rv[c] > ref_max[c] ? rv[c] : ref_max[c];
            img_max[c] = iv[c] > img_max[c] ? iv[c] : img_max[c];
        }
        over1[3] += any1;
        over4[3] += any4;
        if (brightness3(rv) > ref_best) {
            ref_best = brightness3(rv);
            ref_arg = p;
        }
        if (brightness3(iv) > img_best) {
            img_best = brightness3(iv);
            img_arg = p;
        }
    }
    for (c = 0; c < 3; c++) {
        m->max_err[3] = m->max_err[c] > m->max_err[3] ? m->max_err[c] : m->max_err[3];
        sum2[3] += sum2[c];
    }
    for (c = 0; c < 4; c++) {
        double n = (double)m->pixels * (c == 3 ? 3.0 : 1.0);

        m->rmse[c] = m->pixels > 0 ? sqrt(sum2[c] / n) : 0.0;
        m->psnr[c] = m->rmse[c] > 0.0 ? 20.0 * log10(255.0 / m->rmse[c]) : INFINITY;
        m->pct_over_1[c] = m->pixels > 0 ? 100.0 * over1[c] / (double)m->pixels : 0.0;
        m->pct_over_4[c] = m->pixels > 0 ? 100.0 * over4[c] / (double)m->pixels : 0.0;
    }
    if (m->pixels > 0) {
        double dx, dy;

        m->peak_loss = -INFINITY;
        for (c = 0; c < 3; c++) {
            double loss = ref_max[c] - img_max[c];

            m->peak_loss = loss > m->peak_loss ? loss : m->peak_loss;
        }
        dx = (double)(ref_arg % (size_t)width) - (double)(img_arg % (size_t)width);
        dy = (double)(ref_arg / (size_t)width) - (double)(img_arg / (size_t)width);
        m->peak_pos_err = sqrt(dx * dx + dy * dy);
    }
    seams(ref, o, img, m);
    return peak_loss_per_tri(ref, o, img, m);
}

int
ref_diff_image(const struct ref_image *ref, const uint8_t *img, int width, int height,
               unsigned gain, const struct ref_metrics_opts *opts, uint8_t *out)
{
    const struct ref_metrics_opts *o = opts != NULL ? opts : &default_opts;
    size_t px, p;
    int c;

    if (out == NULL || !args_valid(ref, img, width, height)) {
        return -EINVAL;
    }
    px = (size_t)width * (size_t)height;
    for (p = 0; p < px; p++) {
        uint8_t *d = &out[p * 3];

        if (!covered(ref, p)) {
            int stray = !is_background(&img[p * 3], o);

            d[0] = stray ? 255 : 0;
            d[1] = 0;
            d[2] = stray ? 255 : 0;
            continue;
        }
        for (c = 0; c < 3; c++) {
            int e = abs((int)img[p * 3 + (size_t)c] - (int)ref->rgb[p * 3 + (size_t)c]);
            unsigned long v = (unsigned long)e * gain;

            d[c] = v > 255 ? 255 : (uint8_t)v;
        }
    }
    return 0;
}

/* printf of a double that may be infinite or NaN, in a form the CSV/JSON readers accept.
 * JSON has no infinity: there both are null (a perfect match's PSNR, metrics.h). */
static void
put_num(FILE *f, double v, int json)
{
    if (isnan(v)) {
        fputs(json ? "null" : "nan", f);
    } else if (isinf(v)) {
        fputs(json ? "null" : (v > 0 ? "inf" : "-inf"), f);
    } else {
        fprintf(f, "%.4f", v);
    }
}

void
ref_metrics_fprint(FILE *f, const struct ref_metrics *m)
{
    fprintf(f, "pixels %llu max_err ", (unsigned long long)m->pixels);
    put_num(f, m->max_err[3], 0);
    fputs(" rmse ", f);
    put_num(f, m->rmse[3], 0);
    fputs(" psnr ", f);
    put_num(f, m->psnr[3], 0);
    fputs(" dB >1: ", f);
    put_num(f, m->pct_over_1[3], 0);
    fputs("% >4: ", f);
    put_num(f, m->pct_over_4[3], 0);
    fputs("% peak_loss ", f);
    put_num(f, m->peak_loss, 0);
    fputs(" seam_err ", f);
    put_num(f, m->seam_err, 0);
    fprintf(f, " stray_px %llu", (unsigned long long)m->stray_px);
}

void
ref_metrics_fprint_csv(FILE *f, const struct ref_metrics *m)
{
    const double v[6] = {m->max_err[3], m->rmse[3],      m->psnr[3],
                         m->pct_over_1[3], m->peak_loss, m->seam_err};
    int k;

    for (k = 0; k < 6; k++) {
        if (k > 0) {
            fputc(',', f);
        }
        put_num(f, v[k], 0);
    }
}

void
ref_metrics_fprint_json(FILE *f, const struct ref_metrics *m)
{
    static const char *const chan[4] = {"r", "g", "b", "all"};
    const struct {
        const char *name;
        const double *v;
    } arrays[5] = {{"max_err", m->max_err},
                   {"rmse", m->rmse},
                   {"psnr", m->psnr},
                   {"pct_over_1", m->pct_over_1},
                   {"pct_over_4", m->pct_over_4}};
    int a, c;

    fprintf(f, "{\"pixels\":%llu", (unsigned long long)m->pixels);
    for (a = 0; a < 5; a++) {
        fprintf(f, ",\"%s\":{", arrays[a].name);
        for (c = 0; c < 4; c++) {
            fprintf(f, "%s\"%s\":", c ? "," : "", chan[c]);
            put_num(f, arrays[a].v[c], 1);
        }
        fputc('}', f);
    }
    fputs(",\"peak_loss\":", f);
    put_num(f, m->peak_loss, 1);
    fputs(",\"peak_loss_tri\":", f);
    put_num(f, m->peak_loss_tri, 1);
    fputs(",\"peak_pos_err\":", f);
    put_num(f, m->peak_pos_err, 1);
    fputs(",\"seam_err\":", f);
    put_num(f, m->seam_err, 1);
    fprintf(f, ",\"seam_pairs\":%llu,\"stray_px\":%llu}", (unsigned long long)m->seam_pairs,
            (unsigned long long)m->stray_px);
}
