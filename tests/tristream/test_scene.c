/*
 * tests/tristream/test_scene.c - host tests of tristream's scene path: generated shapes, mesh
 * loading and validation through assimp (including assimp-testmodels' invalid/ files), the
 * .tri parser and its error messages, camera fit, culling, clipping and quantization.
 */
#include <fcntl.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "firmware/app/scene.h"
#include "firmware/shade/shade.h"
#include "host-tools/ref/ref.h"
#include "host-tools/tristream/mesh.h"
#include "host-tools/tristream/quant.h"
#include "host-tools/tristream/screen.h"
#include "host-tools/tristream/tool.h"
#include "host-tools/tristream/trifile.h"
#include "host-tools/tristream/view.h"
#include "tests/target/check.h"

#define MODELS "/usr/share/assimp/models"

static char tmpdir[] = "/tmp/test_scene_XXXXXX";
static char captured[4096];
static int saved_stderr = -1;

/* stderr goes to a file between capture_begin and capture_end, which leaves it in captured. */
static void
capture_begin(void)
{
    char path[128];
    int fd;

    snprintf(path, sizeof(path), "%s/stderr", tmpdir);
    fflush(stderr);
    saved_stderr = dup(2);
    fd = open(path, O_WRONLY | O_CREAT | O_TRUNC, 0600);
    dup2(fd, 2);
    close(fd);
}

static void
capture_end(void)
{
    char path[128];
    FILE *f;
    size_t n;

    fflush(stderr);
    dup2(saved_stderr, 2);
    close(saved_stderr);
    snprintf(path, sizeof(path), "%s/stderr", tmpdir);
    f = fopen(path, "r");
    n = f ? fread(captured, 1, sizeof(captured) - 1, f) : 0;
    captured[n] = '\0';
    if (f) {
        fclose(f);
    }
}

static const char *
write_file(const char *name, const char *text)
{
    static char path[256];
    FILE *f;

    snprintf(path, sizeof(path), "%s/%s", tmpdir, name);
    f = fopen(path, "w");
    fputs(text, f);
    fclose(f);
    return path;
}

