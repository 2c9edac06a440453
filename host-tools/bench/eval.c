/*
 * host-tools/bench/eval.c - scene blobs out, results in, one row per run (see eval.h).
 *
 * The reference is rendered from the blob's integers, not from the double scene, so it sees
 * exactly what the firmware saw. Every field of the firmware's results file is validated
 * against the blob before use (a buggy firmware is untrusted input).
 */
#include "host-tools/bench/eval.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "firmware/shade/shade.h"
#include "host-tools/bench/blob.h"
#include "host-tools/ref/png_io.h"
#include "host-tools/ref/ref.h"
#include "host-tools/tristream/quant.h"
#include "host-tools/tristream/tool.h"

#define MAX_REFS 8

/* ---- file helpers ---- */

/* Reads all of path (at most max bytes) into a malloc'd buffer. 0 or -errno / -EFBIG. */
static int
read_file(const char *path, size_t max, uint8_t **buf, size_t *len)
{
    FILE *f = fopen(path, "rb");
    long size;
    int err = 0;

    *buf = NULL;
    if (f == NULL) {
        return -errno;
    }
    if (fseek(f, 0, SEEK_END) != 0 || (size = ftell(f)) < 0 || fseek(f, 0, SEEK_SET) != 0) {
        err = -EIO;
    } else if ((size_t)size > max) {
        err = -EFBIG;
    } else {
        *buf = tool_calloc((size_t)size + 1, 1);
        *len = (size_t)size;
        if (fread(*buf, 1, *len, f) != *len) {
            err = -EIO;
            free(*buf);
            *buf = NULL;
        }
    }
    fclose(f);
    return err;
}

static int32_t
q16(double v)
{
    return (int32_t)lround(v * 65536.0);
}

/* "METHOD" or "METHOD+BRDF" -> ids (the default BRDF is the table, as shade_ctx_init's). */
static int
parse_label(const char *label, uint32_t *method, uint32_t *brdf)
{
    char name[48];
    const char *plus = strchr(label, '+');
    size_t len = plus != NULL ? (size_t)(plus - label) : strlen(label);
    int m, b = SHADE_BRDF_TABLE;

    if (len >= sizeof(name)) {
        return -EINVAL;
    }
    memcpy(name, label, len);
    name[len] = 0;
    m = shade_method_from_name(name);
    if (plus != NULL) {
        b = shade_brdf_from_name(plus + 1);
    }
    if (m < 0 || b < 0) {
        return -EINVAL;
    }
    *method = (uint32_t)m;
    *brdf = (uint32_t)b;
    return 0;
}

static void
run_label(uint32_t method, uint32_t brdf, char *out, size_t cap)
{
    const char *m = shade_method_name((int)method);
    const char *b = shade_brdf_name((int)brdf);

    if (brdf == SHADE_BRDF_TABLE) {
        snprintf(out, cap, "%s", m ? m : "?");
    } else {
        snprintf(out, cap, "%s+%s", m ? m : "?", b ? b : "?");
    }
}

/* ---- gen ---- */

