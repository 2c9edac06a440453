/*
 * host-tools/bench/report.c - results.csv, report.md, stability.md and the Pareto plot input
 * (see report.h). Everything here is derived from the rows; no number is typed in except the
 * stated bounds of the hard cases and the paper's claims, each next to its source.
 */
#include "host-tools/bench/report.h"

#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "host-tools/tristream/tool.h"

#define CSV_HEADER                                                                                \
    "scene,method,n,width,height,triangles,pixels,cpu_instr,cpu_instr_per_px,"                    \
    "setup_instr_per_tri,raster_cycles,frame_cycles,max_err,rmse,psnr,pct_over_1,peak_loss,"      \
    "seam_err"

static const char *const mode_names[4] = {"serial", "evenodd", "sierpinski", "mode3"};

/* The classic anchors of issue 7 (the rest are the paper's methods). */
static const char *const baselines[] = {"flat",          "gouraud",    "gouraud-sw",   "phong",
                                        "bishop-weimer", "phong+lyon", "phong+schlick"};

/* Phong-class methods: per-pixel (or bounded adaptive) evaluation, held to 1 level. */
static const char *const phong_class[] = {"phong", "phong+exact", "slerp", "bisection",
                                          "segments", "adaptive"};

#define COUNT(a) (sizeof(a) / sizeof((a)[0]))

/* Which rows the cross-scene summaries (aggregate()) use. */
#define SUMMARY_NOTE                                                                              \
    "Every benchmark scene is included (wuson overlaps itself on screen: every method's pixels "  \
    "are z-tested since rasterizer interface 1.1); the hard-case scenes are in stability.md."

/* ---- small helpers ---- */

struct text {
    char buf[1024];
    size_t len;
};

static void __attribute__((format(printf, 2, 3)))
text_add(struct text *t, const char *fmt, ...)
{
    va_list ap;
    int n;

    if (t->len >= sizeof(t->buf) - 1) {
        return;
    }
    va_start(ap, fmt);
    n = vsnprintf(t->buf + t->len, sizeof(t->buf) - t->len, fmt, ap);
    va_end(ap);
    if (n > 0) {
        t->len += (size_t)n;
        if (t->len >= sizeof(t->buf)) {
            t->len = sizeof(t->buf) - 1;
        }
    }
}

static int
in_list(const char *label, const char *const *list, size_t n)
{
    size_t k;

    for (k = 0; k < n; k++) {
        if (strcmp(label, list[k]) == 0) {
            return 1;
        }
    }
    return 0;
}

static int
is_baseline(const char *label)
{
    return in_list(label, baselines, COUNT(baselines));
}

static void
put_num(FILE *f, double v, const char *fmt)
{
    if (isnan(v)) {
        fputs("nan", f);
    } else if (isinf(v)) {
        fputs(v > 0 ? "inf" : "-inf", f);
    } else {
        fprintf(f, fmt, v);
    }
}

/* ---- CSV ---- */

static void
csv_row(FILE *f, const struct bench_row *r, int extra)
{
    fprintf(f, "%s,%s,%g,%d,%d,%zu,%llu,%llu,", r->scene->name, r->method, r->n, r->width,
            r->height, r->triangles, (unsigned long long)r->pixels,
            (unsigned long long)r->cpu_instr);
    put_num(f, r->cpu_instr_per_px, "%.2f");
    fputc(',', f);
    put_num(f, r->setup_instr_per_tri, "%.1f");
    fprintf(f, ",%llu,%llu,", (unsigned long long)r->raster_cycles,
            (unsigned long long)r->frame_cycles);
    ref_metrics_fprint_csv(f, &r->m);
    if (extra) {
        fprintf(f, ",%s,%d,%llu,%u,%u,%08x", mode_names[r->mode & 3], r->status,
                (unsigned long long)r->m.stray_px, r->rast_pixels, r->exact_evals, r->fb_hash);
    }
    fputc('\n', f);
}

static int
write_csv(const struct bench_rows *rows, const char *path, int hard)
{
    FILE *f = fopen(path, "w");
    size_t k;

    if (f == NULL) {
        return tool_error(EXIT_OUTPUT, "%s: %s", path, strerror(errno));
    }
    fprintf(f, "%s%s\n", CSV_HEADER, hard ? ",mode,status,stray_px,rast_pixels,exact_evals,hash" : "");
    for (k = 0; k < rows->count; k++) {
        const struct bench_row *r = &rows->row[k];

        /* results.csv: benchmark scenes in the default traversal mode only. */
        if ((r->scene->hard != 0) == (hard != 0) && (hard || r->mode == 0)) {
            csv_row(f, r, hard);
        }
    }
    if (fclose(f) != 0) {
        return tool_error(EXIT_OUTPUT, "%s: write failed", path);
    }
    return 0;
}

/* ---- aggregation over the benchmark scenes ---- */

struct agg {
    double frame_cycles, cpu_instr, raster_cycles, pixels, setup_share_num, setup_share_den;
    double exact_evals;
    double max_err, min_psnr, peak_loss, seam_err;
    int rows, bad;
};

