/*
 * tests/fuzz/fz_mesh.c - harness "mesh": tristream's mesh loader (host-tools/tristream/mesh.c,
 * through assimp) on arbitrary files. Byte 0 picks the format by extension (.obj, .ply, .stl,
 * .off, .dae); the rest is the file. Oracles, besides ASan/UBSan (in our code; assimp itself
 * is Debian's uninstrumented build): mesh_load returns 0 or EXIT_INPUT, and an accepted mesh
 * obeys mesh.h: at least one triangle, indices < nvert, coordinates finite and within
 * MESH_MAX_COORD, unit normals.
 */
#include <math.h>

#include "host-tools/tristream/mesh.h"
#include "host-tools/tristream/tool.h"
#include "tests/fuzz/fuzz.h"
#include "tests/fuzz/lib_file.h"

/* Finding mesh/leak-stl-ascii (regress/mesh): assimp 5.2's STL importer leaks its partly
 * built scene when it throws on a malformed ASCII STL. The leak is inside Debian's libassimp,
 * not in mesh.c (which releases every scene it gets), so LeakSanitizer ignores allocations
 * made by C++ operator new: only assimp allocates through libstdc++ in this program (the rest is
 * C), and the fast unwinder stops at libstdc++ (no frame pointers) before any libassimp frame,
 * so naming libassimp alone would not match (the slow unwinder makes it 7 inputs/s). Every
 * other check, leaks of our own malloc()s included, still applies. */
const char *__lsan_default_suppressions(void);
const char *
__lsan_default_suppressions(void)
{
    return "leak:libassimp.so\nleak:libstdc++.so\n";
}

static const char *const ext[] = {".obj", ".ply", ".stl", ".off", ".dae"};

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    struct mesh m;
    int rc;

    if (size < 1) {
        return 0;
    }
    rc = mesh_load(fz_file_put(data + 1, size - 1, ext[data[0] % 5u]), &m);
    FZ_CHECK(rc == 0 || rc == EXIT_INPUT, "mesh_load returned %d", rc);
    if (rc != 0) {
        return 0;
    }
    FZ_CHECK(m.ntri >= 1 && m.nvert >= 1, "%zu triangles, %zu vertices", m.ntri, m.nvert);
    for (size_t i = 0; i < m.ntri; i++) {
        for (int k = 0; k < 3; k++) {
            FZ_CHECK(m.idx[i][k] < m.nvert, "triangle %zu index %u of %zu vertices", i,
                     m.idx[i][k], m.nvert);
        }
    }
    for (size_t v = 0; v < m.nvert; v++) {
        double l = 0.0;

        for (int k = 0; k < 3; k++) {
            FZ_CHECK(isfinite(m.pos[v][k]) && fabs(m.pos[v][k]) <= MESH_MAX_COORD,
                     "vertex %zu coordinate %g", v, m.pos[v][k]);
            l += m.nrm[v][k] * m.nrm[v][k];
        }
        FZ_CHECK(fabs(sqrt(l) - 1.0) < 1e-6, "vertex %zu normal of length %g", v, sqrt(l));
    }
    mesh_free(&m);
    return 0;
}
