/*
 * host-tools/tristream/screen.c - the screen-space triangle list and the default lighting
 * (see screen.h).
 */
#include "host-tools/tristream/screen.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "host-tools/tristream/tool.h"

void
screen_light_default(struct screen_light *l)
{
    double k = 1.0 / sqrt(6.0);

    l->dir[0] = -k;
    l->dir[1] = -k;
    l->dir[2] = -2.0 * k;
    l->ka = 0.1;
    l->kd = 0.7;
    l->ks = 0.5;
    l->shininess = 32.0;
    l->color[0] = 200.0;
    l->color[1] = 150.0;
    l->color[2] = 90.0;
}

void
screen_init(struct screen *s, int width, int height)
{
    memset(s, 0, sizeof(*s));
    s->width = width;
    s->height = height;
}

void
screen_push(struct screen *s, const struct screen_tri *t)
{
    s->tri = tool_grow(s->tri, s->ntri, &s->cap, 256, sizeof(*s->tri));
    s->tri[s->ntri++] = *t;
}

void
screen_free(struct screen *s)
{
    free(s->tri);
    memset(s, 0, sizeof(*s));
}