static void
aggregate(const struct bench_rows *rows, const char *label, double n, struct agg *a)
{
    size_t k;

    memset(a, 0, sizeof(*a));
    a->min_psnr = INFINITY;
    a->peak_loss = -INFINITY;
    for (k = 0; k < rows->count; k++) {
        const struct bench_row *r = &rows->row[k];

        if (r->scene->hard || r->mode != 0 || r->n != n ||
            strcmp(r->method, label) != 0) {
            continue;
        }
        a->rows++;
        a->bad += r->status != 0;
        a->frame_cycles += (double)r->frame_cycles;
        a->cpu_instr += (double)r->cpu_instr;
        a->raster_cycles += (double)r->raster_cycles;
        a->pixels += (double)r->pixels;
        if (!isnan(r->setup_instr_per_tri)) {
            a->setup_share_num += r->setup_instr_per_tri * (double)r->triangles;
            a->setup_share_den += (double)r->cpu_instr;
        }
        a->exact_evals += r->exact_evals;
        a->max_err = fmax(a->max_err, r->m.max_err[3]);
        a->min_psnr = fmin(a->min_psnr, r->m.psnr[3]);
        a->peak_loss = fmax(a->peak_loss, r->m.peak_loss);
        a->seam_err = fmax(a->seam_err, isnan(r->m.seam_err) ? 0.0 : r->m.seam_err);
    }
}

/* Distinct method labels of the benchmark rows, in first-seen order. */
static size_t
labels_of(const struct bench_rows *rows, const char **out, size_t cap)
{
    size_t k, n = 0;

    for (k = 0; k < rows->count && n < cap; k++) {
        const struct bench_row *r = &rows->row[k];

        if (r->scene->hard || r->mode != 0 || in_list(r->method, out, n)) {
            continue;
        }
        out[n++] = r->method;
    }
    return n;
}

static size_t
ns_of(const struct bench_rows *rows, double *out, size_t cap)
{
    size_t k, j, n = 0;

    for (k = 0; k < rows->count && n < cap; k++) {
        const struct bench_row *r = &rows->row[k];

        if (r->scene->hard) {
            continue;
        }
        for (j = 0; j < n && out[j] != r->n; j++) {
        }
        if (j == n) {
            out[n++] = r->n;
        }
    }
    return n;
}

/* ---- report.md ---- */

static const char *
dominant(const struct bench_row *r, unsigned cpi)
{
    double cpu = (double)r->cpu_instr * cpi;
    double setup = r->setup_instr_per_tri * (double)r->triangles;

    if ((double)r->raster_cycles > cpu) {
        return "rasterizer";
    }
    if (setup > 0.5 * (double)r->cpu_instr) {
        return "CPU setup";
    }
    return "CPU pixels";
}

static void
scene_tables(FILE *f, const struct bench_rows *rows, const struct bench_facts *fa)
{
    const struct bench_scene *last = NULL;
    double last_n = -1;
    size_t k;

    for (k = 0; k < rows->count; k++) {
        const struct bench_row *r = &rows->row[k];

        if (r->scene->hard || r->mode != 0) {
            continue;
        }
        if (r->scene != last) {
            fprintf(f, "\n### %s (%dx%d, %zu triangles, %llu px)\n", r->scene->name, r->width,
                    r->height, r->triangles, (unsigned long long)r->pixels);
            last = r->scene;
            last_n = -1;
        }
        if (r->n != last_n) {
            fprintf(f,
                    "\nn = %g\n\n| method | CPU instr/px | setup instr/tri | marginal instr/px | "
                    "raster cycles | frame cycles | max err | RMSE | PSNR dB | > 1 level %% | "
                    "peak loss | seam | dominant |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
                    r->n);
            last_n = r->n;
        }
        fprintf(f, "| %s%s | %.1f | %.0f | %.1f | %llu | %llu | %.2f | %.3f | ", r->method,
                r->status ? " (FAILED)" : "", r->cpu_instr_per_px, r->setup_instr_per_tri,
                r->instr_per_px_marginal, (unsigned long long)r->raster_cycles,
                (unsigned long long)r->frame_cycles, r->m.max_err[3], r->m.rmse[3]);
        put_num(f, r->m.psnr[3], "%.1f");
        fprintf(f, " | %.2f | %.2f | ", r->m.pct_over_1[3], r->m.peak_loss);
        put_num(f, r->m.seam_err, "%.2f");
        fprintf(f, " | %s |\n", dominant(r, fa->cpi));
    }
}

/* For each error level, the cheapest method (frame cycles per pixel over all benchmark
 * scenes) whose max error over those scenes stays within it. */
