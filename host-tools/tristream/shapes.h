/*
 * host-tools/tristream/shapes.h - generated meshes: "sphere[:N]" and "torus[:N]".
 *
 * The syntax is documented in mesh.h (mesh_is_generated); the shapes are centred at the
 * origin with analytic unit normals and counter-clockwise front faces.
 */
#ifndef TRISTREAM_SHAPES_H
#define TRISTREAM_SHAPES_H

#include "host-tools/tristream/mesh.h"

/* The shape's name ("sphere", "torus") if SPEC is "NAME" or "NAME:..."; NULL otherwise. */
const char *shapes_match(const char *spec);

/* Generates SPEC into *m (which the caller zeroed). Returns 0 or EXIT_USAGE after printing a
 * message (bad segment count). */
int shapes_generate(const char *spec, struct mesh *m);

#endif
