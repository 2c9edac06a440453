/*
 * host-tools/bench/scenes.h - what the bench renders: the scenes, the methods and shininess
 * values each one runs, and the hard cases H1-H22 of the stability report.
 *
 * A scene is either a mesh (tristream's loader and camera: generated spheres and tori, or a
 * file of Debian's assimp-testmodels) or a screen-space triangle list built here. Either way it
 * is quantized to the wire record by tristream's quant_tri() and written as a blob (blob.h), so
 * the firmware and the reference receive the very same integers.
 */
#ifndef HOST_TOOLS_BENCH_SCENES_H
#define HOST_TOOLS_BENCH_SCENES_H

#include <stddef.h>

#include "host-tools/tristream/screen.h"

#define BENCH_MAX_NS 4

/* One set of methods: labels "METHOD" or "METHOD+BRDF" (docs/DESIGN.md 10 names). */
struct bench_methods {
    const char *const *labels;
    size_t count;
};

struct bench_scene {
    const char *name;
    const char *mesh;                   /* tristream mesh spec, or NULL: built by build() */
    int width, height;
    void (*build)(struct screen *s);    /* screen-space scenes (mesh == NULL) */
    const struct bench_methods *methods;
    double ns[BENCH_MAX_NS];            /* shininess values, 0-terminated */
    unsigned modes;                     /* bit m: also run every method in traversal mode m
                                           (the mode-0 run always happens) */
    int quick;                          /* 0: `make bench` only; 1: also `make bench-quick`;
                                           2: `make bench-quick` only */
    int hard;                           /* 0: a benchmark scene; k: hard case Hk */
    double rotate[3];                   /* model rotation for mesh scenes, degrees */
};

/* The table, in report order; *count receives its length. */
const struct bench_scene *bench_scenes(size_t *count);

/* The scene named name, or NULL. */
const struct bench_scene *bench_scene_find(const char *name);

/* The bench's light and material (docs/DESIGN.md 7 model): tristream's default light and colour
 * (200, 150, 90) with ka 0.1, kd 0.4, ks 0.5: a specular peak of 127.5 (as in docs/METHODS.md
 * 12, where Gouraud loses 123 of it at n = 1000) and no channel clamping at the highlight
 * (200 * 0.5 + 127.5 = 227.5 < 255), which would hide peak loss. */
void bench_light(struct screen_light *l);

/* Builds the screen-space scene s (width and height set) for sc. Mesh scenes are sorted far to
 * near (centroid depth). Since rasterizer interface 1.1 every method's pixels are z-tested
 * (TRI and z-tested PIXELS alike) and the reference uses a z buffer, so the order changes no
 * pixel; it is kept so that blobs, and so results, stay comparable with earlier runs. Returns 0 or an
 * EXIT_* code (tool.h) after printing why (mesh missing, nothing visible). */
int bench_scene_screen(const struct bench_scene *sc, struct screen *s);

#endif /* HOST_TOOLS_BENCH_SCENES_H */
