/*
 * tests/raster/scene_main.c: host program `rast_scene_host`: draws the fixed vertex-coloured
 * scene (rtest_scene) with the host model and prints "scene MODE crc XXXXXXXX" per traversal
 * mode; tests/raster/crc-match.sh compares these lines with the QEMU run of test_rast_target.
 */
#include <stdio.h>

#include "tests/raster/rtest.h"

int
main(void)
{
    struct rtest r;

    for (unsigned m = 0; m < 3; m++) {
        if (rtest_open(&r, RTEST_SCENE_W, RTEST_SCENE_H, 4096) != 0 ||
            rtest_scene(&r, m, RTEST_SCENE_TRIS) != 0) {
            fprintf(stderr, "rast_scene_host: the scene failed\n");
            return 1;
        }
        printf("scene %u crc %08x\n", m, (unsigned)rtest_crc(r.fb, RTEST_SCENE_W * RTEST_SCENE_H * 4));
    }
    return 0;
}
