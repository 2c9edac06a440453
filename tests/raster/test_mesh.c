/*
 * tests/raster/test_mesh.c (host, libassimp): watertightness of setup + model on meshes.
 *
 *  - generated grids (jittered interior vertices, a pixel-aligned rectangle as boundary): every
 *    centre inside hit exactly once, none outside;
 *  - generated fans of a convex polygon from an interior point: hit at most once, and exactly
 *    the pixels of a second triangulation of the same polygon (from vertex 0);
 *  - closed meshes (a generated sphere, and real meshes from Debian's assimp-testmodels that are
 *    verified closed and consistently oriented here): at every pixel, the front-facing hits
 *    equal the back-facing hits. The top-left rule is a symbolic perturbation of the sample
 *    point, so this holds exactly for any closed mesh; a crack or a double hit breaks it.
 * Each triangle is drawn alone and counted into a hit buffer.
 */
#include <assimp/cimport.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "tests/raster/rtest.h"
#include "tests/target/check.h"

#define W 128
#define H 112

static struct rtest r;
static int front[W * H], back[W * H];

/* Draws one triangle alone; adds its pixels to hits (or hits_back when D > 0). */
static void
draw_counted(const struct setup_vertex v[3])
{
    int64_t d = (int64_t)(v[1].x - v[0].x) * (v[2].y - v[0].y) -
                (int64_t)(v[2].x - v[0].x) * (v[1].y - v[0].y);
    int *hits = d > 0 ? back : front;
    int err = setup_draw(&r.dev, v, &r.cfg);

    if (err < 0 || rast_finish(&r.dev) < 0) {
        hits[0] += 1000;
        return;
    }
    for (int i = 0; i < W * H; i++) {
        if (r.fb[i]) {
            hits[i]++;
            r.fb[i] = 0;
        }
    }
}

static struct setup_vertex
vq(double x, double y)
{
    return (struct setup_vertex){(int32_t)lround(x * 16), (int32_t)lround(y * 16), 0, 200, 100, 50};
}

static void
reset_hits(void)
{
    memset(front, 0, sizeof(front));
    memset(back, 0, sizeof(back));
}

static void
test_grid(uint32_t *seed)
{
    enum { N = 9 };
    struct setup_vertex g[N + 1][N + 1];
    const double x0 = 7, y0 = 5, x1 = 119, y1 = 101;
    int bad = 0;

    reset_hits();
    for (int j = 0; j <= N; j++) {
        for (int i = 0; i <= N; i++) {
            double x = x0 + (x1 - x0) * i / N, y = y0 + (y1 - y0) * j / N;

            if (i > 0 && i < N && j > 0 && j < N) {
                x += (double)(rtest_rand(seed) % 97) / 16.0 - 3.0;
                y += (double)(rtest_rand(seed) % 97) / 16.0 - 3.0;
            }
            g[j][i] = vq(x, y);
        }
    }
    for (int j = 0; j < N; j++) {
        for (int i = 0; i < N; i++) {
            struct setup_vertex a[3] = {g[j][i], g[j][i + 1], g[j + 1][i + 1]};
            struct setup_vertex b[3] = {g[j][i], g[j + 1][i + 1], g[j + 1][i]};

            draw_counted(a);
            draw_counted(b);
        }
    }
    for (int y = 0; y < H; y++) {
        for (int x = 0; x < W; x++) {
            int inside = x >= (int)x0 && x < (int)x1 && y >= (int)y0 && y < (int)y1;

            bad += front[y * W + x] + back[y * W + x] != inside;
        }
    }
    CHECK(bad == 0, "grid of %d triangles: every pixel of the rectangle hit once, none outside "
          "(%d wrong)", 2 * N * N, bad);
}

static void
test_fan(uint32_t *seed)
{
    int bad = 0, polys = 40;

    for (int p = 0; p < polys; p++) {
        int n = 3 + (int)(rtest_rand(seed) % 30);
        double cx = 64 + (double)(rtest_rand(seed) % 100) / 10, cy = 56, rad = 20 + rtest_rand(seed) % 30;
        struct setup_vertex ring[40], c = vq(cx + 0.3, cy - 0.7);

        for (int k = 0; k < n; k++) {
            double a = 2 * M_PI * (k + (double)(rtest_rand(seed) % 50) / 100.0) / n;

            ring[k] = vq(cx + rad * cos(a), cy + rad * sin(a));
        }
        reset_hits();
        for (int k = 0; k < n; k++) {
            struct setup_vertex t[3] = {c, ring[k], ring[(k + 1) % n]};

            draw_counted(t);
        }
        /* the second triangulation, from ring[0], into the reference */
        for (int y = 0; y < H; y++) {
            for (int x = 0; x < W; x++) {
                int want = 0, got = front[y * W + x] + back[y * W + x];

                for (int k = 1; k + 1 < n; k++) {
                    struct setup_vertex t[3] = {ring[0], ring[k], ring[k + 1]};

                    want += rtest_ref_covered(t, x, y);
                }
                bad += got != want || got > 1;
            }
        }
    }
    CHECK(bad == 0, "%d fans of convex polygons: hit once, same pixels as another triangulation "
          "(%d wrong)", polys, bad);
}

