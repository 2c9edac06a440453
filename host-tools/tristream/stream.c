/*
 * host-tools/tristream/stream.c - the frame's wire form (see stream.h).
 */
#include "host-tools/tristream/stream.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "firmware/link/crc32c.h"
#include "firmware/link/wire.h"
#include "host-tools/tristream/palette.h"
#include "host-tools/tristream/quant.h"
#include "host-tools/tristream/tool.h"

/* Sets every record's material and returns the materials' colours in PAL (see stream.h). */
static size_t
assign_materials(struct stream *f, const struct screen *s, const struct screen_light *l,
                 uint8_t (*pal)[3])
{
    double (*rgb)[3];
    uint16_t *index;
    size_t i, nlit = 0, colored = 0, n;
    int c;

    for (i = 0; i < s->ntri; i++) {
        colored += s->tri[i].kind == SCREEN_TRI_LIT && s->tri[i].colored;
    }
    if (colored == 0) {
        for (c = 0; c < 3; c++) {
            pal[0][c] = (uint8_t)nearbyint(fmin(255.0, fmax(0.0, l->color[c])));
        }
        return 1;
    }
    rgb = tool_calloc(s->ntri, sizeof(*rgb));
    index = tool_calloc(s->ntri, sizeof(*index));
    for (i = 0; i < s->ntri; i++) {
        if (s->tri[i].kind == SCREEN_TRI_LIT) {
            memcpy(rgb[nlit++], s->tri[i].colored ? s->tri[i].color : l->color, sizeof(*rgb));
        }
    }
    n = palette_build((const double (*)[3])rgb, nlit, MSG_MAX_MATERIALS, pal, index);
    for (i = 0, nlit = 0; i < s->ntri; i++) {
        if (f->tri[i].format == MSG_TRI_FMT_LIT) {
            f->tri[i].material = index[nlit++];
        }
    }
    free(index);
    free(rgb);
    return n;
}

static void
put_records(struct stream *f)
{
    uint32_t crc = CRC32C_INIT;
    size_t i;

    f->rec = tool_calloc(f->ntri ? f->ntri : 1, MSG_TRI_LIT_SIZE);
    for (i = 0; i < f->ntri; i++) {
        int n = msg_tri_put(f->rec + i * MSG_TRI_LIT_SIZE, MSG_TRI_LIT_SIZE, &f->tri[i]);

        crc = crc32c_update(crc, f->rec + i * MSG_TRI_LIT_SIZE, (size_t)(n > 0 ? n : 0));
    }
    f->stream_crc = crc ^ CRC32C_XOROUT;
}

void
stream_build(struct stream *f, const struct screen *s, const struct screen_light *l, int method,
             int brdf)
{
    uint8_t pal[MSG_MAX_MATERIALS][3];
    struct msg_state_item *it;
    size_t i, k;

    memset(f, 0, sizeof(*f));
    f->width = s->width;
    f->height = s->height;
    f->ntri = s->ntri;
    f->tri = tool_calloc(s->ntri ? s->ntri : 1, sizeof(*f->tri));
    for (i = 0; i < s->ntri; i++) {
        quant_tri(&s->tri[i], &f->tri[i]);
    }
    f->nmat = assign_materials(f, s, l, pal);
    put_records(f);

    it = &f->item[f->nitems++];
    it->type = MSG_ST_VIEWPORT;
    it->u.viewport.w = (uint16_t)s->width;
    it->u.viewport.h = (uint16_t)s->height;
    it = &f->item[f->nitems++];
    it->type = MSG_ST_SHADING;
    it->u.shading.method = (uint8_t)method;
    it->u.shading.brdf = (uint8_t)brdf;
    it = &f->item[f->nitems++];
    it->type = MSG_ST_LIGHT;
    quant_light(l, &it->u.light);
    for (k = 0; k < f->nmat; k++) {
        struct screen_light m = *l;

        for (i = 0; i < 3; i++) {
            m.color[i] = pal[k][i];
        }
        it = &f->item[f->nitems++];
        it->type = MSG_ST_MATERIAL;
        quant_material(&m, &it->u.material);
        it->u.material.index = (uint8_t)k;
        /* The reference sees the quantized light and material, as the device does. */
        quant_snap_light(&m);
        f->ref_mat[k].ka = m.ka;
        f->ref_mat[k].kd = m.kd;
        f->ref_mat[k].ks = m.ks;
        f->ref_mat[k].n = m.shininess;
        for (i = 0; i < 3; i++) {
            f->ref_mat[k].rgb[i] = (uint8_t)m.color[i];
        }
        if (k == 0) {
            memcpy(f->ref_light, m.dir, sizeof(f->ref_light));
        }
    }
    it = &f->item[f->nitems++];
    it->type = MSG_ST_CLEAR;
    memset(it->u.clear.rgb, 0, sizeof(it->u.clear.rgb));
    it->u.clear.depth = 0xFFFFFFFFu;
    f->begin_flags = MSG_BEGIN_CLEAR_COLOR | MSG_BEGIN_CLEAR_DEPTH;
}

