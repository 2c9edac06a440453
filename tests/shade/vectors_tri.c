/*
 * tests/shade/vectors_tri.c - a fixed set of lit triangles through shade_triangle() (setup,
 * driver, rasterizer model), reduced to the framebuffer's CRC-32C per method and BRDF: the
 * host build and the rv32 build (QEMU, model behind trap-and-emulate) must agree bit for bit.
 * Integer only.
 */
#include "tests/shade/vectors.h"

#include <stdio.h>

#include "firmware/fixed/fxmath.h"
#include "hal/rast.h"
#include "hal/timer.h"
#include "tests/raster/rtest.h"

#define VT_W    96
#define VT_H    72
#define VT_TRIS 10

static struct rtest vt;

uint32_t
vec_tri_crc(int method, int brdf, uint64_t *instr)
{
    struct shade_ctx ctx;
    struct shade_material m;
    uint32_t seed = 0x7a11u;
    uint64_t t0;
    int err;
    int t;

    if (rtest_open(&vt, VT_W, VT_H, 1u << 14) != 0 || rtest_clear(&vt, 0x102030) != 0) {
        return 0;
    }
    shade_ctx_init(&ctx);
    ctx.method = (enum shade_method)method;
    ctx.brdf = (enum shade_brdf)brdf;
    vec_scene(3, &m, &ctx.light); /* n = 1000 */
    for (t = 0; t < VT_TRIS; t++) {
        struct shade_vertex v[3];
        int32_t cx = (int32_t)(rtest_rand(&seed) % (VT_W * 16));
        int32_t cy = (int32_t)(rtest_rand(&seed) % (VT_H * 16));
        int k;

        for (k = 0; k < 3; k++) {
            int32_t n[3];
            int32_t u[3];
            int c;

            v[k].x = cx + (int32_t)(rtest_rand(&seed) % 640) - 320;
            v[k].y = cy + (int32_t)(rtest_rand(&seed) % 640) - 320;
            v[k].z = rtest_rand(&seed);
            for (c = 0; c < 3; c++) {
                n[c] =
                    (ctx.light.h[c] >> 8) + (int32_t)(rtest_rand(&seed) % (1u << 21)) - (1 << 20);
            }
            (void)fx_normalize3(n, u);
            for (c = 0; c < 3; c++) {
                v[k].n[c] = (int16_t)(u[c] >> 16);
                v[k].rgb[c] = (uint8_t)rtest_rand(&seed);
            }
        }
        t0 = timer_instret64();
        err = shade_triangle(&ctx, &m, v, &vt.dev, &vt.cfg);
        *instr += timer_instret64() - t0;
        if (err < 0) {
            return 0;
        }
    }
    if (rast_kick(&vt.dev) < 0 || rast_finish(&vt.dev) < 0) {
        return 0;
    }
    return rtest_crc(vt.fb, (size_t)VT_W * VT_H * 4u);
}

void
vec_print_crcs(uint8_t *buf, int print_instr)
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
                if (print_instr) {
                    printf("instr per frame (10 triangles, n = 1000) %s+%s: %lu\n",
                           shade_method_name(k), shade_brdf_name(b), (unsigned long)instr);
                }
            }
        }
    }
}
