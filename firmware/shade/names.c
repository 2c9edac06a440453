/*
 * firmware/shade/names.c - method and BRDF names (docs/DESIGN.md 10) <-> ids.
 *
 * The single table of names shared by the firmware, the host tool's --shading/--brdf and the
 * bench's method column.
 */
#include "firmware/shade/shade.h"

#include <errno.h>
#include <string.h>

static const char *const method_names[SHADE_METHOD_COUNT] = {
    [SHADE_VERTEX] = "vertex",
    [SHADE_FLAT] = "flat",
    [SHADE_GOURAUD] = "gouraud",
    [SHADE_GOURAUD_SW] = "gouraud-sw",
    [SHADE_HIGHLIGHT] = "highlight",
    [SHADE_PHONG] = "phong",
    [SHADE_BISHOP_WEIMER] = "bishop-weimer",
    [SHADE_SEGMENTS] = "segments",
    [SHADE_BISECTION] = "bisection",
    [SHADE_SLERP] = "slerp",
    [SHADE_ADAPTIVE] = "adaptive",
};

static const char *const brdf_names[SHADE_BRDF_COUNT] = {
    [SHADE_BRDF_EXACT] = "exact",
    [SHADE_BRDF_TABLE] = "table",
    [SHADE_BRDF_COSK] = "cosk",
    [SHADE_BRDF_SCHLICK] = "schlick",
    [SHADE_BRDF_SCHLICK_MOD] = "schlick-mod",
    [SHADE_BRDF_POLY2] = "poly2",
    [SHADE_BRDF_POLY3] = "poly3",
    [SHADE_BRDF_LYON] = "lyon",
};

static int
lookup(const char *const *names, int count, const char *name)
{
    int i;

    if (name == NULL) {
        return -EINVAL;
    }
    for (i = 0; i < count; i++) {
        if (strcmp(names[i], name) == 0) {
            return i;
        }
    }
    return -EINVAL;
}

const char *
shade_method_name(int method)
{
    if (method < 0 || method >= SHADE_METHOD_COUNT) {
        return NULL;
    }
    return method_names[method];
}

int
shade_method_from_name(const char *name)
{
    return lookup(method_names, SHADE_METHOD_COUNT, name);
}

const char *
shade_brdf_name(int brdf)
{
    if (brdf < 0 || brdf >= SHADE_BRDF_COUNT) {
        return NULL;
    }
    return brdf_names[brdf];
}

int
shade_brdf_from_name(const char *name)
{
    return lookup(brdf_names, SHADE_BRDF_COUNT, name);
}
