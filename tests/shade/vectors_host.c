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
    vec_print_crcs(buf, PRINT_TRI_INSTR);
    return 0;
}