static void
cheapest_table(FILE *f, const struct bench_rows *rows, const char **labels, size_t nl,
               const double *ns, size_t nn)
{
    static const double levels[] = {0.5, 1, 2, 4, 8, 16, 64, INFINITY};
    size_t i, j, k;

    fprintf(f, "\n## Cheapest method for each error level\n\nFrame cycles per pixel summed over "
               "the benchmark scenes; a method qualifies when its max error on every scene is "
               "within the level. %s\n\n| max err <= |", SUMMARY_NOTE);
    for (j = 0; j < nn; j++) {
        fprintf(f, " n = %g |", ns[j]);
    }
    fputs("\n|---|", f);
    for (j = 0; j < nn; j++) {
        fputs("---|", f);
    }
    fputc('\n', f);
    for (i = 0; i < COUNT(levels); i++) {
        if (isinf(levels[i])) {
            fputs("| any |", f);
        } else {
            fprintf(f, "| %g |", levels[i]);
        }
        for (j = 0; j < nn; j++) {
            const char *best = NULL;
            double best_cost = INFINITY;

            for (k = 0; k < nl; k++) {
                struct agg a;

                aggregate(rows, labels[k], ns[j], &a);
                if (a.rows == 0 || a.bad || a.pixels == 0 || a.max_err > levels[i]) {
                    continue;
                }
                if (a.frame_cycles / a.pixels < best_cost) {
                    best_cost = a.frame_cycles / a.pixels;
                    best = labels[k];
                }
            }
            if (best != NULL) {
                fprintf(f, " %s (%.1f) |", best, best_cost);
            } else {
                fputs(" - |", f);
            }
        }
        fputc('\n', f);
    }
}

static void
cost_breakdown(FILE *f, const struct bench_rows *rows, const char **labels, size_t nl,
               const double *ns, size_t nn, unsigned cpi)
{
    size_t k;
    double n = nn > 1 ? ns[1] : ns[0];

    fprintf(f, "\n## What dominates each method's cost (n = %g, benchmark scenes as above)\n\n"
               "CPU cycles = instructions x CPI (%u). The frame is rasterizer-bound when the "
               "rasterizer's busy cycles exceed the CPU's. Exact evaluations: full lighting-model "
               "evaluations (vertices, split points, segment ends, per-pixel) per covered pixel "
               "(docs/METHODS.md 15). The setup share leaves out scenes whose fit is undetermined."
               "\n\n| method | CPU instr/px | setup share of CPU | exact evals/px | "
               "raster cycles/px | frame cycles/px | bound by |\n"
               "|---|---|---|---|---|---|---|\n",
            n, cpi);
    for (k = 0; k < nl; k++) {
        struct agg a;
        double setup;

        aggregate(rows, labels[k], n, &a);
        if (a.rows == 0 || a.pixels == 0) {
            continue;
        }
        setup = a.setup_share_den > 0 ? a.setup_share_num / a.setup_share_den : 0.0;
        fprintf(f, "| %s | %.1f | %.0f %% | %.3f | %.2f | %.1f | %s |\n", labels[k],
                a.cpu_instr / a.pixels, 100.0 * setup, a.exact_evals / a.pixels,
                a.raster_cycles / a.pixels,
                a.frame_cycles / a.pixels,
                a.raster_cycles > a.cpu_instr * cpi
                    ? "rasterizer"
                    : (setup > 0.5 ? "CPU, triangle setup" : "CPU, per-pixel work"));
    }
}

static const struct bench_row *
find_row(const struct bench_rows *rows, const char *scene, const char *label, double n,
         unsigned mode)
{
    size_t k;

    for (k = 0; k < rows->count; k++) {
        const struct bench_row *r = &rows->row[k];

        if (strcmp(r->scene->name, scene) == 0 && strcmp(r->method, label) == 0 &&
            (n < 0 || r->n == n) && r->mode == mode) {
            return r;
        }
    }
    return NULL;
}

static const char *
verdict(int pass)
{
    return pass ? "PASS" : "FAIL";
}

