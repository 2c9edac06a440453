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

/* The diffuse colour of material MI of the scene (0-1), or 0 if it has none worth using.
 * Importers give a file without materials one of their own: named DefaultMaterial (OBJ, STL)
 * or unnamed with only a diffuse grey or white (OFF, PLY, glTF's default); a file's own
 * material has a name, or (glTF) a base colour. */
static int
material_rgb(const struct aiScene *sc, unsigned mi, double rgb[3])
{
    const struct aiMaterial *mat;
    struct aiString name;
    struct aiColor4D c;
    int named;

    if (mi >= sc->mNumMaterials) {
        return 0;
    }
    mat = sc->mMaterials[mi];
    named = aiGetMaterialString(mat, AI_MATKEY_NAME, &name) == aiReturn_SUCCESS &&
            name.length > 0;
    if (named && strcmp(name.data, AI_DEFAULT_MATERIAL_NAME) == 0) {
        return 0;
    }
    if (aiGetMaterialColor(mat, AI_MATKEY_BASE_COLOR, &c) != aiReturn_SUCCESS &&
        (!named || aiGetMaterialColor(mat, AI_MATKEY_COLOR_DIFFUSE, &c) != aiReturn_SUCCESS)) {
        return 0;
    }
    rgb[0] = c.r;
    rgb[1] = c.g;
    rgb[2] = c.b;
    return 1;
}

/* 0-1 colour channels to 0-255; NaN and out-of-range values are clamped. */
static void
to255(double rgb[3])
{
    int k;

    for (k = 0; k < 3; k++) {
        double v = rgb[k] * 255.0;

        rgb[k] = v > 0.0 ? fmin(v, 255.0) : 0.0;
    }
}

/* Colour of the triangle T (just appended from AM, whose vertex 0 is mesh vertex BASE).
 * Returns 1 and sets rgb, or 0. */
static int
face_rgb(const struct aiScene *sc, const struct aiMesh *am, const struct mesh *m, size_t base,
         size_t t, double rgb[3])
{
    int k, c;

    if (am->mColors[0]) {
        memset(rgb, 0, 3 * sizeof(*rgb));
        for (k = 0; k < 3; k++) {
            const struct aiColor4D *vc = &am->mColors[0][m->idx[t][k] - base];

            rgb[0] += vc->r / 3.0;
            rgb[1] += vc->g / 3.0;
            rgb[2] += vc->b / 3.0;
        }
        for (c = 0; c < 3; c++) {
            if (!isfinite(rgb[c])) {
                rgb[c] = 0.0;
            }
        }
        to255(rgb);
        return 1;
    }
    if (material_rgb(sc, am->mMaterialIndex, rgb)) {
        to255(rgb);
        return 1;
    }
    return 0;
}

/* Vote of the triangles [t0, m->ntri): the area-weighted agreement of the vertex normals with
 * the geometric normal of the counter-clockwise winding. Negative: most point against it.
 * Triangles with indices out of range (rejected later by validate) or non-finite data do not
 * vote; unusable (zero) normals vote nothing either. */
static double
winding_vote(const struct mesh *m, size_t t0)
{
    double vote = 0.0;
    size_t t;
    int k;

    for (t = t0; t < m->ntri; t++) {
        double fn[3];

        if (m->idx[t][0] >= m->nvert || m->idx[t][1] >= m->nvert ||
            m->idx[t][2] >= m->nvert) {
            continue;
        }
        face_normal(m, t, fn);
        for (k = 0; k < 3; k++) {
            const double *n = m->nrm[m->idx[t][k]];
            double d = fn[0] * n[0] + fn[1] * n[1] + fn[2] * n[2];
            double l = len3(n);

            if (isfinite(d) && l > 1e-12) {
                vote += d / l;
            }
        }
    }
    return vote;
}

/* Appends AM (a mesh of SC). Returns 1 if its normals were flipped (o->keep_normals == 0 and
 * the winding vote says they point inward), else 0. */
static int
append_ai_mesh(struct mesh *m, const struct aiScene *sc, const struct aiMesh *am,
               const struct mesh_opts *o, size_t *vcap, size_t *tcap)
{
    size_t base = m->nvert, t0 = m->ntri;
    unsigned i, f;
    int flipped = 0;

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
        double rgb[3];
        int ok = 1;

        if (face->mNumIndices != 3) {
            continue; /* points and lines: nothing to shade */
        }
        if (m->ntri == *tcap) {
            *tcap = *tcap ? *tcap * 2 : 1024;
            m->idx = tool_realloc_array(m->idx, *tcap, sizeof(*m->idx));
            m->rgb = tool_realloc_array(m->rgb, *tcap, sizeof(*m->rgb));
            m->colored = tool_realloc_array(m->colored, *tcap, sizeof(*m->colored));
        }
        for (i = 0; i < 3; i++) {
            /* Out-of-range indices are kept as they are and rejected by validate(). */
            m->idx[m->ntri][i] = (uint32_t)(base + face->mIndices[i]);
            if (face->mIndices[i] >= am->mNumVertices) {
                m->idx[m->ntri][i] = UINT32_MAX;
                ok = 0;
            }
        }
        m->colored[m->ntri] = ok && face_rgb(sc, am, m, base, m->ntri, rgb);
        if (m->colored[m->ntri]) {
            memcpy(m->rgb[m->ntri], rgb, sizeof(rgb));
        } else {
            memset(m->rgb[m->ntri], 0, sizeof(rgb));
        }
        m->ntri++;
    }
    if (am->mNormals && !o->keep_normals && winding_vote(m, t0) < 0.0) {
        for (i = 0; i < am->mNumVertices; i++) {
            m->nrm[base + i][0] = -m->nrm[base + i][0];
            m->nrm[base + i][1] = -m->nrm[base + i][1];
            m->nrm[base + i][2] = -m->nrm[base + i][2];
        }
        flipped = 1;
    }
    return flipped;
}

/* Drops the colour planes when no triangle has a colour or when FORCE (mesh_opts.no_colors),
 * so the user's colour is used. */
static void
drop_colors(struct mesh *m, int force)
{
    size_t t;

    for (t = 0; t < m->ntri && !force; t++) {
        if (m->colored[t]) {
            return;
        }
    }
    free(m->rgb);
    free(m->colored);
    m->rgb = NULL;
    m->colored = NULL;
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
load_assimp(const char *path, const struct mesh_opts *o, struct mesh *m)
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
        m->flipped_meshes += (size_t)append_ai_mesh(m, sc, sc->mMeshes[i], o, &vcap, &tcap);
    }
    if (m->flipped_meshes) {
        fprintf(stderr,
                "tristream: %s: the normals of %zu of its %u meshes point against the "
                "counter-clockwise winding of their faces; following the winding "
                "(--keep-normals keeps the file's normals)\n",
                path, m->flipped_meshes, sc->mNumMeshes);
    }
    aiReleaseImport(sc);
    drop_colors(m, o->no_colors);
    return 0;
}

int
mesh_load(const char *spec, struct mesh *m)
{
    return mesh_load_opts(spec, NULL, m);
}

int
mesh_load_opts(const char *spec, const struct mesh_opts *o, struct mesh *m)
{
    static const struct mesh_opts defaults;
    int rc;

    memset(m, 0, sizeof(*m));
    if (mesh_is_generated(spec)) {
        rc = shapes_generate(spec, m);
    } else {
        rc = load_assimp(spec, o ? o : &defaults, m);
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
    free(m->rgb);
    free(m->colored);
    memset(m, 0, sizeof(*m));
}
