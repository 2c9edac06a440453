/*
 * tests/vertex/test_frame.c - the vertex stage plugged into the frame renderer unchanged:
 * vx_draw's records go straight to frame_draw() (firmware/app/frame.c, the shading kernels,
 * setup and the rasterizer model behind the MMIO seam, as `tristream render --model` runs it).
 * WusonOBJ at 320 x 240 is rendered twice per method, immediate (the host tool's view.c and
 * quant.c records) and retained (this stage from the integer mesh): the frames must agree but
 * for a few pixels (at most 1 in 500 of those lit: the slivers the two culling tests treat
 * differently, README.md, and depth ties), and
 * frame_draw must accept every record of the stage (no coordinate outside the guard band), also
 * with the eye inside the mesh and close to it.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "firmware/app/frame.h"
#include "firmware/app/scene.h"
#include "firmware/shade/shade.h"
#include "host-tools/tristream/quant.h"
#include "host-tools/tristream/view.h"
#include "tests/target/check.h"
#include "tests/vertex/vref.h"
#include "tests/target/fbdiff.h"

#define MESH   "/usr/share/assimp/models/OBJ/WusonOBJ.obj"
#define EXTENT (1 << 26)

struct to_frame {
    const struct scene *sc;
    uint32_t sent, refused;
};

static int
to_frame(void *ctx, const struct msg_tri *t)
{
    struct to_frame *f = ctx;

    f->sent++;
    f->refused += frame_draw(f->sc, t) != 0;
    return 0;
}

/* Renders into *fb (malloc'd copy); returns frame_end's value. */
static int
finish(uint8_t **fb, size_t *len)
{
    struct msg_frame_result res;
    const uint8_t *p;
    int rc = frame_end(&res);

    p = frame_fb(len);
    *fb = malloc(*len);
    memcpy(*fb, p, *len);
    return rc;
}

static struct vx_vert *slots;

static void
retained(const struct scene *sc, const struct vref_mesh *q, const struct vref_camera *cam,
         struct to_frame *f, struct vx_stats *st)
{
    struct vx_modelview mv;
    struct vx_projection pr;
    struct vx_view v;
    struct vx_cache c;

    vref_matrices(q, cam, 1.0, &mv, &pr);
    (void)vx_view_prepare(&v, &q->m, &mv, &pr);
    (void)vx_cache_init(&c, slots, 4096);
    f->sc = sc;
    f->sent = f->refused = 0;
    (void)vx_draw(&q->m, &v, &c, to_frame, f, st);
}

int
main(void)
{
    static const uint8_t methods[] = {MSG_SHADE_GOURAUD, MSG_SHADE_PHONG, MSG_SHADE_ADAPTIVE};
    struct mesh d;
    struct vref_mesh q;
    struct vref_camera cam;
    struct view_opts o;
    struct screen s;
    struct scene sc;
    uint32_t id, ver;
    int rc;

    rc = frame_init(&id, &ver);
    CHECK(rc == 0, "the rasterizer model probes");
    if (rc != 0 || mesh_load(MESH, &d) != 0 || vref_mesh_from(&q, &d, EXTENT, 0) != 0) {
        CHECK(0, "WusonOBJ loads");
        return check_done() != 0;
    }
    slots = calloc(4096, sizeof(*slots));
    vref_fit(&d, 320, 240, &cam);
    view_opts_default(&o);
    o.fit = VIEW_FIT_SPHERE; /* the camera vref_fit builds */
    rc = view_project(&d, &o, &s);
    CHECK(rc == 0, "the host tool projects WusonOBJ (%zu records)", s.ntri);
    scene_init(&sc);
    for (size_t mi = 0; mi < sizeof(methods); mi++) {
        uint8_t *imm, *ret;
        size_t len, len2, lit, nd;
        struct to_frame f;
        struct vx_stats st;
        int maxd, refused = 0;

        sc.method = methods[mi];
        rc = frame_begin(&sc, MSG_BEGIN_CLEAR_COLOR | MSG_BEGIN_CLEAR_DEPTH);
        for (size_t i = 0; i < s.ntri; i++) {
            struct msg_tri t;

            quant_tri(&s.tri[i], &t);
            refused += frame_draw(&sc, &t) != 0;
        }
        rc |= finish(&imm, &len);
        rc |= frame_begin(&sc, MSG_BEGIN_CLEAR_COLOR | MSG_BEGIN_CLEAR_DEPTH);
        retained(&sc, &q, &cam, &f, &st);
        rc |= finish(&ret, &len2);
        nd = fb_diff(imm, ret, len, &maxd, &lit);
        CHECK(rc == 0 && refused == 0 && f.refused == 0 && f.sent == st.emitted,
              "%s: immediate (%zu records) and retained (%u) frames render, every record "
              "accepted", shade_method_name(methods[mi]), s.ntri, f.sent);
        CHECK(len == len2 && lit > 2000 && nd <= lit / 500,
              "%s: retained against immediate: %zu of %zu lit pixels differ (max %d levels)",
              shade_method_name(methods[mi]), nd, lit, maxd);
        free(imm);
        free(ret);
    }
    {
        /* the eye inside the mesh and close to it: every clipped record is drawable */
        struct vref_camera c2 = cam;
        struct to_frame f;
        struct vx_stats st;
        uint8_t *fb;
        size_t len;

        memcpy(c2.eye, c2.target, sizeof(c2.eye));
        c2.target[2] -= 1;
        c2.near = (cam.far - cam.near) * 1e-3;
        rc = frame_begin(&sc, MSG_BEGIN_CLEAR_COLOR | MSG_BEGIN_CLEAR_DEPTH);
        retained(&sc, &q, &c2, &f, &st);
        rc |= finish(&fb, &len);
        free(fb);
        CHECK(rc == 0 && f.refused == 0 && st.clipped > 0,
              "the eye inside: %u records (%u clipped triangles), all accepted", f.sent,
              st.clipped);
        c2 = cam;
        c2.eye[2] = cam.target[2] + (cam.eye[2] - cam.target[2]) * 0.25;
        c2.near = (cam.far - cam.near) * 1e-4;
        rc = frame_begin(&sc, MSG_BEGIN_CLEAR_COLOR | MSG_BEGIN_CLEAR_DEPTH);
        retained(&sc, &q, &c2, &f, &st);
        rc |= finish(&fb, &len);
        free(fb);
        CHECK(rc == 0 && f.refused == 0 && st.clipped > 0,
              "4x closer: %u records (%u clipped triangles), all accepted", f.sent, st.clipped);
    }
    screen_free(&s);
    vref_mesh_free(&q);
    mesh_free(&d);
    free(slots);
    return check_done() != 0;
}