/* The paper's claims and the goals of the shading-kernels issue, measured. */
static void
claims(FILE *f, const struct bench_rows *rows)
{
    struct agg ph, sl, go, ad, cosk, hi, gou_hi;
    const struct bench_row *h08_slerp = find_row(rows, "h08-long-spans", "slerp", -1, 0);
    double ratio;

    fprintf(f, "\n## Claims and goals against the measurements\n\n| claim or goal | measured | "
               "verdict |\n|---|---|---|\n");
    aggregate(rows, "phong", 100, &ph);
    aggregate(rows, "slerp", 100, &sl);
    {
        /* The paper's claim is about the span loop: judge it on the long-span scene, where
         * setup is amortized over spans of 1248 px; all scenes (setup included) for context. */
        const struct bench_row *lp = find_row(rows, "large", "phong", 100, 0);
        const struct bench_row *ls = find_row(rows, "large", "slerp", 100, 0);

        if (lp != NULL && ls != NULL && lp->cpu_instr_per_px > 0 && ph.pixels > 0 &&
            sl.pixels > 0) {
            double all = 1.0 - (sl.cpu_instr / sl.pixels) / (ph.cpu_instr / ph.pixels);

            ratio = 1.0 - ls->cpu_instr_per_px / lp->cpu_instr_per_px;
            fprintf(f,
                    "| paper: spherical-angular interpolation about 40 %% faster than Phong; "
                    "goal: >= 40 %% fewer instructions per pixel | long spans (scene large, "
                    "n = 100): slerp %.1f vs phong %.1f CPU instr/px, %.0f %% %s (slerp max err "
                    "there %.2f); all scenes with setup: %.1f vs %.1f, %.0f %% %s | %s |\n",
                    ls->cpu_instr_per_px, lp->cpu_instr_per_px, 100.0 * fabs(ratio),
                    ratio >= 0 ? "fewer" : "more", ls->m.max_err[3], sl.cpu_instr / sl.pixels,
                    ph.cpu_instr / ph.pixels, 100.0 * fabs(all), all >= 0 ? "fewer" : "more",
                    verdict(ratio >= 0.40));
        }
    }
    aggregate(rows, "phong+cosk", 100, &cosk);
    if (cosk.rows) {
        struct screen_light l;
        double peak;

        bench_light(&l);
        peak = 255.0 * l.ks; /* the BRDF's 3 % is relative to the specular peak */
        fprintf(f,
                "| paper: cos^k(alpha gamma), k in {1, 3}, within 3 %% | phong+cosk max err %.2f "
                "levels = %.1f %% of the specular peak (255 ks = %.1f), all scenes, n = 100 (the "
                "0.5 level of output rounding included; the function-space error is tested in "
                "tests/shade) | %s |\n",
                cosk.max_err, 100.0 * cosk.max_err / peak, peak,
                verdict(cosk.max_err <= 0.03 * peak + 0.5));
    }
    aggregate(rows, "highlight", 1000, &hi);
    aggregate(rows, "gouraud", 1000, &gou_hi);
    aggregate(rows, "adaptive", 1000, &ad);
    if (hi.rows && gou_hi.rows && ad.rows) {
        fprintf(f,
                "| goal: highlight and adaptive lose at most 2 levels of peak at n = 1000, plain "
                "Gouraud more than 100 | peak loss: highlight %.2f, adaptive %.2f, gouraud %.1f "
                "(worst scene) | %s |\n",
                hi.peak_loss, ad.peak_loss, gou_hi.peak_loss,
                verdict(hi.peak_loss <= 2 && ad.peak_loss <= 2 && gou_hi.peak_loss > 100));
    }
    if (h08_slerp != NULL) {
        double worst = 0;
        size_t k;

        for (k = 0; k < rows->count; k++) {
            const struct bench_row *r = &rows->row[k];

            if (strcmp(r->scene->name, "h08-long-spans") == 0 && strcmp(r->method, "slerp") == 0) {
                worst = fmax(worst, r->m.max_err[3]);
            }
        }
        fprintf(f,
                "| goal: slerp at most 0.5 level max error on 2048-px spans | %.2f levels against "
                "the exact reference, h08-long-spans (bound 1.0: the goal's 0.5 of interpolation "
                "error plus the 0.5 that rounding to 8 bits adds against an exact reference) "
                "| %s |\n",
                worst, verdict(worst <= 1.0));
    }
    {
        struct agg a_ad, a_go;
        double worst_err = 0, worst_ratio = 0;
        static const double ns[3] = {10, 100, 1000};
        int j;

        for (j = 0; j < 3; j++) {
            aggregate(rows, "adaptive", ns[j], &a_ad);
            aggregate(rows, "gouraud", ns[j], &a_go);
            if (a_ad.rows == 0 || a_go.rows == 0 || a_go.frame_cycles == 0) {
                continue;
            }
            worst_err = fmax(worst_err, a_ad.max_err);
            worst_ratio = fmax(worst_ratio, a_ad.frame_cycles / a_go.frame_cycles);
        }
        aggregate(rows, "gouraud", 100, &go);
        if (go.rows) {
            fprintf(f,
                    "| goal: adaptive at most 1 level max error at a frame cost at most 1.5 x "
                    "Gouraud's | max err %.2f; frame cycles %.2f x gouraud (worst n, summed over "
                    "scenes) | %s |\n",
                    worst_err, worst_ratio, verdict(worst_err <= 1.0 && worst_ratio <= 1.5));
        }
    }
}

static int
write_report(const struct bench_rows *rows, const char *path, const struct bench_facts *fa)
{
    const char *labels[64];
    double ns[8];
    size_t nl = labels_of(rows, labels, COUNT(labels)), nn = ns_of(rows, ns, COUNT(ns));
    FILE *f = fopen(path, "w");

    if (f == NULL) {
        return tool_error(EXIT_OUTPUT, "%s: %s", path, strerror(errno));
    }
    fprintf(f,
            "# Bench: speed against error\n\nGenerated by `%s` (host-tools/bench). Every number "
            "below comes from results.csv of the same run.\n\n"
            "- CPU: retired instructions under QEMU with `-icount shift=0` (deterministic), "
            "%s; emulation of the rasterizer's registers excluded.\n"
            "- QEMU: %s.\n"
            "- Rasterizer: the C model's cycles (model/); frame cycles are overlap-aware "
            "with CPI = %u.\n"
            "- Errors: 8-bit levels against the double reference (host-tools/ref), max over "
            "R, G, B and the covered pixels; PSNR from the RMSE over all channels.\n",
            fa->command, fa->isa, fa->qemu, fa->cpi);
    claims(f, rows);
    cheapest_table(f, rows, labels, nl, ns, nn);
    cost_breakdown(f, rows, labels, nl, ns, nn, fa->cpi);
    fprintf(f, "\n## Every scene\n");
    scene_tables(f, rows, fa);
    if (fclose(f) != 0) {
        return tool_error(EXIT_OUTPUT, "%s: write failed", path);
    }
    return 0;
}

