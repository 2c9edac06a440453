/*
 * tests/raster/rtest.h: shared helpers of the rasterizer tests (host and qemu-virt): bring-up of
 * driver + model on a DMA framebuffer, a deterministic PRNG, random triangles, the independent
 * brute-force coverage reference, and the framebuffer CRC (CRC-32C).
 */
#ifndef TESTS_RASTER_RTEST_H
#define TESTS_RASTER_RTEST_H

#include <stddef.h>
#include <stdint.h>

#include "firmware/setup/setup.h"
#include "hal/rast.h"

struct rtest {
    struct rast_dev dev;
    uint32_t *fb;    /* XRGB8888, w * h */
    uint32_t *zb;
    uint32_t *ring;
    int w, h;
    struct setup_cfg cfg;
};

/* The device's MMIO base on this build (host seam or the board). */
uintptr_t rtest_base(void);

/* Frees all DMA memory, allocates a w x h XRGB8888 framebuffer + z buffer + ring, probes and
 * initializes the driver; cfg gets the full-screen scissor, no culling, serial mode. 0 or -errno. */
int rtest_open(struct rtest *r, int w, int h, uint32_t ring_words);

/* xorshift32; *s must not be 0 */
uint32_t rtest_rand(uint32_t *s);

/* A random triangle with vertices in [-margin, w + margin) x [-margin, h + margin) pixels,
 * its extent at most size pixels, random colours and depth. */
void rtest_random_tri(uint32_t *s, struct setup_vertex v[3], int w, int h, int margin, int size);

/*
 * The reference: is the centre of pixel (i, j) covered by triangle v under the top-left rule?
 * Written independently of setup and the model (orientation by the sign of the area, edge tests
 * by cross products from the vertices, top/left by the position of the third vertex). 0 for a
 * zero-area triangle.
 */
int rtest_ref_covered(const struct setup_vertex v[3], int i, int j);

/* CRC-32C of n bytes. */
uint32_t rtest_crc(const void *p, size_t n);

/* Submits a CLEAR of the whole framebuffer (colour, depth far), kicks and waits. 0 or -errno. */
int rtest_clear(struct rtest *r, uint32_t rgb);

/* The fixed scene: size and triangle count shared by the host and the QEMU run. */
#define RTEST_SCENE_W    160
#define RTEST_SCENE_H    120
#define RTEST_SCENE_TRIS 400

/* The fixed vertex-coloured scene of the host/QEMU CRC comparison: n triangles drawn with mode. */
int rtest_scene(struct rtest *r, uint32_t mode, int ntris);

#endif /* TESTS_RASTER_RTEST_H */
