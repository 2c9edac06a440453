/*
 * host-tools/bench/report.h - the bench's output files, from the rows of every scene:
 *   results.csv    benchmark scenes, the docs/DESIGN.md 10 columns, in that order
 *   stability.csv  the hard-case rows (same columns + mode, status, stray_px, rast_pixels, hash)
 *   report.md      tables, the cheapest method per error level, what dominates each cost,
 *                  the paper's claims and the project's goals next to the measurements
 *   stability.md   H1-H22 with the measured result, the bound and pass/fail
 *   summary.md     the per-method table of host-tools/bench/README.md (make bench-readme)
 *   pareto.dat, pareto.gp   gnuplot input for pareto.png (the script runs gnuplot)
 */
#ifndef HOST_TOOLS_BENCH_REPORT_H
#define HOST_TOOLS_BENCH_REPORT_H

#include "host-tools/bench/eval.h"

/* Facts printed in the report header (how to reproduce the numbers). */
struct bench_facts {
    const char *command;   /* e.g. "make bench" */
    const char *qemu;      /* `qemu-system-riscv32 --version` first line */
    const char *isa;       /* e.g. "rv32imac, -icount shift=0" */
    unsigned cpi;          /* cycles per instruction assumed by frame_cycles */
};

/* Writes every file into dir. Returns 0 or EXIT_OUTPUT after printing why; *failed receives
 * the number of hard cases that failed. */
int bench_report(const struct bench_rows *rows, const char *dir, const struct bench_facts *f,
                 int *failed);

#endif /* HOST_TOOLS_BENCH_REPORT_H */