/* ---- summary.md: the table the README shows ---- */

static int
write_summary(const struct bench_rows *rows, const char *path, const struct bench_facts *fa)
{
    static const double want[3] = {10, 100, 1000};
    const char *labels[64];
    size_t nl = labels_of(rows, labels, COUNT(labels)), k;
    FILE *f = fopen(path, "w");
    int j;

    if (f == NULL) {
        return tool_error(EXIT_OUTPUT, "%s: %s", path, strerror(errno));
    }
    fprintf(f, "| method | CPU instr/px | frame cycles/px | max err n=10 | max err n=100 | "
               "max err n=1000 | PSNR n=1000 (dB) | peak loss n=1000 |\n"
               "|---|---|---|---|---|---|---|---|\n");
    for (k = 0; k < nl; k++) {
        struct agg a[3];

        for (j = 0; j < 3; j++) {
            aggregate(rows, labels[k], want[j], &a[j]);
        }
        if (a[1].rows == 0 || a[1].pixels == 0) {
            continue;
        }
        fprintf(f, "| %s%s | %.1f | %.1f |", labels[k], is_baseline(labels[k]) ? " (baseline)" : "",
                a[1].cpu_instr / a[1].pixels, a[1].frame_cycles / a[1].pixels);
        for (j = 0; j < 3; j++) {
            if (a[j].rows) {
                fprintf(f, " %.2f |", a[j].max_err);
            } else {
                fputs(" - |", f);
            }
        }
        if (a[2].rows) {
            put_num(f, a[2].min_psnr, " %.1f");
            fprintf(f, " | %.2f |\n", a[2].peak_loss);
        } else {
            fputs(" - | - |\n", f);
        }
    }
    claims(f, rows);
    fprintf(f, "\nCosts at n = 100, summed over the scenes; errors: the worst scene (8-bit levels "
               "against the exact double reference). %s CPU: %s; %s; frame cycles with CPI = %u. "
               "Command: `%s`.\n",
            SUMMARY_NOTE, fa->isa, fa->qemu, fa->cpi, fa->command);
    if (fclose(f) != 0) {
        return tool_error(EXIT_OUTPUT, "%s: write failed", path);
    }
    return 0;
}

/* ---- Pareto plot ---- */

static int
write_pareto(const struct bench_rows *rows, const char *dir)
{
    const char *labels[64];
    double ns[8];
    size_t nl = labels_of(rows, labels, COUNT(labels)), nn = ns_of(rows, ns, COUNT(ns)), j, k;
    char path[1024];
    FILE *f;

    snprintf(path, sizeof(path), "%s/pareto.dat", dir);
    f = fopen(path, "w");
    if (f == NULL) {
        return tool_error(EXIT_OUTPUT, "%s: %s", path, strerror(errno));
    }
    /* One block per n (gnuplot index), one line per method: cost, max err, PSNR, kind. */
    for (j = 0; j < nn; j++) {
        fprintf(f, "# n = %g\n# method frame_cycles_per_px max_err psnr baseline\n", ns[j]);
        for (k = 0; k < nl; k++) {
            struct agg a;

            aggregate(rows, labels[k], ns[j], &a);
            if (a.rows == 0 || a.pixels == 0) {
                continue;
            }
            /* Log axes: a zero error is drawn at 0.01 level, an infinite PSNR at 100 dB. */
            fprintf(f, "%s %.3f %.4f %.2f %d\n", labels[k], a.frame_cycles / a.pixels,
                    fmax(a.max_err, 0.01), isinf(a.min_psnr) ? 100.0 : a.min_psnr,
                    is_baseline(labels[k]));
        }
        fputs("\n\n", f);
    }
    if (fclose(f) != 0) {
        return tool_error(EXIT_OUTPUT, "%s: write failed", path);
    }
    snprintf(path, sizeof(path), "%s/pareto.gp", dir);
    f = fopen(path, "w");
    if (f == NULL) {
        return tool_error(EXIT_OUTPUT, "%s: %s", path, strerror(errno));
    }
    fprintf(f, "# Generated by host-tools/bench: gnuplot pareto.gp (in this directory)\n"
               "set terminal pngcairo size %d,900 font 'sans,9'\nset output 'pareto.png'\n"
               "set multiplot layout 2,%zu title 'Speed against error (benchmark scenes; "
               "filled: baselines)'\nset logscale x\nset grid\nset key off\n",
            (int)(520 * nn), nn);
    for (j = 0; j < nn; j++) {
        fprintf(f, "set title 'max error, n = %g'\nset xlabel 'frame cycles / pixel'\n"
                   "set ylabel 'max abs error (levels)'\nset logscale y\n"
                   "plot 'pareto.dat' index %zu using 2:($5==1?$3:1/0) with points pt 7 ps 1.2, "
                   "'' index %zu using 2:($5==0?$3:1/0) with points pt 6 ps 1.2, "
                   "'' index %zu using 2:3:1 with labels offset 0.6,0.5 left font 'sans,7'\n",
                ns[j], j, j, j);
    }
    for (j = 0; j < nn; j++) {
        fprintf(f, "set title 'PSNR, n = %g'\nset ylabel 'PSNR (dB, worst scene)'\n"
                   "unset logscale y\n"
                   "plot 'pareto.dat' index %zu using 2:($5==1?$4:1/0) with points pt 7 ps 1.2, "
                   "'' index %zu using 2:($5==0?$4:1/0) with points pt 6 ps 1.2, "
                   "'' index %zu using 2:4:1 with labels offset 0.6,0.5 left font 'sans,7'\n",
                ns[j], j, j, j);
    }
    fputs("unset multiplot\n", f);
    if (fclose(f) != 0) {
        return tool_error(EXIT_OUTPUT, "%s: write failed", path);
    }
    return 0;
}