size_t
stream_state_payload(const struct stream *f, int *next, uint8_t *buf, size_t cap)
{
    size_t len = 0;

    while (*next < f->nitems && msg_state_append(buf, cap, &len, &f->item[*next]) >= 0) {
        (*next)++;
    }
    return len;
}

void
stream_subset(const struct stream *f, const uint8_t *keep, struct stream *dst)
{
    size_t i;

    *dst = *f;
    dst->ntri = 0;
    dst->tri = tool_calloc(f->ntri ? f->ntri : 1, sizeof(*dst->tri));
    for (i = 0; i < f->ntri; i++) {
        if (keep[i]) {
            dst->tri[dst->ntri++] = f->tri[i];
        }
    }
    put_records(dst);
}

size_t
stream_batch_payload(const struct stream *f, uint32_t frame_id, size_t first, uint8_t *buf,
                     size_t cap, size_t *count)
{
    struct msg_tri_batch b;
    uint8_t format = f->tri[first].format;
    size_t size = msg_tri_size(format), max = (cap - MSG_TRI_BATCH_HDR) / size, n = 0, len;

    while (n < max && n < 255 && first + n < f->ntri && f->tri[first + n].format == format) {
        n++;
    }
    memset(&b, 0, sizeof(b));
    b.frame_id = frame_id;
    b.first_index = (uint32_t)first;
    b.count = (uint8_t)n;
    b.format = format;
    msg_tri_batch_hdr_put(buf, cap, &b);
    len = MSG_TRI_BATCH_HDR;
    for (size_t i = 0; i < n; i++) {
        memcpy(buf + len, f->rec + (first + i) * MSG_TRI_LIT_SIZE, size);
        len += size;
    }
    *count = n;
    return len;
}

size_t
stream_wire_bytes(const struct stream *f)
{
    /* A decoded frame of at most LINK_MAX_FRAME bytes is one COBS block: one code byte, and a
     * delimiter; LINK_MAX_WIRE counts both. */
    const size_t per_msg = LINK_OVERHEAD + (LINK_MAX_WIRE - LINK_MAX_FRAME);
    uint8_t p[LINK_MAX_PAYLOAD];
    size_t bytes = 0, first = 0, count, len;
    int next = 0;

    while ((len = stream_state_payload(f, &next, p, sizeof(p))) > 0) {
        bytes += per_msg + len;
    }
    bytes += per_msg + MSG_BEGIN_FRAME_SIZE;
    while (first < f->ntri) {
        len = stream_batch_payload(f, 0, first, p, sizeof(p), &count);
        bytes += per_msg + len;
        first += count;
    }
    return bytes + per_msg + MSG_END_FRAME_SIZE;
}

void
stream_ref_scene(const struct stream *f, struct ref_scene *rs)
{
    struct ref_tri *t = tool_calloc(f->ntri, sizeof(*t));
    size_t i;
    int k, c;

    memset(rs, 0, sizeof(*rs));
    for (i = 0; i < f->ntri; i++) {
        const struct msg_tri *q = &f->tri[i];

        t[i].lit = q->format == MSG_TRI_FMT_LIT;
        t[i].material = t[i].lit ? q->material : 0;
        for (k = 0; k < 3; k++) {
            t[i].v[k].x = q->v[k].x;
            t[i].v[k].y = q->v[k].y;
            /* The rasterizer keeps the top 24 bits of the Q0.32 depth. */
            t[i].v[k].z = q->v[k].z >> 8;
            for (c = 0; c < 3; c++) {
                t[i].v[k].n[c] = q->v[k].n[c];
                t[i].v[k].rgb[c] = q->v[k].rgb[c];
            }
        }
    }
    rs->width = f->width;
    rs->height = f->height;
    memcpy(rs->light, f->ref_light, sizeof(rs->light));
    rs->materials = f->ref_mat;
    rs->n_materials = f->nmat;
    rs->tris = t;
    rs->n_tris = f->ntri;
}

void
stream_ref_scene_free(struct ref_scene *rs)
{
    free((void *)rs->tris);
    memset(rs, 0, sizeof(*rs));
}

void
stream_free(struct stream *f)
{
    free(f->tri);
    free(f->rec);
    memset(f, 0, sizeof(*f));
}