static double
dot3(const double *a, const double *b)
{
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

/* Every face's geometric normal agrees with its vertex normals (outward, CCW fronts). */
static int
winding_ok(const struct mesh *m)
{
    size_t t;

    for (t = 0; t < m->ntri; t++) {
        const double *a = m->pos[m->idx[t][0]], *b = m->pos[m->idx[t][1]];
        const double *c = m->pos[m->idx[t][2]];
        double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
        double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
        double n[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                       u[0] * v[1] - u[1] * v[0]};

        if (dot3(n, m->nrm[m->idx[t][0]]) <= 0) {
            return 0;
        }
    }
    return 1;
}

static void
test_shapes(void)
{
    struct mesh m;
    int rc;

    rc = mesh_load("sphere:16", &m);
    CHECK(rc == 0 && m.ntri == 16u * 8 * 2 - 2 * 16, "sphere:16 has %zu triangles", m.ntri);
    CHECK(rc == 0 && winding_ok(&m), "sphere faces are counter-clockwise from outside");
    mesh_free(&m);
    rc = mesh_load("torus", &m);
    CHECK(rc == 0 && m.ntri == 48u * 24 * 2, "torus (default 48) has %zu triangles", m.ntri);
    CHECK(rc == 0 && winding_ok(&m), "torus faces are counter-clockwise from outside");
    mesh_free(&m);
    capture_begin();
    rc = mesh_load("sphere:2", &m);
    capture_end();
    CHECK(rc == EXIT_USAGE && strstr(captured, "3 <= N"), "sphere:2 is refused: %s", captured);
    capture_begin();
    rc = mesh_load("sphere:12x", &m);
    capture_end();
    CHECK(rc == EXIT_USAGE, "sphere:12x is refused");
}

static void
test_mesh_files(void)
{
    /* invalid/OutOfMemory.off is tested through the tool (tests/tristream/run.sh): its
     * allocation guard does not mix with ASan's allocator. */
    static const char *invalid[] = {"empty.3ds", "empty.obj", "empty.ply", "empty.off",
                                    "empty.x", "malformed.obj", "malformed2.obj",
                                    "empty.smd", "empty.lwo"};
    struct mesh m;
    const char *p;
    size_t i;
    int rc;

    capture_begin();
    rc = mesh_load("/nonexistent/x.obj", &m);
    capture_end();
    CHECK(rc == EXIT_INPUT && strstr(captured, "No such file"), "missing file: %s", captured);
    p = write_file("x.xyz123", "hello\n");
    capture_begin();
    rc = mesh_load(p, &m);
    capture_end();
    CHECK(rc == EXIT_INPUT && strstr(captured, "unsupported"), "unsupported type: %s",
          captured);
    for (i = 0; i < sizeof(invalid) / sizeof(invalid[0]); i++) {
        char path[256];

        snprintf(path, sizeof(path), MODELS "/invalid/%s", invalid[i]);
        if (access(path, R_OK) != 0) {
            continue;
        }
        capture_begin();
        rc = mesh_load(path, &m);
        capture_end();
        /* malformed2.obj only names a missing material: assimp loads its geometry. */
        CHECK(rc == EXIT_INPUT || (rc == 0 && m.ntri > 0),
              "invalid/%s: exit %d, no crash: %.100s", invalid[i], rc, captured);
        if (rc == 0) {
            mesh_free(&m);
        }
    }
    /* glTF with infinite coordinates (assimp-testmodels). */
    capture_begin();
    rc = mesh_load(MODELS "/glTF2/BoxWithInfinites-glTF-Binary/BoxWithInfinites.glb", &m);
    capture_end();
    CHECK(rc == EXIT_INPUT && strstr(captured, "non-finite"), "infinite vertex: %s", captured);
    if (rc == 0) {
        mesh_free(&m);
    }
    p = write_file("huge.obj", "v 0 0 0\nv 1e20 0 0\nv 0 1 0\nf 1 2 3\n");
    capture_begin();
    rc = mesh_load(p, &m);
    capture_end();
    CHECK(rc == EXIT_INPUT && strstr(captured, "limit"), "huge vertex: %s", captured);
    p = write_file("points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\np 1 2 3\n");
    capture_begin();
    rc = mesh_load(p, &m);
    capture_end();
    CHECK(rc == EXIT_INPUT, "points only (no triangles) is refused: %s", captured);
    /* A quad without normals: triangulated, and smooth normals made (+z for CCW in xy). */
    p = write_file("quad.obj", "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n");
    rc = mesh_load(p, &m);
    CHECK(rc == 0 && m.ntri == 2, "quad triangulated into %zu", m.ntri);
    CHECK(rc == 0 && fabs(m.nrm[0][2] - 1.0) < 1e-12, "missing normals generated: (%g %g %g)",
          rc == 0 ? m.nrm[0][0] : 0, rc == 0 ? m.nrm[0][1] : 0, rc == 0 ? m.nrm[0][2] : 0);
    if (rc == 0) {
        mesh_free(&m);
    }
    rc = mesh_load(MODELS "/PLY/Wuson.ply", &m);
    CHECK(rc == 0 && m.ntri == 3732, "Wuson.ply: %zu triangles", m.ntri);
    if (rc == 0) {
        mesh_free(&m);
    }
}

static void
test_view(void)
{
    struct view_opts o;
    struct screen s;
    struct mesh m;
    size_t i, bad = 0, outside = 0;
    int k, rc;

    mesh_load("sphere:32", &m);
    view_opts_default(&o);
    rc = view_project(&m, &o, &s);
    CHECK(rc == 0, "sphere projects");
    /* Fit: the sphere is inside the frame; culling drops about half. */
    for (i = 0; i < s.ntri; i++) {
        for (k = 0; k < 3; k++) {
            const struct screen_vertex *v = &s.tri[i].v[k];

            outside += v->x < 0 || v->x > o.width || v->y < 0 || v->y > o.height;
            bad += !(v->z >= 0 && v->z <= 1) || fabs(dot3(v->n, v->n) - 1) > 1e-9;
            /* A visible vertex of a sphere faces the viewer: n.z < 0 (z away). */
            bad += v->n[2] > 0.2;
        }
    }
    CHECK(outside == 0, "fitted sphere inside the framebuffer (%zu vertices outside)", outside);
    CHECK(bad == 0, "depths in [0, 1], unit normals facing the viewer (%zu bad)", bad);
    /* From distance d (in radii) a sphere shows the cap 1 - 1/d of its height: the fit puts
     * the camera at d = 1.05 / sin(fov / 2), so about (1 + 1/d) / 2 = 66% of the area faces
     * away; the UV grid is denser near the poles, which sit on the silhouette, so allow more. */
    CHECK(s.culled > m.ntri * 60 / 100 && s.culled < m.ntri * 78 / 100,
          "back-face culling drops %zu of %zu (expected 60-78%%)", s.culled, m.ntri);
    CHECK(s.clip_split == 0 && s.clipped_away == 0, "nothing clipped when fitted");
    screen_free(&s);
    /* Eye inside the sphere's extent, close to it: the near plane and guard band cut. */
    o.have_eye = 1;
    o.eye[0] = 0.1;
    o.eye[1] = 0.05;
    o.eye[2] = 1.05;
    o.cull = 0;
    rc = view_project(&m, &o, &s);
    CHECK(rc == 0 && s.clip_split > 0, "close camera: %zu triangles cut by clipping",
          s.clip_split);
    for (i = 0, bad = 0; i < s.ntri; i++) {
        for (k = 0; k < 3; k++) {
            const struct screen_vertex *v = &s.tri[i].v[k];

            bad += v->x < -VIEW_GUARD - 1e-6 || v->x > o.width + VIEW_GUARD + 1e-6 ||
                   v->y < -VIEW_GUARD - 1e-6 || v->y > o.height + VIEW_GUARD + 1e-6 ||
                   !(v->z >= 0 && v->z <= 1);
        }
    }
    CHECK(bad == 0, "clipped vertices inside the guard band and depth range (%zu bad)", bad);
    screen_free(&s);
    /* Looking away: nothing visible is an input error, not a crash. */
    o.have_target = 1;
    o.target[0] = 0.3;
    o.target[1] = 0.2;
    o.target[2] = 10;
    o.eye[2] = 5;
    capture_begin();
    rc = view_project(&m, &o, &s);
    capture_end();
    CHECK(rc == EXIT_INPUT, "camera facing away: %s", captured);
    mesh_free(&m);
}

static void
test_trifile(void)
{
    static const struct {
        const char *text, *want;
    } bad[] = {
        {"tri 0 0 0 255 0 0 10 0 0 0 255 0 0 10 0 0 0\n", "1: 'tri' takes 18 numbers, found 17"},
        {"# c\n\ntri 0 0 0 255 0 0 10 0 0 0 255 0 0 10 0 0 0 255 1\n", "3: 'tri' takes 18"},
        {"trin 0 0 0 0 0 -1 10 0 0 0 0 -1 0 10 0 0 0 0\n", "1: the third vertex has a zero normal"},
        {"tri 0 0 0 255 0 0 10 0 0 0 256 0 0 10 0 0 0 255\n", "1: the second vertex has a colour"},
        {"tri 0 0 1.5 255 0 0 10 0 0 0 255 0 0 10 0 0 0 255\n", "1: the first vertex has z"},
        {"tri 0 0 0 255 0 0 10 0 0 0 255 0 0 10 0 0 0 25x\n", "1: number 18 of 'tri'"},
        {"tri 0 0 0 255 0 0 nan 0 0 0 255 0 0 10 0 0 0 255\n", "1: the second vertex has a non-finite"},
        {"tri 0 0 0 255 0 0 9000 0 0 0 255 0 0 10 0 0 0 255\n", "1: the second vertex (9000, 0) is outside"},
        {"quad 1 2 3\n", "1: unknown record 'quad'"},
        {"tri 0 0 0 255 0 0 10 0 0 0 255 0 0 10 0 0 0 255\nsize 64 64\n", "2: 'size' must come"},
        {"size 0 10\n", "1: 'size' needs"},
        {"# only a comment\n", "no triangles"},
    };
    struct screen s;
    const char *p;
    size_t i;
    int rc;

    for (i = 0; i < sizeof(bad) / sizeof(bad[0]); i++) {
        p = write_file("bad.tri", bad[i].text);
        capture_begin();
        rc = trifile_load(p, 320, 240, 0, &s);
        capture_end();
        CHECK(rc == EXIT_INPUT && strstr(captured, bad[i].want), "bad .tri %zu: %s", i,
              captured);
    }
    p = write_file("good.tri", "# two triangles\nsize 64 48\n"
                               "tri 1 1 0.5 255 0 0  30 2 0.5 0 255 0  2 40 0.5 0 0 255\n"
                               "trin 10 10 0.25 0 0 -2  60 10 0.25 0 0 -1  10 47 0.25 1 0 -1 # c\n");
    rc = trifile_load(p, 320, 240, 0, &s);
    CHECK(rc == 0 && s.ntri == 2 && s.width == 64 && s.height == 48, "good .tri: %zu tris %dx%d",
          s.ntri, s.width, s.height);
    CHECK(rc == 0 && s.tri[0].kind == SCREEN_TRI_COLOR && s.tri[1].kind == SCREEN_TRI_LIT &&
              fabs(s.tri[1].v[0].n[2] + 1) < 1e-12 && fabs(s.tri[1].v[2].n[0] - M_SQRT1_2) < 1e-12,
          "kinds and normalized normals");
    if (rc == 0) {
        screen_free(&s);
    }
    rc = trifile_load(p, 100, 80, 1, &s);
    CHECK(rc == 0 && s.width == 100 && s.height == 80, "command-line size wins over `size`");
    if (rc == 0) {
        screen_free(&s);
    }
}

static void
test_quant(void)
{
    struct screen_tri t;
    struct msg_tri q;

    memset(&t, 0, sizeof(t));
    t.kind = SCREEN_TRI_LIT;
    t.v[0].x = 10.03125; /* 160.5 sixteenths: rounds to 160 or 161 (nearest-even: 160) */
    t.v[0].y = -3.04;    /* -48.64 -> -49 */
    t.v[0].z = 1.0;
    t.v[0].n[0] = 0.6;
    t.v[0].n[2] = -0.8;
    t.v[1].x = 2047.96875; /* beyond Q12.4: saturates */
    t.v[1].z = 0.5;
    t.v[1].n[2] = -1;
    t.v[2].n[1] = 1;
    quant_tri(&t, &q);
    CHECK(q.format == MSG_TRI_FMT_LIT, "lit triangle -> LIT record");
    CHECK(q.v[0].x == 160 && q.v[0].y == -49, "x, y rounded to 1/16 px: %d %d", q.v[0].x,
          q.v[0].y);
    CHECK(q.v[0].z == 0xFFFFFFFFu && q.v[1].z == 0x80000000u, "z Q0.32 saturates at 1.0");
    CHECK(q.v[1].x == INT16_MAX, "x saturates at the Q12.4 limit");
    CHECK(q.v[0].n[0] == 9830 && q.v[0].n[2] == -13107 && q.v[2].n[1] == 16384,
          "normals Q1.14: %d %d %d", q.v[0].n[0], q.v[0].n[2], q.v[2].n[1]);
    t.kind = SCREEN_TRI_COLOR;
    t.v[0].rgb[0] = 254.6;
    t.v[0].rgb[1] = 300;
    quant_tri(&t, &q);
    CHECK(q.format == MSG_TRI_FMT_RGB && q.v[0].rgb[0] == 255 && q.v[0].rgb[1] == 255,
          "colours rounded and clamped");
}

/* The one rule for lights (scene_light_usable: SET_STATE and the host's --light check):
 * it refuses exactly the zero vector and (0, 0, +z), and every direction it accepts is one the
 * shading kernels (shade_light_set) and the reference (ref_shade_normal) both accept, so an
 * accepted light never fails a frame (RAST_ERROR) or the reference (exit 1). Checked on every
 * Q1.14 direction with |x|, |y| <= 2 and any z, and on 10^5 random ones. */
static int
light_case(const int16_t d[3], unsigned long *wrong)
{
    static const struct ref_material m = {0.1, 0.7, 0.5, 32, {200, 150, 90}};
    struct shade_light lt;
    int32_t d32[3] = {d[0], d[1], d[2]};
    double l[3] = {d[0] / 16384.0, d[1] / 16384.0, d[2] / 16384.0}, n[3] = {0, 0, -1}, out[3];
    int usable = scene_light_usable(d);
    int behind = d[0] == 0 && d[1] == 0 && d[2] >= 0;

    if (usable == behind ||
        (usable && (shade_light_set(&lt, d32) != 0 || ref_shade_normal(l, &m, n, out) != 0))) {
        if (*wrong < 3) {
            fprintf(stderr, "light (%d, %d, %d): usable %d\n", d[0], d[1], d[2], usable);
        }
        ++*wrong;
    }
    return 1;
}

static void
test_light_rule(void)
{
    unsigned long tried = 0, wrong = 0;
    uint32_t r = 12345;

    for (int x = -2; x <= 2; x++) {
        for (int y = -2; y <= 2; y++) {
            for (int z = -16384; z <= 16384; z++) {
                int16_t d[3] = {(int16_t)x, (int16_t)y, (int16_t)z};

                tried += (unsigned long)light_case(d, &wrong);
            }
        }
    }
    for (int i = 0; i < 100000; i++) {
        int16_t d[3];

        for (int k = 0; k < 3; k++) {
            r = r * 1103515245u + 12345u;
            d[k] = (int16_t)((int32_t)(r >> 16) % 16385);
        }
        tried += (unsigned long)light_case(d, &wrong);
    }
    CHECK(wrong == 0, "scene_light_usable refuses exactly 0 and (0, 0, +z), and the kernels "
          "and the reference accept all it accepts: %lu directions, %lu wrong", tried, wrong);
}

int
main(void)
{
    if (!mkdtemp(tmpdir)) {
        perror("mkdtemp");
        return 1;
    }
    test_shapes();
    test_mesh_files();
    test_view();
    test_trifile();
    test_quant();
    test_light_rule();
    {
        char cmd[300];

        snprintf(cmd, sizeof(cmd), "rm -rf %s", tmpdir);
        if (system(cmd) != 0) {
            fprintf(stderr, "cannot remove %s\n", tmpdir);
        }
    }
    return check_done();
}
