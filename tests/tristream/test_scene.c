/*
 * tests/tristream/test_scene.c - host tests of tristream's scene path: generated shapes, mesh
 * loading and validation through assimp (including assimp-testmodels' invalid/ files), the
 * .tri parser and its error messages, camera fit, culling, clipping and quantization; the
 * file's own data: normals against the winding, face colours and their palette, and the
 * frame-filling camera.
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
#include "host-tools/tristream/palette.h"
#include "host-tools/tristream/quant.h"
#include "host-tools/tristream/screen.h"
#include "host-tools/tristream/tool.h"
#include "host-tools/tristream/trifile.h"
#include "host-tools/tristream/view.h"
#include "tests/target/check.h"
#include "tests/target/rng.h"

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
/* The geometric normal of triangle t of the CCW winding (length: twice the area). */
static void
face_normal(const struct mesh *m, size_t t, double n[3])
{
    const double *a = m->pos[m->idx[t][0]], *b = m->pos[m->idx[t][1]];
    const double *c = m->pos[m->idx[t][2]];
    double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};

    n[0] = u[1] * v[2] - u[2] * v[1];
    n[1] = u[2] * v[0] - u[0] * v[2];
    n[2] = u[0] * v[1] - u[1] * v[0];
}

static int
winding_ok(const struct mesh *m)
{
    size_t t;

    for (t = 0; t < m->ntri; t++) {
        double n[3];

        face_normal(m, t, n);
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
    struct rng r;

    for (int x = -2; x <= 2; x++) {
        for (int y = -2; y <= 2; y++) {
            for (int z = -16384; z <= 16384; z++) {
                int16_t d[3] = {(int16_t)x, (int16_t)y, (int16_t)z};

                tried += (unsigned long)light_case(d, &wrong);
            }
        }
    }
    rng_seed(&r, 12345);
    for (int i = 0; i < 100000; i++) {
        int16_t d[3];

        for (int k = 0; k < 3; k++) {
            d[k] = (int16_t)((int32_t)rng_below(&r, 2 * 16384 + 1) - 16384);
        }
        tried += (unsigned long)light_case(d, &wrong);
    }
    CHECK(wrong == 0, "scene_light_usable refuses exactly 0 and (0, 0, +z), and the kernels "
          "and the reference accept all it accepts: %lu directions, %lu wrong", tried, wrong);
}

/* Area-weighted agreement of the vertex normals with the CCW winding, in [-1, 1]. */
static double
normal_agreement(const struct mesh *m)
{
    double agree = 0.0, total = 0.0;
    size_t t;
    int k;

    for (t = 0; t < m->ntri; t++) {
        double n[3];

        face_normal(m, t, n);
        for (k = 0; k < 3; k++) {
            agree += dot3(n, m->nrm[m->idx[t][k]]);
            total += sqrt(dot3(n, n));
        }
    }
    return total > 0 ? agree / total : 0.0;
}

static void
test_inverted_normals(void)
{
    /* Two CCW triangles (front +z) whose file normals point to -z, and another mesh (another
     * material: assimp keeps one mesh per material) whose normals are right: only the first
     * is flipped. */
    const char *lib = write_file("inv.mtl", "newmtl a\nKd 1 1 1\nnewmtl b\nKd 1 1 1\n");
    const char *p = write_file("inv.obj", "mtllib inv.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"
                                          "v 1 1 0\nvn 0 0 -1\nusemtl a\nf 1//1 2//1 3//1\n"
                                          "f 2//1 4//1 3//1\nv 3 0 0\nv 4 0 0\nv 3 1 0\n"
                                          "vn 0 0 1\nusemtl b\nf 5//2 6//2 7//2\n");
    struct mesh_opts keep = {1, 0};
    struct mesh m;
    int rc;

    CHECK(lib != NULL, "material library written");
    capture_begin();
    rc = mesh_load(p, &m);
    capture_end();
    CHECK(rc == 0 && m.flipped_meshes == 1 && normal_agreement(&m) > 0.999,
          "normals against the winding are flipped in that mesh only (%zu flipped, "
          "agreement %.3f)", rc == 0 ? m.flipped_meshes : 0, rc == 0 ? normal_agreement(&m) : 0);
    CHECK(strstr(captured, "1 of its 2 meshes point against") != NULL &&
              strstr(captured, "--keep-normals") != NULL &&
              strstr(strstr(captured, "point against") + 1, "point against") == NULL,
          "said once on stderr: %s", captured);
    if (rc == 0) {
        mesh_free(&m);
    }
    capture_begin();
    rc = mesh_load_opts(p, &keep, &m);
    capture_end();
    CHECK(rc == 0 && m.flipped_meshes == 0 && m.nrm[0][2] < 0 && captured[0] == '\0',
          "--keep-normals keeps them, silently");
    if (rc == 0) {
        mesh_free(&m);
    }
    /* assimp-testmodels' Spider_binary.stl: every facet normal is inverted. */
    if (access(MODELS "/STL/Spider_binary.stl", R_OK) == 0) {
        capture_begin();
        rc = mesh_load_opts(MODELS "/STL/Spider_binary.stl", &keep, &m);
        capture_end();
        CHECK(rc == 0 && normal_agreement(&m) < -0.9, "Spider_binary.stl's own normals point "
              "inward (agreement %.3f)", rc == 0 ? normal_agreement(&m) : 0);
        if (rc == 0) {
            mesh_free(&m);
        }
        capture_begin();
        rc = mesh_load(MODELS "/STL/Spider_binary.stl", &m);
        capture_end();
        CHECK(rc == 0 && normal_agreement(&m) > 0.9 && strstr(captured, "Spider_binary.stl"),
              "Spider_binary.stl follows the winding (agreement %.3f), once said: %s",
              rc == 0 ? normal_agreement(&m) : 0, captured);
        if (rc == 0) {
            mesh_free(&m);
        }
    }
    /* A sphere's normals agree: nothing flipped. */
    rc = mesh_load("sphere:12", &m);
    CHECK(rc == 0 && m.flipped_meshes == 0 && normal_agreement(&m) > 0.9, "sphere untouched");
    mesh_free(&m);
}

static void
test_colors(void)
{
    const char *mtl = write_file("two.mtl", "newmtl red\nKd 1 0 0\nnewmtl teal\nKd 0 0.5 0.5\n");
    const char *p = write_file("two.obj", "mtllib two.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"
                                          "v 1 1 0\nusemtl red\nf 1 2 3\nusemtl teal\n"
                                          "f 2 4 3\n");
    struct mesh_opts nocolor = {0, 1};
    struct mesh m;
    size_t t, bad = 0, red = 0, teal = 0;
    int rc;

    CHECK(mtl != NULL, "material library written");
    rc = mesh_load(p, &m);
    for (t = 0; rc == 0 && m.rgb && t < m.ntri; t++) {
        red += m.colored[t] && m.rgb[t][0] == 255 && m.rgb[t][1] == 0 && m.rgb[t][2] == 0;
        teal += m.colored[t] && m.rgb[t][0] == 0 && fabs(m.rgb[t][1] - 127.5) < 1e-9 &&
                fabs(m.rgb[t][2] - 127.5) < 1e-9;
    }
    CHECK(rc == 0 && red == 1 && teal == 1, "two materials' diffuse colours, one per face "
          "(%zu red, %zu teal)", red, teal);
    if (rc == 0) {
        mesh_free(&m);
    }
    rc = mesh_load_opts(p, &nocolor, &m);
    CHECK(rc == 0 && m.rgb == NULL && m.colored == NULL, "no_colors (--color) drops them");
    if (rc == 0) {
        mesh_free(&m);
    }
    /* A file without materials: the importer's default is no colour (the --color is used). */
    p = write_file("plain.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    rc = mesh_load(p, &m);
    CHECK(rc == 0 && m.rgb == NULL, "OBJ without materials has no colour");
    if (rc == 0) {
        mesh_free(&m);
    }
    if (access(MODELS "/OFF/Wuson.off", R_OK) == 0) {
        rc = mesh_load(MODELS "/OFF/Wuson.off", &m);
        CHECK(rc == 0 && m.rgb == NULL, "OFF (the importer's unnamed grey) has no colour");
        if (rc == 0) {
            mesh_free(&m);
        }
    }
    /* Vertex colours: each face gets the mean of its three, 0-255. */
    if (access(MODELS "/OBJ/cube_with_vertexcolors.obj", R_OK) == 0) {
        rc = mesh_load(MODELS "/OBJ/cube_with_vertexcolors.obj", &m);
        CHECK(rc == 0 && m.rgb != NULL && m.ntri == 12, "cube_with_vertexcolors has colours");
        /* Face 1 of the file is vertices 1, 7, 5: (0.48627 0.43137 0.47059),
         * (0.30588 0.03922 0.19608), (0.09412 0.78431 0.09804). */
        for (t = 0; rc == 0 && m.rgb && t < m.ntri; t++) {
            bad += !m.colored[t];
        }
        CHECK(rc == 0 && m.rgb && bad == 0 &&
                  fabs(m.rgb[0][0] - 255 * (0.48627 + 0.30588 + 0.09412) / 3) < 1e-3 &&
                  fabs(m.rgb[0][1] - 255 * (0.43137 + 0.03922 + 0.78431) / 3) < 1e-3 &&
                  fabs(m.rgb[0][2] - 255 * (0.47059 + 0.19608 + 0.09804) / 3) < 1e-3,
              "vertex colours averaged per face: (%.2f %.2f %.2f)",
              rc == 0 && m.rgb ? m.rgb[0][0] : 0, rc == 0 && m.rgb ? m.rgb[0][1] : 0,
              rc == 0 && m.rgb ? m.rgb[0][2] : 0);
        if (rc == 0) {
            mesh_free(&m);
        }
    }
}

static void
test_palette(void)
{
    double rgb[200][3];
    uint8_t pal[16][3];
    uint16_t index[200], again[200];
    size_t n, i, bad = 0, used[16] = {0};
    double worst = 0.0;
    int c;

    /* Few colours: each its own entry, exactly (rounded to 8 bits). */
    for (i = 0; i < 30; i++) {
        rgb[i][0] = (double)(i % 5) * 60.0;
        rgb[i][1] = 10.4;
        rgb[i][2] = (i % 5) == 2 ? 255.0 : 0.0;
    }
    n = palette_build((const double (*)[3])rgb, 30, 16, pal, index);
    for (i = 0; i < 30; i++) {
        bad += pal[index[i]][0] != (uint8_t)((i % 5) * 60) || pal[index[i]][1] != 10 ||
               pal[index[i]][2] != ((i % 5) == 2 ? 255 : 0);
    }
    CHECK(n == 5 && bad == 0, "5 distinct colours: 5 exact entries (%zu, %zu wrong)", n, bad);
    /* Many colours: 16 entries, every one used, each colour near its entry, deterministic. */
    for (i = 0; i < 200; i++) {
        rgb[i][0] = (double)((i * 37) % 256);
        rgb[i][1] = (double)((i * 91) % 256);
        rgb[i][2] = (double)((i * 53) % 256);
    }
    n = palette_build((const double (*)[3])rgb, 200, 16, pal, index);
    for (i = 0; i < 200; i++) {
        double d = 0.0;

        used[index[i] < 16 ? index[i] : 0]++;
        bad += index[i] >= n;
        for (c = 0; c < 3; c++) {
            d = fmax(d, fabs(rgb[i][c] - pal[index[i]][c]));
        }
        worst = fmax(worst, d);
    }
    for (i = 0; i < n; i++) {
        bad += used[i] == 0;
    }
    /* 16 boxes over a cube of side 256: each box is at most 256 / 2 wide in some channel; a
     * colour is within the box's width of its mean in every channel. */
    CHECK(n == 16 && bad == 0 && worst <= 128, "200 colours: %zu entries, all used, worst "
          "channel error %.0f (<= 128)", n, worst);
    palette_build((const double (*)[3])rgb, 200, 16, pal, again);
    CHECK(memcmp(index, again, sizeof(index)) == 0, "the same colours give the same palette");
    CHECK(palette_build((const double (*)[3])rgb, 0, 16, pal, index) == 0, "no colours: empty");
}

/* Projected extent of the scene's vertices: x0, y0, x1, y1. */
static void
extent(const struct screen *s, double e[4])
{
    size_t i;
    int k;

    e[0] = e[1] = INFINITY;
    e[2] = e[3] = -INFINITY;
    for (i = 0; i < s->ntri; i++) {
        for (k = 0; k < 3; k++) {
            e[0] = fmin(e[0], s->tri[i].v[k].x);
            e[1] = fmin(e[1], s->tri[i].v[k].y);
            e[2] = fmax(e[2], s->tri[i].v[k].x);
            e[3] = fmax(e[3], s->tri[i].v[k].y);
        }
    }
}

static void
test_framing(void)
{
    /* A long box, 10 x 1 x 1: the fit makes it fill the width, centred, inside the frame. */
    const char *p = write_file("long.obj",
                               "v -5 -0.5 -0.5\nv 5 -0.5 -0.5\nv 5 0.5 -0.5\nv -5 0.5 -0.5\n"
                               "v -5 -0.5 0.5\nv 5 -0.5 0.5\nv 5 0.5 0.5\nv -5 0.5 0.5\n"
                               "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 4 8 7 3\nf 1 5 8 4\n"
                               "f 2 3 7 6\n");
    struct view_opts o;
    struct screen s;
    struct mesh m;
    double e[4], fit_width = 0.0;
    int rc;

    rc = mesh_load(p, &m);
    view_opts_default(&o);
    rc = rc ? rc : view_project(&m, &o, &s);
    if (rc == 0) {
        extent(&s, e);
        CHECK(e[0] >= 0 && e[2] <= o.width && e[1] >= 0 && e[3] <= o.height,
              "the long box is inside the frame (%.1f..%.1f x %.1f..%.1f)", e[0], e[2], e[1],
              e[3]);
        CHECK(e[2] - e[0] > 0.9 * o.width, "and fills its width: %.1f of %d px", e[2] - e[0],
              o.width);
        fit_width = e[2] - e[0];
        CHECK(fabs(e[0] + e[2] - o.width) < 1 && fabs(e[1] + e[3] - o.height) < 1,
              "centred (%.2f, %.2f)", 0.5 * (e[0] + e[2]), 0.5 * (e[1] + e[3]));
        screen_free(&s);
    }
    /* The earlier fit (the bench's) leaves it at a fraction of the width. */
    o.fit = VIEW_FIT_SPHERE;
    rc = rc ? rc : view_project(&m, &o, &s);
    if (rc == 0) {
        extent(&s, e);
        CHECK(e[2] - e[0] < 0.8 * fit_width, "the sphere fit (bench) is smaller: %.1f px",
              e[2] - e[0]);
        screen_free(&s);
    }
    mesh_free(&m);
    /* torus: tilted by default, so its hole shows (height well above the tube's share). */
    rc = mesh_load("torus:24", &m);
    view_opts_default(&o);
    rc = rc ? rc : view_project(&m, &o, &s);
    if (rc == 0) {
        extent(&s, e);
        CHECK((e[3] - e[1]) > 0.6 * (e[2] - e[0]), "torus is not seen edge-on: %.0f x %.0f px",
              e[2] - e[0], e[3] - e[1]);
        screen_free(&s);
    }
    o.have_rotate = 1; /* --rotate 0,0,0: the user's rotation wins, edge-on */
    rc = rc ? rc : view_project(&m, &o, &s);
    if (rc == 0) {
        extent(&s, e);
        CHECK((e[3] - e[1]) < 0.45 * (e[2] - e[0]), "--rotate 0,0,0 is edge-on: %.0f x %.0f px",
              e[2] - e[0], e[3] - e[1]);
        screen_free(&s);
    }
    mesh_free(&m);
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
    test_inverted_normals();
    test_colors();
    test_palette();
    test_framing();
    {
        char cmd[300];

        snprintf(cmd, sizeof(cmd), "rm -rf %s", tmpdir);
        if (system(cmd) != 0) {
            fprintf(stderr, "cannot remove %s\n", tmpdir);
        }
    }
    return check_done();
}