/* Projects mesh positions (any scale) into the framebuffer: rotate, fit, snap to Q12.4. */
static void
project(const double (*p)[3], int n, double ax, double ay, struct setup_vertex *out)
{
    double lo[2] = {1e30, 1e30}, hi[2] = {-1e30, -1e30}, (*q)[2] = malloc(sizeof(*q) * (size_t)n);

    for (int i = 0; i < n; i++) {
        double x = p[i][0], y = p[i][1], z = p[i][2];
        double x1 = x * cos(ay) + z * sin(ay), z1 = -x * sin(ay) + z * cos(ay);
        double y1 = y * cos(ax) - z1 * sin(ax);

        q[i][0] = x1;
        q[i][1] = -y1;
        for (int k = 0; k < 2; k++) {
            lo[k] = q[i][k] < lo[k] ? q[i][k] : lo[k];
            hi[k] = q[i][k] > hi[k] ? q[i][k] : hi[k];
        }
    }
    {
        double s = fmin((W - 10) / (hi[0] - lo[0]), (H - 10) / (hi[1] - lo[1]));

        for (int i = 0; i < n; i++) {
            out[i] = vq(5 + (q[i][0] - lo[0]) * s, 5 + (q[i][1] - lo[1]) * s);
        }
    }
    free(q);
}

/* front == back at every pixel, for a closed mesh drawn without culling */
static int
closed_mesh_mismatch(const double (*p)[3], int nv, const unsigned (*f)[3], int nf, double ax, double ay,
                     long *covered)
{
    struct setup_vertex *sv = malloc(sizeof(*sv) * (size_t)nv);
    int bad = 0;

    project(p, nv, ax, ay, sv);
    reset_hits();
    for (int i = 0; i < nf; i++) {
        struct setup_vertex t[3] = {sv[f[i][0]], sv[f[i][1]], sv[f[i][2]]};

        draw_counted(t);
    }
    *covered = 0;
    for (int i = 0; i < W * H; i++) {
        bad += front[i] != back[i];
        *covered += front[i] > 0;
    }
    free(sv);
    return bad;
}

static void
test_sphere(void)
{
    enum { LAT = 14, LON = 22 };
    static double p[LAT * LON + 2][3];
    static unsigned f[2 * LAT * LON][3];
    int nv = 0, nf = 0, bad = 0;
    long cov = 0;

    p[nv][0] = 0, p[nv][1] = 1, p[nv][2] = 0, nv++;
    for (int i = 1; i <= LAT; i++) {
        for (int j = 0; j < LON; j++) {
            double th = M_PI * i / (LAT + 1), ph = 2 * M_PI * j / LON;

            p[nv][0] = sin(th) * cos(ph), p[nv][1] = cos(th), p[nv][2] = sin(th) * sin(ph), nv++;
        }
    }
    p[nv][0] = 0, p[nv][1] = -1, p[nv][2] = 0, nv++;
    for (int j = 0; j < LON; j++) {
        f[nf][0] = 0, f[nf][1] = 1 + (unsigned)(j + 1) % LON, f[nf][2] = 1 + (unsigned)j, nf++;
        f[nf][0] = (unsigned)nv - 1, f[nf][1] = 1 + (LAT - 1) * LON + (unsigned)j;
        f[nf][2] = 1 + (LAT - 1) * LON + (unsigned)(j + 1) % LON, nf++;
    }
    for (int i = 0; i + 1 < LAT; i++) {
        for (int j = 0; j < LON; j++) {
            unsigned a = 1 + (unsigned)(i * LON + j), b = 1 + (unsigned)(i * LON + (j + 1) % LON);

            f[nf][0] = a, f[nf][1] = b, f[nf][2] = b + LON, nf++;
            f[nf][0] = a, f[nf][1] = b + LON, f[nf][2] = a + LON, nf++;
        }
    }
    for (int v = 0; v < 6; v++) {
        bad += closed_mesh_mismatch((const double(*)[3])p, nv, (const unsigned(*)[3])f, nf,
                                    0.3 + v * 0.7, 0.2 + v * 1.1, &cov);
    }
    CHECK(bad == 0 && cov > 3000, "sphere (%d triangles, 6 views): front hits = back hits at every "
          "pixel (%d wrong, %ld px)", nf, bad, cov);
    /* With back-face culling a convex closed mesh covers its silhouette exactly once. */
    r.cfg.cull = SETUP_CULL_BACK;
    closed_mesh_mismatch((const double(*)[3])p, nv, (const unsigned(*)[3])f, nf, 0.5, 0.9, &cov);
    bad = 0;
    for (int i = 0; i < W * H; i++) {
        bad += front[i] > 1 || back[i] != 0;
    }
    r.cfg.cull = SETUP_CULL_NONE;
    CHECK(bad == 0 && cov > 3000, "sphere with back-face culling: each pixel at most once, "
          "no back faces (%d wrong)", bad);
}