int
bench_gen(const struct bench_scene *sc, const char *path, const char *res_name)
{
    struct bench_blob_hdr hdr;
    struct bench_blob_run runs[BENCH_MAX_RUNS];
    struct bench_blob_tri *tris;
    struct screen_light light;
    struct msg_light ql;
    struct screen s;
    size_t n_runs = 0, k, li, ni;
    unsigned mode;
    FILE *f;
    int err, c, v;

    err = bench_scene_screen(sc, &s);
    if (err != 0) {
        return err;
    }
    for (ni = 0; ni < BENCH_MAX_NS && sc->ns[ni] != 0.0; ni++) {
        for (li = 0; li < sc->methods->count; li++) {
            for (mode = 0; mode < 4; mode++) {
                if (mode != 0 && !(sc->modes & (1u << mode))) {
                    continue;
                }
                if (n_runs == BENCH_MAX_RUNS) {
                    screen_free(&s);
                    return tool_error(EXIT_INTERNAL, "%s: more than %u runs", sc->name,
                                      BENCH_MAX_RUNS);
                }
                if (parse_label(sc->methods->labels[li], &runs[n_runs].method,
                                &runs[n_runs].brdf) != 0) {
                    screen_free(&s);
                    return tool_error(EXIT_INTERNAL, "unknown method label '%s'",
                                      sc->methods->labels[li]);
                }
                runs[n_runs].n_q16 = q16(sc->ns[ni]);
                runs[n_runs].mode = mode;
                n_runs++;
            }
        }
    }
    tris = tool_calloc(s.ntri ? s.ntri : 1, sizeof(*tris));
    for (k = 0; k < s.ntri; k++) {
        struct screen_tri colour = s.tri[k];
        struct msg_tri lit, rgb;

        colour.kind = SCREEN_TRI_COLOR;
        s.tri[k].kind = SCREEN_TRI_LIT;
        quant_tri(&s.tri[k], &lit);
        quant_tri(&colour, &rgb);
        for (v = 0; v < 3; v++) {
            tris[k].v[v].x = lit.v[v].x;
            tris[k].v[v].y = lit.v[v].y;
            tris[k].v[v].z = lit.v[v].z;
            for (c = 0; c < 3; c++) {
                tris[k].v[v].n[c] = lit.v[v].n[c];
            }
            tris[k].v[v].rgb = ((uint32_t)rgb.v[v].rgb[0] << 16) |
                               ((uint32_t)rgb.v[v].rgb[1] << 8) | rgb.v[v].rgb[2];
        }
    }
    bench_light(&light);
    quant_light(&light, &ql);
    memset(&hdr, 0, sizeof(hdr));
    hdr.magic = BENCH_BLOB_MAGIC;
    hdr.version = BENCH_BLOB_VERSION;
    hdr.width = (uint32_t)s.width;
    hdr.height = (uint32_t)s.height;
    for (c = 0; c < 3; c++) {
        hdr.light[c] = ql.dir[c];
    }
    hdr.rgb = ref_pack_rgb(light.color);
    hdr.ka_q16 = q16(light.ka);
    hdr.kd_q16 = q16(light.kd);
    hdr.ks_q16 = q16(light.ks);
    hdr.clear_rgb = 0;
    hdr.n_runs = (uint32_t)n_runs;
    hdr.runs_off = sizeof(hdr);
    hdr.n_tris = (uint32_t)s.ntri;
    hdr.tris_off = (uint32_t)(sizeof(hdr) + n_runs * sizeof(runs[0]));
    hdr.total_bytes = (uint32_t)(hdr.tris_off + s.ntri * sizeof(*tris));
    if (strlen(res_name) >= BENCH_PATH_MAX || hdr.total_bytes > BENCH_BLOB_MAX) {
        free(tris);
        screen_free(&s);
        return tool_error(EXIT_INTERNAL, "%s: blob too large or result name too long", sc->name);
    }
    memcpy(hdr.out_path, res_name, strlen(res_name) + 1);
    f = fopen(path, "wb");
    if (f == NULL) {
        free(tris);
        screen_free(&s);
        return tool_error(EXIT_OUTPUT, "%s: %s", path, strerror(errno));
    }
    err = fwrite(&hdr, sizeof(hdr), 1, f) != 1 ||
          fwrite(runs, sizeof(runs[0]), n_runs, f) != n_runs ||
          fwrite(tris, sizeof(*tris), s.ntri, f) != s.ntri;
    err |= fclose(f) != 0;
    free(tris);
    screen_free(&s);
    if (err) {
        remove(path);
        return tool_error(EXIT_OUTPUT, "%s: write failed", path);
    }
    return 0;
}

/* ---- eval ---- */

struct ref_cache {
    int lit;
    int32_t n_q16;
    struct ref_image img;
};

static int
blob_valid(const uint8_t *buf, size_t len, const struct bench_blob_hdr **hdr)
{
    const struct bench_blob_hdr *h = (const void *)buf;

    if (len < sizeof(*h) || h->magic != BENCH_BLOB_MAGIC || h->version != BENCH_BLOB_VERSION ||
        h->total_bytes != len || h->width < 1 || h->width > BENCH_MAX_DIM || h->height < 1 ||
        h->height > BENCH_MAX_DIM || h->n_runs > BENCH_MAX_RUNS || h->runs_off != sizeof(*h) ||
        h->tris_off != sizeof(*h) + h->n_runs * sizeof(struct bench_blob_run) ||
        (uint64_t)h->tris_off + (uint64_t)h->n_tris * sizeof(struct bench_blob_tri) != len) {
        return 0;
    }
    *hdr = h;
    return 1;
}

