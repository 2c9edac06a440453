/*
 * host-tools/bench/main.c - the bench's host program (build/host/bench). The QEMU runs between
 * `gen` and `eval` are driven by host-tools/bench/run.sh:
 *
 *   bench list [--quick]                  scene names of the full (or quick) set
 *   bench addr                            the guest address of the blob (for QEMU's loader)
 *   bench mesh SPEC                       "TRIANGLES VERTICES" of a mesh as tristream loads it
 *                                         (retained.sh: the vertices a retained upload carries)
 *   bench gen SCENE BLOB RESULT_NAME      write SCENE's blob (the firmware writes RESULT_NAME)
 *   bench ref BLOB N|vertex OUT.png       the reference of a blob (to look at a scene)
 *   bench eval DIR [--quick] [--cpi N] [--qemu TEXT] [--command TEXT] [--images IMGDIR]
 *                                         read DIR/SCENE.blob and DIR/SCENE.res for the set,
 *                                         write results.csv, stability.csv, report.md,
 *                                         stability.md, pareto.dat and pareto.gp into DIR
 *                                         (--images: every frame and its difference image)
 *
 * Exit codes (tristream's tool.h): 0, 2 usage, 3 bad input files, 4 output, 1 internal.
 * Failing hard cases do not change the exit code of eval; they are in stability.md and on
 * stdout ("hard cases: N of M pass").
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "host-tools/bench/blob.h"
#include "host-tools/bench/eval.h"
#include "host-tools/bench/report.h"
#include "host-tools/bench/scenes.h"
#include "host-tools/tristream/mesh.h"
#include "host-tools/tristream/tool.h"

static int
usage(void)
{
    fputs("usage: bench list [--quick]\n"
          "       bench addr\n"
          "       bench mesh SPEC\n"
          "       bench gen SCENE BLOB RESULT_NAME\n"
          "       bench ref BLOB N|vertex OUT.png\n"
          "       bench eval DIR [--quick] [--cpi N] [--qemu TEXT] [--command TEXT]"
          " [--images IMGDIR]\n",
          stderr);
    return EXIT_USAGE;
}

static int
in_set(const struct bench_scene *sc, int quick)
{
    return quick ? sc->quick != 0 : sc->quick != 2;
}

static int
cmd_list(int quick)
{
    const struct bench_scene *sc;
    size_t n, k;

    sc = bench_scenes(&n);
    for (k = 0; k < n; k++) {
        if (in_set(&sc[k], quick)) {
            printf("%s\n", sc[k].name);
        }
    }
    return EXIT_OK;
}

static int
cmd_eval(int argc, char **argv)
{
    struct bench_facts facts = {"make bench", "unknown", "rv32imac, -icount shift=0", 1};
    struct bench_rows rows = {0};
    const struct bench_scene *sc;
    const char *dir = argv[0];
    size_t n, k, hard_runs = 0;
    const char *images = NULL;
    int quick = 0, failed = 0, err = 0, i;

    for (i = 1; i < argc; i++) {
        if (strcmp(argv[i], "--quick") == 0) {
            quick = 1;
        } else if (strcmp(argv[i], "--cpi") == 0 && i + 1 < argc) {
            char *end;
            long v = strtol(argv[++i], &end, 10);

            if (*end != 0 || v < 1 || v > 64) {
                return tool_error(EXIT_USAGE, "--cpi: expected 1..64, got '%s'", argv[i]);
            }
            facts.cpi = (unsigned)v;
        } else if (strcmp(argv[i], "--images") == 0 && i + 1 < argc) {
            images = argv[++i];
        } else if (strcmp(argv[i], "--qemu") == 0 && i + 1 < argc) {
            facts.qemu = argv[++i];
        } else if (strcmp(argv[i], "--command") == 0 && i + 1 < argc) {
            facts.command = argv[++i];
        } else {
            return usage();
        }
    }
    sc = bench_scenes(&n);
    for (k = 0; k < n && err == 0; k++) {
        char blob[1024], res[1024];

        if (!in_set(&sc[k], quick)) {
            continue;
        }
        snprintf(blob, sizeof(blob), "%s/%s.blob", dir, sc[k].name);
        snprintf(res, sizeof(res), "%s/%s.res", dir, sc[k].name);
        err = bench_eval(&sc[k], blob, res, images, &rows);
        hard_runs += sc[k].hard != 0;
    }
    if (err == 0) {
        err = bench_report(&rows, dir, &facts, &failed);
    }
    if (err == 0) {
        printf("bench: %zu rows; hard-case scenes %zu; hard cases failing: %d (see %s/stability.md)\n",
               rows.count, hard_runs, failed, dir);
    }
    bench_rows_free(&rows);
    return err;
}

/* The counts of SPEC (a mesh file or generated shape) after tristream's loader: triangles and
 * vertices (assimp's identical vertices joined), the sizes a retained upload carries. */
static int
cmd_mesh(const char *spec)
{
    struct mesh m;
    int err;

    memset(&m, 0, sizeof(m));
    err = mesh_load(spec, &m);
    if (err == 0) {
        printf("%zu %zu\n", m.ntri, m.nvert);
        mesh_free(&m);
    }
    return err;
}

int
main(int argc, char **argv)
{
    tool_progname = "bench";
    if (argc >= 2 && strcmp(argv[1], "list") == 0) {
        if (argc == 2 || (argc == 3 && strcmp(argv[2], "--quick") == 0)) {
            return cmd_list(argc == 3);
        }
        return usage();
    }
    if (argc == 2 && strcmp(argv[1], "addr") == 0) {
        printf("0x%08x\n", (unsigned)BENCH_BLOB_ADDR);
        return EXIT_OK;
    }
    if (argc == 3 && strcmp(argv[1], "mesh") == 0) {
        return cmd_mesh(argv[2]);
    }
    if (argc == 5 && strcmp(argv[1], "gen") == 0) {
        const struct bench_scene *sc = bench_scene_find(argv[2]);

        if (sc == NULL) {
            return tool_error(EXIT_USAGE, "unknown scene '%s' (bench list)", argv[2]);
        }
        return bench_gen(sc, argv[3], argv[4]);
    }
    if (argc == 5 && strcmp(argv[1], "ref") == 0) {
        int lit = strcmp(argv[3], "vertex") != 0;
        double n = lit ? strtod(argv[3], NULL) : 1.0;

        if (!(n >= 1.0 && n <= 1000.0)) {
            return tool_error(EXIT_USAGE, "ref: N must be in [1, 1000] or 'vertex'");
        }
        return bench_ref_png(argv[2], n, lit, argv[4]);
    }
    if (argc >= 3 && strcmp(argv[1], "eval") == 0) {
        return cmd_eval(argc - 2, argv + 2);
    }
    return usage();
}
