/*
 * tests/shade/vectors_host.c - prints "crc KERNEL BRDF HEX" for every kernel x BRDF of
 * tests/shade/vectors.c (host build), for crc-match.sh to compare with QEMU's lines.
 */
#include <stdio.h>

#include "tests/shade/vectors.h"

/* retired instructions are meaningful only on the target (QEMU -icount) */
#define PRINT_TRI_INSTR 0

static uint8_t buf[3 * 160];

int
main(void)
{
    int k;
    int b;

    for (k = 0; k < VEC_KERNELS; k++) {
        for (b = 0; b < SHADE_BRDF_COUNT; b++) {
            printf("crc %s %s %08lx\n", vec_kernel_names[k], shade_brdf_name(b),
                   (unsigned long)vec_crc(k, b, buf));
        }
    }
    for (k = 0; k < SHADE_METHOD_COUNT; k++) {
        /* every method with the table BRDF; the per-pixel baseline with every BRDF */
        for (b = 0; b < SHADE_BRDF_COUNT; b++) {
            if (b == SHADE_BRDF_TABLE || k == SHADE_PHONG) {
                uint64_t instr = 0;
                uint32_t crc = vec_tri_crc(k, b, &instr);

                printf("tri %s %s %08lx\n", shade_method_name(k), shade_brdf_name(b),
                       (unsigned long)crc);
                if (PRINT_TRI_INSTR) {
                    printf("instr per frame (10 triangles, n = 1000) %s+%s: %lu\n",
                           shade_method_name(k), shade_brdf_name(b), (unsigned long)instr);
                }
            }
        }
    }
    return 0;
}
