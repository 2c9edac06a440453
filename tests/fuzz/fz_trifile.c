/*
 * tests/fuzz/fz_trifile.c - harness "trifile": the .tri text loader of tristream
 * (host-tools/tristream/trifile.c) on arbitrary text. Oracles, besides ASan/UBSan: the loader
 * returns 0 or EXIT_INPUT (never crashes, never another code), and a scene it accepts obeys
 * trifile.h: a framebuffer size within 1..SCREEN_MAX_DIM, every vertex finite, inside the guard
 * band, z in [0, 1], colours in 0..255, normals unit length.
 */
#include <math.h>

#include "host-tools/tristream/screen.h"
#include "host-tools/tristream/tool.h"
#include "host-tools/tristream/trifile.h"
#include "host-tools/tristream/view.h"
#include "tests/fuzz/fuzz.h"
#include "tests/fuzz/lib_file.h"

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    struct screen s;
    int rc = trifile_load(fz_file_put(data, size, ".tri"), 64, 48, 0, &s);

    FZ_CHECK(rc == 0 || rc == EXIT_INPUT, "trifile_load returned %d", rc);
    if (rc != 0) {
        return 0;
    }
    FZ_CHECK(s.width >= 1 && s.width <= SCREEN_MAX_DIM && s.height >= 1 &&
                 s.height <= SCREEN_MAX_DIM && s.ntri <= s.cap,
             "scene %dx%d with %zu of %zu triangles", s.width, s.height, s.ntri, s.cap);
    for (size_t i = 0; i < s.ntri; i++) {
        const struct screen_tri *t = &s.tri[i];

        for (int k = 0; k < 3; k++) {
            const struct screen_vertex *v = &t->v[k];

            FZ_CHECK(isfinite(v->x) && isfinite(v->y) && v->x >= -VIEW_GUARD &&
                         v->x <= s.width + VIEW_GUARD && v->y >= -VIEW_GUARD &&
                         v->y <= s.height + VIEW_GUARD && v->z >= 0.0 && v->z <= 1.0,
                     "triangle %zu vertex %d at (%g, %g, %g)", i, k, v->x, v->y, v->z);
            if (t->kind == SCREEN_TRI_COLOR) {
                for (int c = 0; c < 3; c++) {
                    FZ_CHECK(v->rgb[c] >= 0.0 && v->rgb[c] <= 255.0,
                             "triangle %zu colour %g", i, v->rgb[c]);
                }
            } else {
                double l = sqrt(v->n[0] * v->n[0] + v->n[1] * v->n[1] + v->n[2] * v->n[2]);

                FZ_CHECK(fabs(l - 1.0) < 1e-9, "triangle %zu normal of length %g", i, l);
            }
        }
    }
    screen_free(&s);
    return 0;
}