/* The blob's triangles as the reference takes them. */
static struct ref_tri *
ref_tris(const struct bench_blob_hdr *h, const uint8_t *buf, int lit)
{
    const struct bench_blob_tri *bt = (const void *)(buf + h->tris_off);
    struct ref_tri *t = tool_calloc(h->n_tris ? h->n_tris : 1, sizeof(*t));
    uint32_t k;
    int v, c;

    for (k = 0; k < h->n_tris; k++) {
        t[k].lit = (uint8_t)lit;
        for (v = 0; v < 3; v++) {
            t[k].v[v].x = bt[k].v[v].x;
            t[k].v[v].y = bt[k].v[v].y;
            t[k].v[v].z = bt[k].v[v].z >> 8; /* Q0.32 -> the rasterizer's 24 bits */
            for (c = 0; c < 3; c++) {
                t[k].v[v].n[c] = (int16_t)bt[k].v[v].n[c];
                t[k].v[v].rgb[c] = (uint8_t)(bt[k].v[v].rgb >> (16 - 8 * c));
            }
        }
    }
    return t;
}

static const struct ref_image *
reference(struct ref_cache *cache, size_t *n_cache, const struct bench_blob_hdr *h,
          const struct ref_tri *lit_tris, const struct ref_tri *rgb_tris, int lit, int32_t n_q16,
          int *err)
{
    struct ref_material mat;
    struct ref_scene sc;
    size_t k;
    int c;

    for (k = 0; k < *n_cache; k++) {
        if (cache[k].lit == lit && (!lit || cache[k].n_q16 == n_q16)) {
            return &cache[k].img;
        }
    }
    if (*n_cache == MAX_REFS) {
        *err = -ENOSPC;
        return NULL;
    }
    mat.ka = h->ka_q16 / 65536.0;
    mat.kd = h->kd_q16 / 65536.0;
    mat.ks = h->ks_q16 / 65536.0;
    mat.n = n_q16 / 65536.0;
    for (c = 0; c < 3; c++) {
        mat.rgb[c] = (uint8_t)(h->rgb >> (16 - 8 * c));
    }
    memset(&sc, 0, sizeof(sc));
    sc.width = (int)h->width;
    sc.height = (int)h->height;
    for (c = 0; c < 3; c++) {
        sc.light[c] = h->light[c] / 16384.0;
        sc.background[c] = (uint8_t)(h->clear_rgb >> (16 - 8 * c));
    }
    sc.materials = &mat;
    sc.n_materials = 1;
    sc.tris = lit ? lit_tris : rgb_tris;
    sc.n_tris = h->n_tris;
    *err = ref_render(&sc, &cache[*n_cache].img);
    if (*err != 0) {
        return NULL;
    }
    cache[*n_cache].lit = lit;
    cache[*n_cache].n_q16 = n_q16;
    return &cache[(*n_cache)++].img;
}

/* Least-squares a + b x over (covered(t), instr(t)); NAN when ill-conditioned. */
static void
fit_setup(const uint32_t *instr, const uint64_t *cov, size_t n, double *a, double *b)
{
    double sx = 0, sy = 0, sxx = 0, sxy = 0, var;
    size_t k;

    *a = 0.0;
    *b = 0.0;
    if (n == 0) {
        return;
    }
    for (k = 0; k < n; k++) {
        double x = (double)cov[k], y = instr[k];

        sx += x;
        sy += y;
        sxx += x * x;
        sxy += x * y;
    }
    var = sxx - sx * sx / (double)n;
    /* With few triangles, or all of about the same size, the intercept is not determined:
     * say so (NAN) rather than print a number that only reflects noise. */
    if (n < 8 || !(var > 0.0) || sqrt(var / (double)n) < 0.1 * (sx / (double)n) + 1.0) {
        *a = NAN;
        *b = NAN;
        return;
    }
    *b = (sxy - sx * sy / (double)n) / var;
    *a = (sy - *b * sx) / (double)n;
}

static uint32_t
fnv1a(const uint8_t *p, size_t n)
{
    uint32_t h = 2166136261u;
    size_t k;

    for (k = 0; k < n; k++) {
        h = (h ^ p[k]) * 16777619u;
    }
    return h;
}

