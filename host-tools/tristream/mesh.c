/*
 * host-tools/tristream/mesh.c - loads mesh files through assimp's C API and validates them
 * (see mesh.h). Generated shapes are in shapes.c.
 */
#include "host-tools/tristream/mesh.h"

#include <assimp/cimport.h>
#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include "host-tools/tristream/shapes.h"
#include "host-tools/tristream/tool.h"

/* Largest mesh accepted; a bound so a malformed header cannot make us allocate gigabytes. */
#define MESH_MAX_TRIS (16u * 1024u * 1024u)

/* Address space the importer may add. Some malformed files (assimp-testmodels'
 * invalid/OutOfMemory.off declares 353535235358 vertices) make assimp reserve and touch
 * tens of gigabytes for minutes before it notices; with this limit the allocation fails at
 * once and assimp reports the file as broken. */
#define MESH_IMPORT_AS_LIMIT (4ull << 30)

static double
len3(const double v[3])
{
    return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
}

static void
face_normal(const struct mesh *m, size_t t, double out[3])
{
    const double *a = m->pos[m->idx[t][0]];
    const double *b = m->pos[m->idx[t][1]];
    const double *c = m->pos[m->idx[t][2]];
    double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    double v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};

    /* Not normalized: its length is twice the area, which is the weight we want. */
    out[0] = u[1] * v[2] - u[2] * v[1];
    out[1] = u[2] * v[0] - u[0] * v[2];
    out[2] = u[0] * v[1] - u[1] * v[0];
}

/* Accumulates area-weighted face normals; with only_bad, only into vertices whose normal is
 * not a finite non-zero vector (so good normals from the file are kept). */
static void
smooth(struct mesh *m, int only_bad)
{
    char *fix = tool_calloc(m->nvert, 1);
    double (*acc)[3] = tool_calloc(m->nvert, sizeof(*acc));
    size_t i, t;
    int k;

    for (i = 0; i < m->nvert; i++) {
        double l = len3(m->nrm[i]);

        fix[i] = !only_bad || !isfinite(l) || l < 1e-12;
    }
    for (t = 0; t < m->ntri; t++) {
        double fn[3];

        face_normal(m, t, fn);
        if (!isfinite(len3(fn))) {
            continue;
        }
        for (k = 0; k < 3; k++) {
            uint32_t v = m->idx[t][k];

            acc[v][0] += fn[0];
            acc[v][1] += fn[1];
            acc[v][2] += fn[2];
        }
    }
    for (i = 0; i < m->nvert; i++) {
        if (fix[i]) {
            memcpy(m->nrm[i], acc[i], sizeof(acc[i]));
        }
        double l = len3(m->nrm[i]);

        if (!isfinite(l) || l < 1e-300) {
            m->nrm[i][0] = 0.0;
            m->nrm[i][1] = 0.0;
            m->nrm[i][2] = -1.0;
        } else {
            m->nrm[i][0] /= l;
            m->nrm[i][1] /= l;
            m->nrm[i][2] /= l;
        }
    }
    free(acc);
    free(fix);
}

void
mesh_smooth_normals(struct mesh *m)
{
    smooth(m, 0);
}

static int
validate(const char *spec, struct mesh *m)
{
    size_t i;
    int k;

    if (m->ntri == 0) {
        return tool_error(EXIT_INPUT, "%s: the scene has no triangles", spec);
    }
    for (i = 0; i < m->nvert; i++) {
        for (k = 0; k < 3; k++) {
            double c = m->pos[i][k];

            if (!isfinite(c)) {
                return tool_error(EXIT_INPUT, "%s: vertex %zu has a non-finite coordinate", spec,
                                  i);
            }
            if (fabs(c) > MESH_MAX_COORD) {
                return tool_error(EXIT_INPUT,
                                  "%s: vertex %zu has a coordinate of magnitude %.3g, above the "
                                  "limit %.0g",
                                  spec, i, fabs(c), MESH_MAX_COORD);
            }
        }
    }
    for (i = 0; i < m->ntri; i++) {
        for (k = 0; k < 3; k++) {
            if (m->idx[i][k] >= m->nvert) {
                return tool_error(EXIT_INPUT, "%s: triangle %zu references vertex %u of %zu",
                                  spec, i, m->idx[i][k], m->nvert);
            }
        }
    }
    /* Keep the file's normals where they are usable, make smooth ones elsewhere. */
    smooth(m, 1);
    return 0;
}

static int
check_file(const char *path)
{
    struct stat st;

    if (stat(path, &st) != 0) {
        return tool_error(EXIT_INPUT, "%s: %s", path, strerror(errno));
    }
    if (!S_ISREG(st.st_mode)) {
        return tool_error(EXIT_INPUT, "%s: not a regular file", path);
    }
    if (st.st_size == 0) {
        return tool_error(EXIT_INPUT, "%s: empty file", path);
    }
    return 0;
}

