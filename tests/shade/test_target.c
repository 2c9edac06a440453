/*
 * tests/shade/test_target.c (qemu-virt) - the shading kernels compiled for rv32imac:
 *  1. prints "crc KERNEL BRDF HEX" for the inputs of tests/shade/vectors.c (crc-match.sh checks
 *     them against the host build: bit-identical results);
 *  2. measures retired instructions per pixel of each span kernel under -icount shift=0
 *     (timer_instret64 around the span loops, emulation excluded), separating the per-span setup
 *     from the per-pixel cost by two widths, and checks that slerp needs >= 40 % fewer
 *     instructions per pixel than the classic Phong baseline (table BRDF; the docs/METHODS.md 13
 *     claim and the goal), and span_duff >= 30 % fewer.
 */
#include <stdio.h>

#include "hal/timer.h"
#include "tests/shade/vectors.h"

/* retired instructions are meaningful only on the target (QEMU -icount) */
#define PRINT_TRI_INSTR 1
#include "tests/target/check.h"

#define W_SHORT 32
#define W_LONG  256
#define REPS    8

static uint8_t buf[3 * 512];

/* instructions for REPS spans of width w of kernel x brdf on scene 2 (n = 40) */
static uint64_t
instr_for(int kernel, int brdf, int sc, int w)
{
    struct shade_material m;
    struct shade_light lt;
    struct shade_span_in s[REPS];
    uint64_t t0;
    uint64_t t1;
    int i;

    vec_scene(sc, &m, &lt);
    for (i = 0; i < REPS; i++) {
        vec_span(100 + i, w, &lt, &s[i]);
    }
    t0 = timer_instret64();
    for (i = 0; i < REPS; i++) {
        struct shade_env env = {&m, (enum shade_brdf)brdf, &lt, 1 << 15, 0};

        vec_run_kernel(kernel, &env, &s[i], buf);
    }
    t1 = timer_instret64();
    return t1 - t0;
}

int
main(void)
{
    static const int scenes[2] = {2, 3}; /* n = 40 and n = 1000 */
    unsigned per_px[VEC_KERNELS][2];
    int k;
    int b;
    int si;

    vec_print_crcs(buf, PRINT_TRI_INSTR);
    for (si = 0; si < 2; si++) {
        for (k = 0; k < VEC_KERNELS; k++) {
            uint64_t a = instr_for(k, SHADE_BRDF_TABLE, scenes[si], W_SHORT);
            uint64_t c = instr_for(k, SHADE_BRDF_TABLE, scenes[si], W_LONG);
            uint64_t px = (c - a) * 10 / ((uint64_t)REPS * (W_LONG - W_SHORT));
            uint64_t setup = a / REPS - (px * W_SHORT) / 10;

            per_px[k][si] = (unsigned)px;
            printf("instr %s+table n=%s: %u.%u per pixel, %u per span (setup)\n",
                   vec_kernel_names[k], si == 0 ? "40" : "1000", (unsigned)(px / 10),
                   (unsigned)(px % 10), (unsigned)setup);
        }
    }
    for (b = 0; b < SHADE_BRDF_COUNT; b++) {
        uint64_t a = instr_for(VEC_PHONG, b, 2, W_SHORT);
        uint64_t c = instr_for(VEC_PHONG, b, 2, W_LONG);

        printf("instr phong+%s n=40: %u per pixel\n", shade_brdf_name(b),
               (unsigned)((c - a) / ((uint64_t)REPS * (W_LONG - W_SHORT))));
    }
    for (si = 0; si < 2; si++) {
        /* The goal is >= 40 % fewer (docs/METHODS.md 13), amortized piece ends included (slerp's
         * pieces between exact normals follow the renormalized-lerp reference, H8): measured
         * 49.0 / 48.6 % fewer at n = 40 / 1000 (firmware/shade/README.md). */
        CHECK(per_px[VEC_SLERP][si] * 10 <= per_px[VEC_PHONG][si] * 6,
              "slerp >= 40 %% fewer instructions per pixel than phong (n=%s): %u.%u vs %u.%u",
              si == 0 ? "40" : "1000", per_px[VEC_SLERP][si] / 10, per_px[VEC_SLERP][si] % 10,
              per_px[VEC_PHONG][si] / 10, per_px[VEC_PHONG][si] % 10);
        /* Duff's exact reformulation, the adaptive plan's per-pixel kernel: measured 78.6 / 73.0
         * against 144.4 / 138.8 (46 / 47 % fewer) */
        CHECK(per_px[VEC_DUFF][si] * 10 <= per_px[VEC_PHONG][si] * 7,
              "duff >= 30 %% fewer instructions per pixel than phong (n=%s): %u.%u vs %u.%u",
              si == 0 ? "40" : "1000", per_px[VEC_DUFF][si] / 10, per_px[VEC_DUFF][si] % 10,
              per_px[VEC_PHONG][si] / 10, per_px[VEC_PHONG][si] % 10);
        CHECK(per_px[VEC_GOURAUD][si] < per_px[VEC_SLERP][si],
              "gouraud span is the cheapest (n=%s)", si == 0 ? "40" : "1000");
    }
    return check_done();
}