static void
rows_push(struct bench_rows *rows, const struct bench_row *r)
{
    rows->row = tool_grow(rows->row, rows->count, &rows->cap, 64, sizeof(*rows->row));
    rows->row[rows->count++] = *r;
}

int
bench_ref_png(const char *blob_path, double n, int lit, const char *png_path)
{
    struct ref_cache cache[1];
    const struct bench_blob_hdr *h;
    const struct ref_image *ref;
    struct ref_tri *lit_tris, *rgb_tris;
    uint8_t *blob = NULL;
    size_t blob_len = 0, n_cache = 0;
    int err = read_file(blob_path, BENCH_BLOB_MAX, &blob, &blob_len);

    if (err != 0 || !blob_valid(blob, blob_len, &h)) {
        free(blob);
        return tool_error(EXIT_INPUT, "%s: %s", blob_path,
                          err ? strerror(-err) : "not a valid bench blob");
    }
    lit_tris = ref_tris(h, blob, 1);
    rgb_tris = ref_tris(h, blob, 0);
    ref = reference(cache, &n_cache, h, lit_tris, rgb_tris, lit, q16(n), &err);
    if (ref != NULL) {
        err = ref_png_write(png_path, ref->rgb, ref->width, ref->height);
        ref_image_free(&cache[0].img);
        err = err ? tool_error(EXIT_OUTPUT, "%s: %s", png_path, strerror(-err)) : 0;
    } else {
        err = tool_error(EXIT_INPUT, "%s: reference: %s", blob_path, strerror(-err));
    }
    free(lit_tris);
    free(rgb_tris);
    free(blob);
    return err;
}

void
bench_rows_free(struct bench_rows *rows)
{
    free(rows->row);
    memset(rows, 0, sizeof(*rows));
}

/* DIR/SCENE-METHOD-N.png (the frame) and ...-diff.png (|frame - reference| x 16). */
static int
save_images(const char *dir, const struct bench_row *row, const struct ref_image *ref,
            const uint8_t *rgb, const struct ref_metrics_opts *mo)
{
    size_t px = (size_t)row->width * (size_t)row->height;
    uint8_t *diff = tool_calloc(px, 3);
    char path[1024];
    int err;

    snprintf(path, sizeof(path), "%s/%s-%s-%g.png", dir, row->scene->name, row->method, row->n);
    err = ref_png_write(path, rgb, row->width, row->height);
    if (err == 0) {
        err = ref_diff_image(ref, rgb, row->width, row->height, 16, mo, diff);
    }
    if (err == 0) {
        snprintf(path, sizeof(path), "%s/%s-%s-%g-diff.png", dir, row->scene->name, row->method,
                 row->n);
        err = ref_png_write(path, diff, row->width, row->height);
    }
    free(diff);
    return err != 0 ? tool_error(EXIT_OUTPUT, "%s: %s", path, strerror(-err)) : 0;
}

