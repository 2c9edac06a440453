/*
 * tests/shade/vectors.h - deterministic integer-only inputs for the shading kernels, compiled
 * into the host program shade_vectors_host and the qemu-virt test test_shade_target, so that
 * tests/shade/crc-match.sh can compare their output CRCs (host and rv32 bit-identical).
 */
#ifndef TESTS_SHADE_VECTORS_H
#define TESTS_SHADE_VECTORS_H

#include <stdint.h>

#include "firmware/shade/span.h"

enum { VEC_GOURAUD, VEC_PHONG, VEC_DUFF, VEC_SLERP, VEC_SEGMENTS, VEC_BISECTION, VEC_KERNELS };
#define VEC_SPANS 24

extern const char *const vec_kernel_names[VEC_KERNELS];

/* Scene idx (0..3): material with n = 1, 1.5, 40, 1000 and a light. */
void vec_scene(int idx, struct shade_material *m, struct shade_light *lt);

/* Span i of width w: normals near H, spread up to ~0.6 rad. */
void vec_span(int i, int w, const struct shade_light *lt, struct shade_span_in *s);

/* Run one kernel (VEC_*) on s into rgb (3 * w bytes). */
void vec_run_kernel(int kernel, struct shade_env *env, const struct shade_span_in *s, uint8_t *rgb);

/* CRC-32C of every output byte (and exact-evaluation count) of kernel x brdf over all scenes and
 * VEC_SPANS spans; buf holds 3 * 160 bytes. */
uint32_t vec_crc(int kernel, int brdf, uint8_t *buf);

/* CRC-32C of the framebuffer after a fixed set of lit triangles through shade_triangle() with
 * method x brdf (tests/shade/vectors_tri.c); 0 on a bring-up or driver error. *instr grows by
 * the retired instructions spent inside shade_triangle(). */
uint32_t vec_tri_crc(int method, int brdf, uint64_t *instr);

/* Prints "crc KERNEL BRDF HEX" for every kernel x BRDF and "tri METHOD BRDF HEX" for every
 * method (table BRDF; phong with every BRDF), the lines crc-match.sh compares host to QEMU;
 * with print_instr, also the instructions per frame (meaningful on the target only). */
void vec_print_crcs(uint8_t *buf, int print_instr);

#endif /* TESTS_SHADE_VECTORS_H */
