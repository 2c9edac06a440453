/*
 * host-tools/bench/eval.h - one row of the bench: a scene rendered by one method at one n,
 * measured by the firmware under QEMU and compared with the double reference.
 *
 * Definitions of the columns (docs/DESIGN.md 10; the README states them for users):
 *   pixels               pixels the reference covers (after the depth test)
 *   cpu_instr            retired instructions of the frame (bench_res_run.cpu_instr)
 *   cpu_instr_per_px     cpu_instr / pixels
 *   setup_instr_per_tri  intercept of the least-squares line instr(t) = a + b * covered(t) over
 *                        the scene's triangles (covered(t): pixel centres of t in the
 *                        framebuffer, before z); b is the marginal cost of a pixel. "nan"
 *                        when the fit is not determined (fewer than 8 triangles, or their
 *                        sizes spread by less than 10 % of the mean)
 *   raster_cycles        the rasterizer's modelled busy cycles
 *   frame_cycles         the frame's overlap-aware length in cycles (CPU and rasterizer)
 *   error columns        metrics.h (against the exact reference, 8-bit levels)
 */
#ifndef HOST_TOOLS_BENCH_EVAL_H
#define HOST_TOOLS_BENCH_EVAL_H

#include <stddef.h>
#include <stdint.h>

#include "host-tools/bench/scenes.h"
#include "host-tools/ref/metrics.h"

struct bench_row {
    const struct bench_scene *scene;
    char method[48];            /* "METHOD" or "METHOD+BRDF" */
    double n;
    uint32_t mode;              /* rasterizer traversal mode */
    int width, height;
    size_t triangles;
    uint64_t pixels;
    uint64_t covered_sum;       /* sum over triangles of covered(t) */
    uint64_t cpu_instr;
    double cpu_instr_per_px;
    double setup_instr_per_tri;
    double instr_per_px_marginal;
    uint64_t raster_cycles, frame_cycles;
    struct ref_metrics m;
    int status;                 /* the firmware's status for this frame */
    uint32_t rast_pixels, rast_cmds, exact_evals, cpu_pixels, tris_culled;
    uint32_t used_methods;      /* bit per method the adaptive plan actually used */
    uint32_t fb_hash;           /* FNV-1a of the frame's RGB bytes */
};

struct bench_rows {
    struct bench_row *row;
    size_t count, cap;
};

/* Writes the scene blob for sc to path (the results file name res_name is stored in it).
 * Returns 0 or an EXIT_* code after printing why. */
int bench_gen(const struct bench_scene *sc, const char *path, const char *res_name);

/* Reads blob_path and res_path (both validated: nothing is trusted), renders the references
 * and appends one row per run to rows. With image_dir (else NULL), also writes each frame and
 * its difference image there as PNG. Returns 0 or an EXIT_* code after printing why. */
int bench_eval(const struct bench_scene *sc, const char *blob_path, const char *res_path,
               const char *image_dir, struct bench_rows *rows);

/* Renders the reference of a blob (lit at shininess n, or its vertex colours) to a PNG.
 * Returns 0 or an EXIT_* code after printing why. */
int bench_ref_png(const char *blob_path, double n, int lit, const char *png_path);

void bench_rows_free(struct bench_rows *rows);

#endif /* HOST_TOOLS_BENCH_EVAL_H */