static void
append_ai_mesh(struct mesh *m, const struct aiMesh *am, size_t *vcap, size_t *tcap)
{
    size_t base = m->nvert;
    unsigned i, f;

    if (m->nvert + am->mNumVertices > *vcap) {
        *vcap = (m->nvert + am->mNumVertices) * 2;
        m->pos = tool_realloc_array(m->pos, *vcap, sizeof(*m->pos));
        m->nrm = tool_realloc_array(m->nrm, *vcap, sizeof(*m->nrm));
    }
    for (i = 0; i < am->mNumVertices; i++) {
        m->pos[base + i][0] = am->mVertices[i].x;
        m->pos[base + i][1] = am->mVertices[i].y;
        m->pos[base + i][2] = am->mVertices[i].z;
        if (am->mNormals) {
            m->nrm[base + i][0] = am->mNormals[i].x;
            m->nrm[base + i][1] = am->mNormals[i].y;
            m->nrm[base + i][2] = am->mNormals[i].z;
        } else {
            m->nrm[base + i][0] = m->nrm[base + i][1] = m->nrm[base + i][2] = 0.0;
        }
    }
    m->nvert += am->mNumVertices;
    for (f = 0; f < am->mNumFaces; f++) {
        const struct aiFace *face = &am->mFaces[f];

        if (face->mNumIndices != 3) {
            continue; /* points and lines: nothing to shade */
        }
        if (m->ntri == *tcap) {
            *tcap = *tcap ? *tcap * 2 : 1024;
            m->idx = tool_realloc_array(m->idx, *tcap, sizeof(*m->idx));
        }
        for (i = 0; i < 3; i++) {
            /* Out-of-range indices are kept as they are and rejected by validate(). */
            m->idx[m->ntri][i] = (uint32_t)(base + face->mIndices[i]);
            if (face->mIndices[i] >= am->mNumVertices) {
                m->idx[m->ntri][i] = UINT32_MAX;
            }
        }
        m->ntri++;
    }
}

/* Current size of our address space, from /proc (0 if unknown). */
static unsigned long long
vm_size(void)
{
    unsigned long long pages = 0;
    FILE *f = fopen("/proc/self/statm", "r");

    if (f) {
        if (fscanf(f, "%llu", &pages) != 1) {
            pages = 0;
        }
        fclose(f);
    }
    return pages * (unsigned long long)sysconf(_SC_PAGESIZE);
}

static const struct aiScene *
import_bounded(const char *path, unsigned flags)
{
    struct rlimit old, lim;
    unsigned long long cur = vm_size();
    const struct aiScene *sc;
    int limited = 0;

    if (cur && getrlimit(RLIMIT_AS, &old) == 0 &&
        (old.rlim_cur == RLIM_INFINITY || old.rlim_cur > cur + MESH_IMPORT_AS_LIMIT)) {
        lim = old;
        lim.rlim_cur = cur + MESH_IMPORT_AS_LIMIT;
        limited = setrlimit(RLIMIT_AS, &lim) == 0;
    }
    sc = aiImportFile(path, flags);
    if (limited) {
        setrlimit(RLIMIT_AS, &old);
    }
    return sc;
}

static int
load_assimp(const char *path, struct mesh *m)
{
    const struct aiScene *sc;
    size_t vcap = 0, tcap = 0, total = 0;
    unsigned i;
    int rc;

    rc = check_file(path);
    if (rc) {
        return rc;
    }
    if (!strrchr(path, '.') || !aiIsExtensionSupported(strrchr(path, '.'))) {
        return tool_error(EXIT_INPUT,
                          "%s: unsupported file type (assimp reads OBJ, PLY, STL, glTF, Collada "
                          "and more; .tri is the raw triangle list)",
                          path);
    }
    sc = import_bounded(path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                                aiProcess_PreTransformVertices | aiProcess_SortByPType |
                                aiProcess_ValidateDataStructure);
    if (!sc) {
        return tool_error(EXIT_INPUT, "%s: cannot read the mesh: %s", path, aiGetErrorString());
    }
    for (i = 0; i < sc->mNumMeshes; i++) {
        total += sc->mMeshes[i]->mNumFaces;
    }
    if (total > MESH_MAX_TRIS) {
        aiReleaseImport(sc);
        return tool_error(EXIT_INPUT, "%s: %zu faces, more than the limit of %u", path, total,
                          MESH_MAX_TRIS);
    }
    for (i = 0; i < sc->mNumMeshes; i++) {
        append_ai_mesh(m, sc->mMeshes[i], &vcap, &tcap);
    }
    aiReleaseImport(sc);
    return 0;
}

int
mesh_load(const char *spec, struct mesh *m)
{
    int rc;

    memset(m, 0, sizeof(*m));
    if (mesh_is_generated(spec)) {
        rc = shapes_generate(spec, m);
    } else {
        rc = load_assimp(spec, m);
    }
    if (rc == 0) {
        rc = validate(spec, m);
    }
    if (rc) {
        mesh_free(m);
    }
    return rc;
}

int
mesh_is_generated(const char *spec)
{
    return shapes_match(spec) != NULL;
}

void
mesh_free(struct mesh *m)
{
    free(m->pos);
    free(m->nrm);
    free(m->idx);
    memset(m, 0, sizeof(*m));
}