/* ---- stability.md ---- */

/* Checks on the rows of one hard-case scene; each appends to t and returns 1 when it holds. */

static int
chk_completed(const struct bench_rows *rows, const char *scene, struct text *t)
{
    size_t k, n = 0, bad = 0;

    for (k = 0; k < rows->count; k++) {
        const struct bench_row *r = &rows->row[k];

        if (strcmp(r->scene->name, scene) == 0) {
            n++;
            bad += r->status != 0;
        }
    }
    text_add(t, "%zu runs, %zu failed; ", n, bad);
    return n > 0 && bad == 0;
}

/* Coverage: every run wrote exactly the reference's pixels, none outside. */
static int
chk_coverage(const struct bench_rows *rows, const char *scene, struct text *t)
{
    size_t k, n = 0, bad = 0;
    uint64_t px = 0;

    for (k = 0; k < rows->count; k++) {
        const struct bench_row *r = &rows->row[k];

        if (strcmp(r->scene->name, scene) != 0) {
            continue;
        }
        n++;
        px = r->pixels;
        if (r->m.stray_px != 0 || r->rast_pixels != r->pixels || r->status != 0) {
            bad++;
            text_add(t, "%s wrote %u px (ref %llu), %llu stray; ", r->method, r->rast_pixels,
                     (unsigned long long)r->pixels, (unsigned long long)r->m.stray_px);
        }
    }
    if (bad == 0) {
        text_add(t, "all %zu runs wrote exactly the reference's %llu px, 0 outside; ", n,
                 (unsigned long long)px);
    }
    return n > 0 && bad == 0;
}

/* max over n of one metric for each listed label; pass when all are within bound. */
enum metric { M_MAX_ERR, M_PEAK, M_SEAM, M_SEAM_EXCESS };

static double
metric_of(const struct bench_row *r, enum metric m)
{
    switch (m) {
    case M_PEAK:
        return r->m.peak_loss;
    case M_SEAM:
        return isnan(r->m.seam_err) ? 0.0 : r->m.seam_err;
    case M_SEAM_EXCESS:
        return isnan(r->m.seam_err) ? 0.0 : r->m.seam_err - r->m.inner_jump;
    default:
        return r->m.max_err[3];
    }
}

/* As chk_bound, for the rows of shininess n only (n < 0: every n). */
static int
chk_bound_n(const struct bench_rows *rows, const char *scene, const char *const *labels,
            size_t nl, enum metric m, double bound, double n, struct text *t)
{
    static const char *const names[] = {"max err", "peak loss", "seam err",
                                         "seam err beyond the jumps inside a triangle"};
    int pass = 1, seen = 0;
    size_t i, k;

    if (n >= 0) {
        text_add(t, "n = %g ", n);
    }
    text_add(t, "%s:", names[m]);
    for (i = 0; i < nl; i++) {
        double worst = -INFINITY;
        int found = 0;

        for (k = 0; k < rows->count; k++) {
            const struct bench_row *r = &rows->row[k];

            if (strcmp(r->scene->name, scene) == 0 && strcmp(r->method, labels[i]) == 0 &&
                (n < 0 || r->n == n)) {
                worst = fmax(worst, metric_of(r, m));
                found = 1;
                pass &= r->status == 0;
            }
        }
        if (found) {
            seen = 1;
            text_add(t, " %s %.2f", labels[i], worst);
            pass &= worst <= bound;
        }
    }
    if (isinf(bound)) {
        text_add(t, " (no bound); ");
    } else {
        text_add(t, " (bound %g); ", bound);
    }
    return pass && seen;
}

/* Max over n of a metric for each listed label; pass when all are within bound. */
static int
chk_bound(const struct bench_rows *rows, const char *scene, const char *const *labels,
          size_t nl, enum metric m, double bound, struct text *t)
{
    return chk_bound_n(rows, scene, labels, nl, m, bound, -1.0, t);
}

/* The traversal modes give the same frame, bit for bit (and the serial one is right). */
static int
chk_modes(const struct bench_rows *rows, const char *scene, struct text *t)
{
    const struct bench_row *base = find_row(rows, scene, "vertex", -1, 0);
    unsigned mode;
    int pass = base != NULL && base->status == 0, n = 0;

    for (mode = 1; mode < 4 && base != NULL; mode++) {
        const struct bench_row *r = find_row(rows, scene, "vertex", base->n, mode);

        if (r == NULL) {
            continue;
        }
        n++;
        text_add(t, "%s hash %08x vs serial %08x; ", mode_names[mode], r->fb_hash, base->fb_hash);
        pass &= r->fb_hash == base->fb_hash && r->status == 0;
    }
    return pass && n > 0;
}

