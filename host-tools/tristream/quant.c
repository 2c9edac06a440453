/*
 * host-tools/tristream/quant.c - scene to wire-record quantization (see quant.h).
 */
#include "host-tools/tristream/quant.h"

#include <math.h>
#include <string.h>

static long
clampl(double v, long lo, long hi)
{
    double r = nearbyint(v);

    if (!(r >= (double)lo)) { /* also catches NaN */
        return lo;
    }
    if (r > (double)hi) {
        return hi;
    }
    return (long)r;
}

static uint32_t
depth_q32(double z)
{
    double r = nearbyint(z * 4294967296.0);

    if (!(r >= 0.0)) {
        return 0;
    }
    if (r >= 4294967295.0) {
        return 0xFFFFFFFFu;
    }
    return (uint32_t)r;
}

void
quant_tri(const struct screen_tri *t, struct msg_tri *out)
{
    int k, i;

    memset(out, 0, sizeof(*out));
    out->format = t->kind == SCREEN_TRI_COLOR ? MSG_TRI_FMT_RGB : MSG_TRI_FMT_LIT;
    out->material = t->material;
    for (k = 0; k < 3; k++) {
        const struct screen_vertex *v = &t->v[k];

        out->v[k].x = (int16_t)clampl(v->x * 16.0, INT16_MIN, INT16_MAX);
        out->v[k].y = (int16_t)clampl(v->y * 16.0, INT16_MIN, INT16_MAX);
        out->v[k].z = depth_q32(v->z);
        for (i = 0; i < 3; i++) {
            if (out->format == MSG_TRI_FMT_LIT) {
                out->v[k].n[i] = (int16_t)clampl(v->n[i] * 16384.0, -16384, 16384);
            } else {
                out->v[k].rgb[i] = (uint8_t)clampl(v->rgb[i], 0, 255);
            }
        }
    }
}

void
quant_light(const struct screen_light *l, struct msg_light *out)
{
    int i;

    memset(out, 0, sizeof(*out));
    for (i = 0; i < 3; i++) {
        out->dir[i] = (int16_t)clampl(l->dir[i] * 16384.0, -16384, 16384);
    }
}

void
quant_material(const struct screen_light *l, struct msg_material *out)
{
    int i;

    memset(out, 0, sizeof(*out));
    for (i = 0; i < 3; i++) {
        out->rgb[i] = (uint8_t)clampl(l->color[i], 0, 255);
    }
    out->ka = (uint16_t)clampl(l->ka * 32768.0, 0, 65535);
    out->kd = (uint16_t)clampl(l->kd * 32768.0, 0, 65535);
    out->ks = (uint16_t)clampl(l->ks * 32768.0, 0, 65535);
    out->shininess = (uint16_t)clampl(l->shininess, 1, 1000);
}

void
quant_snap_light(struct screen_light *l)
{
    struct msg_light ql;
    struct msg_material qm;
    int i;

    quant_light(l, &ql);
    quant_material(l, &qm);
    for (i = 0; i < 3; i++) {
        l->dir[i] = ql.dir[i] / 16384.0;
        l->color[i] = qm.rgb[i];
    }
    l->ka = qm.ka / 32768.0;
    l->kd = qm.kd / 32768.0;
    l->ks = qm.ks / 32768.0;
    l->shininess = qm.shininess;
}
