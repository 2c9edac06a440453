/*
 * tests/mesh/test_retained_frame.c - retained frames against immediate frames of the same view,
 * through the host tool's own paths and the firmware's renderer on the rasterizer model:
 * immediate = view_project, stream_build, devmodel_render (every triangle, no pruning);
 * retained = rmesh_build, view_camera, rmesh_draw, retained_model_frame (the vertex stage, then
 * the same renderer). WusonOBJ (all 3,732 triangles) at 320 x 240, adaptive, from several
 * rotations and both camera fits (render's frame fit, spin's sphere fit).
 *
 * The bound (host-tools/tristream/rmesh.h, README.md): at most 1 in 100 of the lit pixels
 * differ, by at most 1 level, and the retained frame stays within 1 level of the double
 * reference (the adaptive method's goal). Measured when written, over the 8 views: 2 to 151
 * pixels differ (0.03 % to 0.62 % of those lit; the worst yaw 250 with the frame fit, 151 of
 * 26,230), never by more than 1 level; the retained frames are 0.51 to 0.69 levels from the
 * reference, as the immediate ones. Where they differ, the normals differ by an ulp of Q1.14
 * (the stage renormalizes its own transform), the two paths' culling tests disagree on slivers
 * and depth ties resolve differently (firmware/vertex/README.md "Retained against immediate").
 * A retained frame is also drawn twice to the same CRC (nothing carried over between frames).
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "firmware/shade/shade.h"
#include "host-tools/ref/metrics.h"
#include "host-tools/tristream/devmodel.h"
#include "host-tools/tristream/fb.h"
#include "host-tools/tristream/retained.h"
#include "host-tools/tristream/view.h"
#include "tests/target/check.h"
#include "tests/target/fbdiff.h"

#define MESH "/usr/share/assimp/models/OBJ/WusonOBJ.obj"

static struct mesh wuson;
static struct screen_light light;

static void
one_view(double yaw, enum view_fit fit, int *worst_d, double *worst_frac)
{
    struct view_opts v;
    struct view_camera vc;
    struct screen s;
    struct stream f;
    struct session_result im;
    struct rmesh q;
    struct msg_draw d;
    struct rframe rf, again;
    struct ref_scene rs;
    struct ref_image ref;
    struct ref_metrics m;
    uint8_t *rgb;
    size_t n, lit;
    int maxd;

    view_opts_default(&v);
    v.have_rotate = 1;
    v.rotate[1] = yaw;
    v.fit = fit;
    memset(&im, 0, sizeof(im));
    if (!CHECK(view_project(&wuson, &v, &s) == 0 && view_camera(&wuson, &v, &vc) == 0,
               "yaw %.0f fit %d: the view", yaw, fit)) {
        return;
    }
    stream_build(&f, &s, &light, SHADE_ADAPTIVE, SHADE_BRDF_TABLE);
    CHECK(devmodel_render(&f, &im) == 0, "  immediate frame (%zu records)", f.ntri);
    CHECK(rmesh_build(&q, &wuson, &light, SHADE_ADAPTIVE, SHADE_BRDF_TABLE, 320, 240, 0) == 0,
          "  the mesh quantized");
    rmesh_draw(&q, &vc, 7, &d);
    CHECK(retained_model_frame(&q, &d, &rf) == 0 && rf.fb_len == im.fb_len,
          "  retained frame (%lu records)", (unsigned long)rf.fr.tri_count);
    CHECK(retained_model_frame(&q, &d, &again) == 0 && again.fr.fb_crc == rf.fr.fb_crc,
          "  drawn again: the same CRC %08lx", (unsigned long)rf.fr.fb_crc);
    n = fb_diff(im.fb, rf.fb, im.fb_len, &maxd, &lit);
    CHECK(lit > 1000 && n * 100 <= lit && maxd <= 1,
          "  retained vs immediate: %zu of %zu lit pixels differ (bound 1/100), by %d levels "
          "(bound 1)", n, lit, maxd);
    *worst_d = maxd > *worst_d ? maxd : *worst_d;
    *worst_frac = (double)n / (double)lit > *worst_frac ? (double)n / (double)lit : *worst_frac;
    rgb = calloc((size_t)rf.fb_w * (size_t)rf.fb_h, 3);
    stream_ref_scene(&f, &rs);
    memset(&ref, 0, sizeof(ref));
    if (fb_to_rgb(rf.fb, rf.fb_len, rf.fb_w, rf.fb_h, rf.fb_bpp, rf.fb_format, rgb) == 0 &&
        ref_render(&rs, &ref) == 0 && ref_metrics_compute(&ref, rgb, rf.fb_w, rf.fb_h, NULL, &m) == 0) {
        CHECK(m.max_err[3] <= 1.0, "  retained frame within 1 level of the reference (%.3f)",
              m.max_err[3]);
    } else {
        CHECK(0, "  the reference of the view");
    }
    ref_image_free(&ref);
    stream_ref_scene_free(&rs);
    free(rgb);
    rframe_free(&rf);
    rframe_free(&again);
    rmesh_free(&q);
    free(im.fb);
    stream_free(&f);
    screen_free(&s);
}

int
main(void)
{
    static const double yaws[] = {0, 40, 150, 250};
    int worst_d = 0;
    double worst_frac = 0;

    if (mesh_load(MESH, &wuson) != 0) {
        printf("# %s is not installed (assimp-testmodels): nothing to test\n", MESH);
        return check_done();
    }
    screen_light_default(&light);
    for (size_t i = 0; i < sizeof(yaws) / sizeof(yaws[0]); i++) {
        one_view(yaws[i], VIEW_FIT_FRAME, &worst_d, &worst_frac);
        one_view(yaws[i], VIEW_FIT_SPHERE, &worst_d, &worst_frac);
    }
    printf("# worst: %.3f %% of the lit pixels differ, by %d levels at most\n", 100 * worst_frac,
           worst_d);
    mesh_free(&wuson);
    return check_done();
}