struct hard_case {
    int h;
    const char *title;
    const char *scene;
    const char *input;
};

static const struct hard_case hard_cases[] = {
    {1, "zero area", "h01-zero-area", "collinear A, B, C and D = +-1 (1/16 px)^2"},
    {2, "sliver", "h02-sliver", "(0,0) (2000,1) (1000,0.5+1/16), I = 0, 255, 0"},
    {3, "coordinates at the Q12.4 limits", "h03-range", "vertices at +-2047.9375 px"},
    {4, "centres on a shared edge", "h04-shared-edge", "(0,0) (8,8) (8,0) and (0,0) (0,8) (8,8)"},
    {5, "Sierpinski, even edge vectors", "h05-sierpinski", "(0,0) (16,4) (6,20)"},
    {6, "Sierpinski, odd edge vectors", "h05-sierpinski", "(20,0) (35,3) (27,21)"},
    {7, "degenerate spans", "h07-short-spans", "rows of 0-3 covered pixels"},
    {8, "very long spans", "h08-long-spans", "2047-px spans, psi = 0.1, 1.0, 3.0 rad"},
    {9, "nearly parallel normals", "h09-parallel", "psi = 1e-2, 1e-4, 1e-6"},
    {10, "nearly antiparallel normals", "h10-antiparallel", "psi = pi - 1e-2, pi - 1e-4, pi"},
    {11, "normal spread > 90 degrees", "h11-wide-spread", "one triangle, highlight inside"},
    {12, "n = 1000", "h12-n1000", "normals 0.01-0.05 rad from H"},
    {13, "n = 1 and non-integer n", "h13-low-n", "n = 1, 1.5, 2.5"},
    {14, "highlight at a vertex", "h14-vertex-highlight", "N_A = H"},
    {15, "highlight on a shared edge", "h15-edge-highlight", "H = normalize(N_A + N_B)"},
    {16, "rsqrt Newton step", "h16-short-normals", "|N|^2 slightly below 1 in Q1.14"},
    {17, "negative or extrapolated intensities", "h17-terminator", "N.L from +0.8 to -0.2"},
    {18, "terminator inside a segment", "h18-segment-terminator", "256-px span, N.L +0.8 to -0.2"},
    {19, "increments near the word limit", "h02-sliver", "the H2 sliver: dI/dy ~ 2040 levels/px"},
    {20, "power-LUT index at x = 1", "h20-peak-at-one", "N = H at every vertex"},
    {21, "tiny triangles", "h21-tiny", "256 triangles of 0-1 covered pixel"},
    {22, "bit-exact parallel paths", "h22-bit-exact", "sphere:16, serial vs even/odd vs Sierpinski"},
};

static const char *const vertex_only[] = {"vertex"};
static const char *const peak_methods[] = {"highlight", "adaptive"};
static const char *const seam_methods[] = {"highlight"};
static const char *const seam15[] = {"highlight", "gouraud", "phong"};
static const char *const seg_only[] = {"segments"};
static const char *const phong_only[] = {"phong", "phong+exact"};
static const char *const slerp_phong[] = {"slerp", "phong"};
static const char *const adaptive_phong[] = {"adaptive", "phong"};
static const char *const n1_brdfs[] = {"phong", "phong+schlick-mod", "phong+lyon", "phong+cosk"};
static const char *const peak20[] = {"phong", "slerp", "adaptive"};

#define LIST(a) a, COUNT(a)

