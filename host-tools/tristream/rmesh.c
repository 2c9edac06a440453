/*
 * host-tools/tristream/rmesh.c - the retained mesh's quantization and matrices (rmesh.h).
 */
#include "host-tools/tristream/rmesh.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "firmware/link/crc32c.h"
#include "host-tools/tristream/tool.h"

/* The per-triangle materials of the immediate path: a screen with one lit triangle per mesh
 * triangle, coloured as the mesh gives it, through stream_build (its palette). */
static void
state_of(struct stream *f, const struct mesh *d, const struct screen_light *l, int method,
         int brdf, int width, int height)
{
    struct screen s;

    screen_init(&s, width, height);
    for (size_t t = 0; t < d->ntri; t++) {
        struct screen_tri tri;

        memset(&tri, 0, sizeof(tri));
        tri.kind = SCREEN_TRI_LIT;
        if (d->colored && d->colored[t]) {
            tri.colored = 1;
            memcpy(tri.color, d->rgb[t], sizeof(tri.color));
        }
        screen_push(&s, &tri);
    }
    stream_build(f, &s, l, method, brdf);
    screen_free(&s);
}

int
rmesh_build(struct rmesh *q, const struct mesh *d, const struct screen_light *l, int method,
            int brdf, int width, int height, uint8_t mesh)
{
    double lo[3], hi[3], big = 0.0;
    uint8_t bits = d->nvert > 65536 ? 32 : 16, flags;
    int32_t(*pos)[3];
    int16_t(*nrm)[3];
    uint32_t bad;

    memset(q, 0, sizeof(*q));
    for (int k = 0; k < 3; k++) {
        lo[k] = hi[k] = d->pos[0][k];
    }
    for (size_t i = 1; i < d->nvert; i++) {
        for (int k = 0; k < 3; k++) {
            lo[k] = fmin(lo[k], d->pos[i][k]);
            hi[k] = fmax(hi[k], d->pos[i][k]);
        }
    }
    for (int k = 0; k < 3; k++) {
        q->c[k] = 0.5 * (lo[k] + hi[k]);
        big = fmax(big, 0.5 * (hi[k] - lo[k]));
    }
    if (!(big > 0.0) || d->nvert > UINT32_MAX || d->ntri > UINT32_MAX) {
        return tool_error(EXIT_INPUT, "the mesh has no extent, or too many vertices");
    }
    q->scale = RMESH_EXTENT / big;
    state_of(&q->state, d, l, method, brdf, width, height);
    flags = q->state.nmat > 1 ? MSG_MESH_F_MATERIALS : 0;
    if (msg_mesh_layout((uint32_t)d->nvert, (uint32_t)d->ntri, bits, flags, &q->lay) != 0) {
        return tool_error(EXIT_INPUT, "the mesh is too large for an upload (over 4 GB)");
    }
    q->bytes = tool_calloc(q->lay.total, 1);
    pos = (int32_t(*)[3])(void *)q->bytes;
    nrm = (int16_t(*)[3])(void *)(q->bytes + q->lay.nrm);
    for (size_t i = 0; i < d->nvert; i++) {
        for (int k = 0; k < 3; k++) {
            pos[i][k] = (int32_t)lrint((d->pos[i][k] - q->c[k]) * q->scale);
            nrm[i][k] = (int16_t)lrint(fmin(1.0, fmax(-1.0, d->nrm[i][k])) * 16384.0);
        }
    }
    for (size_t t = 0; t < d->ntri; t++) {
        for (int k = 0; k < 3; k++) {
            if (bits == 16) {
                ((uint16_t *)(void *)(q->bytes + q->lay.idx))[3 * t + k] = (uint16_t)d->idx[t][k];
            } else {
                ((uint32_t *)(void *)(q->bytes + q->lay.idx))[3 * t + k] = d->idx[t][k];
            }
        }
        if (flags) {
            ((uint16_t *)(void *)(q->bytes + q->lay.mat))[t] = q->state.tri[t].material;
        }
    }
    q->vx.nvert = (uint32_t)d->nvert;
    q->vx.ntri = (uint32_t)d->ntri;
    q->vx.pos = (const int32_t(*)[3])pos;
    q->vx.nrm = (const int16_t(*)[3])nrm;
    q->vx.idx = q->bytes + q->lay.idx;
    q->vx.idx_bits = bits;
    q->vx.material = flags ? (const uint16_t *)(const void *)(q->bytes + q->lay.mat) : NULL;
    if (vx_mesh_check(&q->vx, &bad) != 0) {
        return tool_error(EXIT_INPUT, "the vertex stage refuses the quantized mesh (%lu)",
                          (unsigned long)bad);
    }
    q->begin.mesh = mesh;
    q->begin.idx_bits = bits;
    q->begin.flags = flags;
    q->begin.nvert = q->vx.nvert;
    q->begin.ntri = q->vx.ntri;
    q->begin.key = crc32c(q->bytes, q->lay.total);
    return 0;
}

void
rmesh_draw(const struct rmesh *q, const struct view_camera *vc, uint32_t frame_id,
           struct msg_draw *d)
{
    double m[3][3], t[3], e[3], reach = vc->far * q->scale, vs;

    /* view = rows rot p + rows (c - eye) scale, in integer units of the mesh */
    for (int k = 0; k < 3; k++) {
        e[k] = (q->c[k] - vc->eye[k]) * q->scale;
    }
    for (int i = 0; i < 3; i++) {
        t[i] = 0.0;
        for (int j = 0; j < 3; j++) {
            m[i][j] = 0.0;
            for (int k = 0; k < 3; k++) {
                m[i][j] += vc->rows[i][k] * vc->rot[k][j];
            }
            t[i] += vc->rows[i][j] * e[j];
        }
    }
    for (int i = 0; i < 3; i++) {
        double r = fabs(t[i]);

        for (int j = 0; j < 3; j++) {
            r += fabs(m[i][j]) * q->vx.bound[j];
        }
        reach = fmax(reach, r);
    }
    vs = reach > 0.99 * VX_VIEW_MAX ? 0.99 * VX_VIEW_MAX / reach : 1.0;
    memset(d, 0, sizeof(*d));
    d->frame_id = frame_id;
    d->mesh = q->begin.mesh;
    d->flags = MSG_BEGIN_CLEAR_COLOR | MSG_BEGIN_CLEAR_DEPTH;
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++) {
            d->m[i][j] = (int32_t)lrint(m[i][j] * vs * 1073741824.0);
        }
        d->t[i] = (int32_t)lrint(t[i] * vs);
    }
    d->focal = (uint32_t)lrint(vc->focal * 65536.0);
    d->near = (int32_t)lrint(fmax(vc->near * q->scale * vs, VX_NEAR_MIN));
    d->far = (int32_t)lrint(vc->far * q->scale * vs);
}

void
rmesh_free(struct rmesh *q)
{
    free(q->bytes);
    stream_free(&q->state);
    memset(q, 0, sizeof(*q));
}
