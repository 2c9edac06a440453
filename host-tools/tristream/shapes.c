/*
 * host-tools/tristream/shapes.c - generated sphere and torus meshes (see shapes.h).
 *
 * Both are (u, v) grids: u goes around the axis (y), v from pole to pole (sphere) or around the
 * tube (torus). Grid points are shared so normals are smooth; the sphere's pole rows are
 * degenerate quads whose zero-area halves are skipped.
 */
#include "host-tools/tristream/shapes.h"

#include <errno.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "host-tools/tristream/tool.h"

#define SHAPES_MAX_SEG 2048
#define TORUS_TUBE 0.4 /* tube radius / ring radius */
/* The ring lies in the xz plane, so the default camera (along -z) would see it edge-on;
 * tilted 60 degrees about x it shows its hole (mesh.view_rotate). */
#define TORUS_VIEW_TILT 60.0

struct shape {
    const char *name;
    unsigned default_seg;
};

static const struct shape shapes[] = {
    {"sphere", 32},
    {"torus", 48},
};

static const struct shape *
find(const char *spec)
{
    size_t i, n;

    for (i = 0; i < sizeof(shapes) / sizeof(shapes[0]); i++) {
        n = strlen(shapes[i].name);
        if (strncmp(spec, shapes[i].name, n) == 0 && (spec[n] == '\0' || spec[n] == ':')) {
            return &shapes[i];
        }
    }
    return NULL;
}

const char *
shapes_match(const char *spec)
{
    const struct shape *s = find(spec);

    return s ? s->name : NULL;
}

/* Point (u, v) of the grid, u, v in [0, 1]. */
static void
eval(int torus, double u, double v, double p[3], double n[3])
{
    double a = 2.0 * M_PI * u;

    if (!torus) {
        double b = M_PI * v; /* 0 at the north pole (+y) */

        n[0] = sin(b) * cos(a);
        n[1] = cos(b);
        n[2] = -sin(b) * sin(a);
        memcpy(p, n, 3 * sizeof(double));
    } else {
        double b = 2.0 * M_PI * v;
        double r = 1.0 + TORUS_TUBE * cos(b);

        n[0] = cos(b) * cos(a);
        n[1] = sin(b);
        n[2] = -cos(b) * sin(a);
        p[0] = r * cos(a);
        p[1] = TORUS_TUBE * sin(b);
        p[2] = -r * sin(a);
    }
}

static void
add_tri(struct mesh *m, uint32_t a, uint32_t b, uint32_t c)
{
    m->idx[m->ntri][0] = a;
    m->idx[m->ntri][1] = b;
    m->idx[m->ntri][2] = c;
    m->ntri++;
}

int
shapes_generate(const char *spec, struct mesh *m)
{
    const struct shape *s = find(spec);
    unsigned long nu;
    unsigned i, j, nv;
    int torus;
    char *end;

    if (!s) {
        return tool_error(EXIT_USAGE, "%s: not a generated shape", spec);
    }
    torus = strcmp(s->name, "torus") == 0;
    if (torus) {
        m->view_rotate[0] = TORUS_VIEW_TILT;
    }
    nu = s->default_seg;
    if (spec[strlen(s->name)] == ':') {
        const char *arg = spec + strlen(s->name) + 1;

        errno = 0;
        nu = strtoul(arg, &end, 10);
        if (errno || end == arg || *end != '\0' || nu < 3 || nu > SHAPES_MAX_SEG) {
            return tool_error(EXIT_USAGE, "%s: expected %s:N with 3 <= N <= %u", spec, s->name,
                              SHAPES_MAX_SEG);
        }
    }
    nv = (unsigned)(nu / 2 < 2 ? 2 : nu / 2);
    m->nvert = (size_t)(nu + 1) * (nv + 1);
    m->pos = tool_calloc(m->nvert, sizeof(*m->pos));
    m->nrm = tool_calloc(m->nvert, sizeof(*m->nrm));
    m->idx = tool_calloc((size_t)nu * nv * 2, sizeof(*m->idx));
    for (j = 0; j <= nv; j++) {
        for (i = 0; i <= nu; i++) {
            size_t k = (size_t)j * (nu + 1) + i;

            eval(torus, (double)i / (double)nu, (double)j / (double)nv, m->pos[k], m->nrm[k]);
        }
    }
    for (j = 0; j < nv; j++) {
        for (i = 0; i < nu; i++) {
            uint32_t a = (uint32_t)(j * (nu + 1) + i);
            uint32_t b = a + 1;
            uint32_t c = a + (uint32_t)(nu + 1);
            uint32_t d = c + 1;

            /* Counter-clockwise seen from outside: on the sphere v runs from the north pole
             * down, on the torus it runs the other way round relative to the normal. */
            if (torus) {
                add_tri(m, a, b, c);
                add_tri(m, b, d, c);
                continue;
            }
            if (j != 0) {
                add_tri(m, a, c, b);
            }
            if (j != nv - 1) {
                add_tri(m, b, c, d);
            }
        }
    }
    return 0;
}
