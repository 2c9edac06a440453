/*
 * host-tools/bench/blob.h - the two files exchanged between the bench host program and the
 * bench firmware image (tests/bench/bench_fw.c) running in QEMU. Integer only (compiled for
 * rv32 and the host; both little-endian, all fields 32-bit aligned, sizes checked below).
 *
 * 1. The scene blob, written by the host and loaded into guest RAM at BENCH_BLOB_ADDR with
 *    QEMU's `-device loader,file=BLOB,addr=BENCH_BLOB_ADDR,force-raw=on`:
 *        struct bench_blob_hdr
 *        struct bench_blob_run  runs[n_runs]     at runs_off
 *        struct bench_blob_tri  tris[n_tris]     at tris_off
 *    Every run renders every triangle with one method, BRDF and shininess n, in one frame.
 *
 * 2. The results file, written by the guest through semihosting (picolibc's fopen/fwrite) to
 *    out_path, relative to QEMU's working directory:
 *        struct bench_res_hdr
 *        per run: struct bench_res_run, uint32_t tri_instr[n_tris], uint8_t rgb[w * h * 3]
 *    tri_instr[t] is the instructions shade_triangle() retired for triangle t.
 */
#ifndef HOST_TOOLS_BENCH_BLOB_H
#define HOST_TOOLS_BENCH_BLOB_H

#include <stdint.h>

#define BENCH_BLOB_MAGIC   0x48434e42u /* "BNCH" */
#define BENCH_RES_MAGIC    0x53455242u /* "BRES" */
#define BENCH_BLOB_VERSION 1u
/* Guest RAM on qemu-virt is 0x80000000 + 128 MiB; the image's data, bss and heap start at
 * 0x80200000 and stay far below this address; the stack is at the top of RAM. */
#define BENCH_BLOB_ADDR    0x86000000u
#define BENCH_BLOB_MAX     (24u << 20)
#define BENCH_MAX_RUNS     256u
#define BENCH_MAX_DIM      2048u
#define BENCH_PATH_MAX     120u

/* Run flags. */
#define BENCH_RUN_CULL_BACK (1u << 0) /* drop back faces (meshes; the host already culled) */

struct bench_blob_run {
    uint32_t method;   /* enum shade_method */
    uint32_t brdf;     /* enum shade_brdf */
    int32_t n_q16;     /* shininess, Q16.16, [1, 1000] */
    uint32_t mode;     /* rasterizer traversal mode (RAST_MODE_*) */
};

struct bench_blob_vertex {
    int32_t x, y;      /* Q12.4 */
    uint32_t z;        /* Q0.32 (the rasterizer keeps the top 24 bits) */
    int32_t n[3];      /* Q1.14 */
    uint32_t rgb;      /* 0x00RRGGBB vertex colour (vertex method) */
};

struct bench_blob_tri {
    struct bench_blob_vertex v[3];
};

struct bench_blob_hdr {
    uint32_t magic, version;
    uint32_t total_bytes;          /* the whole blob */
    uint32_t width, height;        /* framebuffer */
    int32_t light[3];              /* direction toward the light, Q1.14 (normalized by shade) */
    uint32_t rgb;                  /* material colour 0x00RRGGBB */
    int32_t ka_q16, kd_q16, ks_q16;
    uint32_t clear_rgb;            /* background */
    uint32_t flags;                /* BENCH_RUN_* for every run */
    uint32_t n_runs, runs_off;
    uint32_t n_tris, tris_off;
    char out_path[BENCH_PATH_MAX]; /* NUL-terminated */
};

struct bench_res_hdr {
    uint32_t magic, version;
    uint32_t n_runs, n_tris, width, height;
    int32_t status;                /* 0, or the negative errno that stopped the bench */
    uint32_t reserved;
};

struct bench_res_run {
    uint32_t method, brdf;
    int32_t n_q16;
    int32_t status;                /* 0 or a negative errno (the frame is then incomplete) */
    uint32_t mode;
    uint32_t tris_culled;
    uint64_t cpu_instr;            /* whole frame: every shade_triangle, the kicks and the final
                                      fence submission; not the clear, not the wait */
    uint64_t frame_cycles;         /* from the frame's first instruction to the modelled
                                      completion of its last command (overlap-aware) */
    uint64_t raster_cycles;        /* PERF_BUSY delta: the rasterizer's modelled busy cycles */
    uint32_t rast_pixels;          /* PERF_PIXELS delta */
    uint32_t rast_cmds;            /* PERF_CMDS delta */
    uint32_t exact_evals;          /* shade_stats: full lighting evaluations */
    uint32_t cpu_pixels;           /* shade_stats: pixels shaded on the CPU */
    uint32_t by_method[12];        /* triangles per method actually used (adaptive) */
    uint32_t instr_overhead;       /* instructions of one empty measurement, subtracted */
    uint32_t reserved;
};

_Static_assert(sizeof(struct bench_blob_run) == 16, "blob layout");
_Static_assert(sizeof(struct bench_blob_tri) == 84, "blob layout");
_Static_assert(sizeof(struct bench_blob_hdr) == 72 + BENCH_PATH_MAX, "blob layout");
_Static_assert(sizeof(struct bench_res_hdr) == 32, "results layout");
_Static_assert(sizeof(struct bench_res_run) == 120, "results layout");

#endif /* HOST_TOOLS_BENCH_BLOB_H */