int
bench_eval(const struct bench_scene *sc, const char *blob_path, const char *res_path,
           const char *image_dir, struct bench_rows *rows)
{
    struct ref_cache cache[MAX_REFS];
    const struct bench_blob_hdr *h;
    const struct bench_res_hdr *rh;
    struct ref_tri *lit_tris = NULL, *rgb_tris = NULL;
    uint8_t *blob = NULL, *res = NULL;
    uint64_t *cov = NULL;
    size_t blob_len = 0, res_len = 0, n_cache = 0, px, per_run, k, off;
    int err, ret = 0;

    err = read_file(blob_path, BENCH_BLOB_MAX, &blob, &blob_len);
    if (err != 0 || !blob_valid(blob, blob_len, &h)) {
        free(blob);
        return tool_error(EXIT_INPUT, "%s: %s", blob_path,
                          err ? strerror(-err) : "not a valid bench blob");
    }
    px = (size_t)h->width * h->height;
    per_run = sizeof(struct bench_res_run) + (size_t)h->n_tris * 4 + px * 3;
    err = read_file(res_path, sizeof(*rh) + h->n_runs * per_run, &res, &res_len);
    rh = (const void *)res;
    if (err != 0 || res_len != sizeof(*rh) + h->n_runs * per_run || rh->magic != BENCH_RES_MAGIC ||
        rh->version != BENCH_BLOB_VERSION || rh->n_runs != h->n_runs || rh->n_tris != h->n_tris ||
        rh->width != h->width || rh->height != h->height) {
        ret = tool_error(EXIT_INPUT, "%s: %s", res_path,
                         err ? strerror(-err)
                             : (res_len >= sizeof(*rh) && rh->status != 0
                                    ? "the firmware stopped early (status in the header)"
                                    : "results do not match the blob (size, counts)"));
        goto out;
    }
    lit_tris = ref_tris(h, blob, 1);
    rgb_tris = ref_tris(h, blob, 0);
    cov = tool_calloc(h->n_tris ? h->n_tris : 1, sizeof(*cov));
    for (k = 0; k < h->n_tris; k++) {
        cov[k] = ref_tri_coverage(&lit_tris[k], (int)h->width, (int)h->height);
    }
    off = sizeof(*rh);
    for (k = 0; k < h->n_runs; k++, off += per_run) {
        const struct bench_blob_run *run = (const struct bench_blob_run *)(blob + h->runs_off) + k;
        const struct bench_res_run *rr = (const void *)(res + off);
        const uint32_t *instr = (const void *)(res + off + sizeof(*rr));
        const uint8_t *rgb = res + off + sizeof(*rr) + (size_t)h->n_tris * 4;
        struct ref_metrics_opts mo;
        const struct ref_image *ref;
        struct bench_row row;
        size_t t;
        int c, lit = run->method != SHADE_VERTEX;

        if (rr->method != run->method || rr->brdf != run->brdf || rr->n_q16 != run->n_q16 ||
            rr->mode != run->mode) {
            ret = tool_error(EXIT_INPUT, "%s: run %zu does not match the blob", res_path, k);
            goto out;
        }
        ref = reference(cache, &n_cache, h, lit_tris, rgb_tris, lit, run->n_q16, &err);
        if (ref == NULL) {
            ret = tool_error(EXIT_INTERNAL, "%s: reference: %s", sc->name, strerror(-err));
            goto out;
        }
        memset(&row, 0, sizeof(row));
        row.scene = sc;
        run_label(run->method, run->brdf, row.method, sizeof(row.method));
        row.n = run->n_q16 / 65536.0;
        row.mode = run->mode;
        row.width = (int)h->width;
        row.height = (int)h->height;
        row.triangles = h->n_tris;
        for (t = 0; t < px; t++) {
            row.pixels += ref->mask[t];
        }
        for (t = 0; t < h->n_tris; t++) {
            row.covered_sum += cov[t];
        }
        row.cpu_instr = rr->cpu_instr;
        row.cpu_instr_per_px = row.pixels ? (double)rr->cpu_instr / (double)row.pixels : 0.0;
        fit_setup(instr, cov, h->n_tris, &row.setup_instr_per_tri, &row.instr_per_px_marginal);
        row.raster_cycles = rr->raster_cycles;
        row.frame_cycles = rr->frame_cycles;
        memset(&mo, 0, sizeof(mo));
        for (c = 0; c < 3; c++) {
            mo.background[c] = (uint8_t)(h->clear_rgb >> (16 - 8 * c));
        }
        if (ref_metrics_compute(ref, rgb, row.width, row.height, &mo, &row.m) != 0) {
            ret = tool_error(EXIT_INTERNAL, "%s: metrics failed", sc->name);
            goto out;
        }
        row.status = rr->status;
        row.rast_pixels = rr->rast_pixels;
        row.rast_cmds = rr->rast_cmds;
        row.exact_evals = rr->exact_evals;
        row.cpu_pixels = rr->cpu_pixels;
        row.tris_culled = rr->tris_culled;
        for (t = 0; t < 12 && t < SHADE_METHOD_COUNT; t++) {
            row.used_methods |= rr->by_method[t] ? 1u << t : 0u;
        }
        row.fb_hash = fnv1a(rgb, px * 3);
        if (image_dir != NULL && row.mode == 0) {
            ret = save_images(image_dir, &row, ref, rgb, &mo);
            if (ret != 0) {
                goto out;
            }
        }
        rows_push(rows, &row);
    }
out:
    for (k = 0; k < n_cache; k++) {
        ref_image_free(&cache[k].img);
    }
    free(cov);
    free(lit_tris);
    free(rgb_tris);
    free(res);
    free(blob);
    return ret;
}