/* Is every directed edge matched by exactly one opposite edge? (closed, consistently oriented) */
static int
is_closed(const unsigned (*f)[3], int nf)
{
    long *key = malloc(sizeof(long) * (size_t)nf * 3);
    int ok = 1, n = 0;

    for (int i = 0; i < nf; i++) {
        for (int k = 0; k < 3; k++) {
            key[n++] = (long)f[i][k] << 32 | f[i][(k + 1) % 3];
        }
    }
    for (int i = 0; i < n && ok; i++) {
        long rev = (key[i] & 0xffffffffL) << 32 | (key[i] >> 32);
        int same = 0, opp = 0;

        for (int j = 0; j < n; j++) {
            same += key[j] == key[i];
            opp += key[j] == rev;
        }
        ok = same == 1 && opp == 1;
    }
    free(key);
    return ok;
}

static int
test_real_mesh(const char *path)
{
    const struct aiScene *sc = aiImportFile(path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                                                      aiProcess_PreTransformVertices);
    int used = 0;

    if (sc == NULL) {
        printf("# %s: not loaded (%s)\n", path, aiGetErrorString());
        return 0;
    }
    for (unsigned m = 0; m < sc->mNumMeshes; m++) {
        const struct aiMesh *me = sc->mMeshes[m];
        double (*p)[3] = malloc(sizeof(*p) * me->mNumVertices);
        unsigned (*f)[3] = malloc(sizeof(*f) * me->mNumFaces);
        int nf = 0, bad = 0;
        long cov = 0;

        for (unsigned i = 0; i < me->mNumVertices; i++) {
            p[i][0] = me->mVertices[i].x, p[i][1] = me->mVertices[i].y, p[i][2] = me->mVertices[i].z;
        }
        /* Weld by position (files split vertices at normal or UV seams), drop degenerate faces. */
        unsigned *weld = malloc(sizeof(unsigned) * me->mNumVertices);

        for (unsigned i = 0; i < me->mNumVertices; i++) {
            weld[i] = i;
            for (unsigned j = 0; j < i; j++) {
                if (p[j][0] == p[i][0] && p[j][1] == p[i][1] && p[j][2] == p[i][2]) {
                    weld[i] = weld[j];
                    break;
                }
            }
        }
        for (unsigned i = 0; i < me->mNumFaces; i++) {
            if (me->mFaces[i].mNumIndices == 3) {
                for (int k = 0; k < 3; k++) {
                    f[nf][k] = weld[me->mFaces[i].mIndices[k]];
                }
                nf += f[nf][0] != f[nf][1] && f[nf][1] != f[nf][2] && f[nf][2] != f[nf][0];
            }
        }
        free(weld);
        if (nf >= 4 && nf < 20000 && is_closed((const unsigned(*)[3])f, nf)) {
            for (int v = 0; v < 3; v++) {
                bad += closed_mesh_mismatch((const double(*)[3])p, (int)me->mNumVertices,
                                            (const unsigned(*)[3])f, nf, 0.4 + v, 0.7 + 2 * v, &cov);
            }
            CHECK(bad == 0, "%s mesh %u (%d triangles, closed, 3 views): front = back hits at "
                  "every pixel (%d wrong)", path, m, nf, bad);
            used++;
        } else {
            printf("# %s mesh %u: %d triangles, not closed: skipped\n", path, m, nf);
        }
        free(p);
        free(f);
    }
    aiReleaseImport(sc);
    return used;
}

int
main(void)
{
    static const char *const meshes[] = {
        "/usr/share/assimp/models/PLY/cube.ply", "/usr/share/assimp/models/OBJ/box.obj",
        "/usr/share/assimp/models/STL/Spider_ascii.stl", "/usr/share/assimp/models/PLY/Wuson.ply",
        "/usr/share/assimp/models/OBJ/spider.obj", "/usr/share/assimp/models/STL/sphereWithHole.stl",
    };
    uint32_t seed = 2024;
    int used = 0;

    CHECK(rtest_open(&r, W, H, 4096) == 0, "bring-up %dx%d", W, H);
    memset(r.fb, 0, W * H * 4);
    test_grid(&seed);
    test_fan(&seed);
    test_sphere();
    for (size_t i = 0; i < sizeof(meshes) / sizeof(meshes[0]); i++) {
        used += test_real_mesh(meshes[i]);
    }
    CHECK(used >= 2, "%d closed real meshes from assimp-testmodels checked", used);
    return check_done();
}