static int
run_case(const struct bench_rows *rows, const struct hard_case *hc, struct text *t)
{
    const char *s = hc->scene;
    int pass = chk_completed(rows, s, t);

    switch (hc->h) {
    case 1:
    case 4:
    case 21:
        pass &= chk_coverage(rows, s, t);
        if (hc->h == 21) {
            pass &= chk_bound(rows, s, LIST(phong_class), M_MAX_ERR, 1.0, t);
        }
        break;
    case 2:
    case 3:
    case 19:
        pass &= chk_coverage(rows, s, t);
        pass &= chk_bound(rows, s, LIST(vertex_only), M_MAX_ERR, 1.0, t);
        break;
    case 5:
    case 6:
    case 22:
        pass &= chk_modes(rows, s, t);
        pass &= chk_bound(rows, s, LIST(vertex_only), M_MAX_ERR, 1.0, t);
        break;
    case 7:
    case 9:
    case 16:
    case 17:
        pass &= chk_coverage(rows, s, t);
        pass &= chk_bound(rows, s, LIST(phong_class), M_MAX_ERR, 1.0, t);
        break;
    case 8:
        pass &= chk_bound(rows, s, LIST(slerp_phong), M_MAX_ERR, 1.0, t);
        /* A recurrence whose end misses the next triangle's start jumps at the seam by more
         * than the method's own error jumps between neighbours inside a triangle (8-bit
         * rounding alone makes those up to 1.0, so an absolute bound of 1 leaves the kernel
         * nothing): bound the excess, report the absolute jump. */
        (void)chk_bound(rows, s, LIST(slerp_phong), M_SEAM, INFINITY, t);
        pass &= chk_bound(rows, s, LIST(slerp_phong), M_SEAM_EXCESS, 0.25, t);
        break;
    case 10:
        /* The reference itself is singular where the normals cancel: no error bound, the
         * frame must complete with the right coverage. */
        pass &= chk_coverage(rows, s, t);
        (void)chk_bound(rows, s, LIST(phong_class), M_MAX_ERR, INFINITY, t);
        break;
    case 11:
        pass &= chk_bound(rows, s, LIST(adaptive_phong), M_MAX_ERR, 1.0, t);
        break;
    case 12:
        pass &= chk_bound(rows, s, LIST(phong_only), M_MAX_ERR, 1.0, t);
        pass &= chk_bound(rows, s, LIST(peak_methods), M_PEAK, 2.0, t);
        break;
    case 13:
        /* At n = 1 every one of these is exact by construction (k = 1, p = q = 0); at the
         * non-integer n they are approximations: reported, not bounded. */
        pass &= chk_bound_n(rows, s, LIST(n1_brdfs), M_MAX_ERR, 1.0, 1.0, t);
        (void)chk_bound_n(rows, s, LIST(n1_brdfs), M_MAX_ERR, INFINITY, 1.5, t);
        (void)chk_bound_n(rows, s, LIST(n1_brdfs), M_MAX_ERR, INFINITY, 2.5, t);
        break;
    case 14:
        pass &= chk_bound(rows, s, LIST(peak_methods), M_PEAK, 2.0, t);
        break;
    case 15:
        /* Both triangles must split the shared edge alike: every pixel written once and the
         * peak kept. seam_err is reported but not bounded: besides a crack it contains the
         * kink of Gouraud's error slope across the edge, large next to an n = 1000 peak. */
        pass &= chk_coverage(rows, s, t);
        pass &= chk_bound(rows, s, LIST(seam_methods), M_PEAK, 2.0, t);
        (void)chk_bound(rows, s, LIST(seam15), M_SEAM, INFINITY, t);
        break;
    case 18:
        pass &= chk_bound(rows, s, LIST(seg_only), M_MAX_ERR, 1.0, t);
        break;
    case 20:
        pass &= chk_bound(rows, s, LIST(peak20), M_PEAK, 1.0, t);
        pass &= chk_bound(rows, s, LIST(peak20), M_MAX_ERR, 1.0, t);
        break;
    default:
        pass = 0;
        break;
    }
    return pass;
}

static int
write_stability(const struct bench_rows *rows, const char *path, int *failed)
{
    FILE *f = fopen(path, "w");
    size_t k;
    int pass_count = 0, run_count = 0;

    *failed = 0;
    if (f == NULL) {
        return tool_error(EXIT_OUTPUT, "%s: %s", path, strerror(errno));
    }
    fprintf(f, "# Numerical stability: the hard cases H1-H22 (docs/METHODS.md 14)\n\n"
               "Each case is a scene rendered by the firmware under QEMU and compared with the "
               "double reference (errors in 8-bit levels against the exact value, so 0.5 of any "
               "bound is the output rounding). The scenes are in host-tools/bench/scenes.c, the "
               "checks in report.c; rows in stability.csv.\n\n"
               "| case | input | measured | verdict |\n|---|---|---|---|\n");
    for (k = 0; k < COUNT(hard_cases); k++) {
        const struct hard_case *hc = &hard_cases[k];
        struct text t;
        int pass, present = 0;
        size_t i;

        for (i = 0; i < rows->count; i++) {
            present |= strcmp(rows->row[i].scene->name, hc->scene) == 0;
        }
        if (!present) {
            continue; /* not in this run (bench-quick) */
        }
        memset(&t, 0, sizeof(t));
        pass = run_case(rows, hc, &t);
        run_count++;
        pass_count += pass;
        *failed += !pass;
        fprintf(f, "| H%d %s | %s | %s| %s |\n", hc->h, hc->title, hc->input, t.buf,
                verdict(pass));
    }
    fprintf(f, "\n%d of %d cases pass.\n", pass_count, run_count);
    if (fclose(f) != 0) {
        return tool_error(EXIT_OUTPUT, "%s: write failed", path);
    }
    return 0;
}

int
bench_report(const struct bench_rows *rows, const char *dir, const struct bench_facts *f,
             int *failed)
{
    char path[1024];
    int err;

    *failed = 0;
    snprintf(path, sizeof(path), "%s/results.csv", dir);
    err = write_csv(rows, path, 0);
    if (err == 0) {
        snprintf(path, sizeof(path), "%s/stability.csv", dir);
        err = write_csv(rows, path, 1);
    }
    if (err == 0) {
        snprintf(path, sizeof(path), "%s/report.md", dir);
        err = write_report(rows, path, f);
    }
    if (err == 0) {
        snprintf(path, sizeof(path), "%s/stability.md", dir);
        err = write_stability(rows, path, failed);
    }
    if (err == 0) {
        snprintf(path, sizeof(path), "%s/summary.md", dir);
        err = write_summary(rows, path, f);
    }
    if (err == 0) {
        err = write_pareto(rows, dir);
    }
    return err;
}
