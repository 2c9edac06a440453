/*
 * host-tools/ref/ref.h - the double-precision reference renderer (host only).
 *
 * Owns the ground truth every shading method is measured against: per-pixel Blinn-Phong with
 * screen-space linearly interpolated vertex normals, renormalized at every pixel, rasterized
 * with the device's coverage rule. It shares no code with firmware/ (no fixed-point kernels,
 * no rasterizer model): two independent implementations that agree are the evidence.
 *
 * Input is what the device receives, not what the host had before quantization:
 *   - x, y: Q12.4 integers (pixel units * 16), origin at the framebuffer's top-left corner,
 *     x right, y down. Pixel (i, j) has its centre at (i + 0.5, j + 0.5), i.e. at
 *     (16 i + 8, 16 j + 8) in Q12.4.
 *   - z: 24-bit depth, 0 nearest, 0xffffff farthest (a Q0.32 wire depth: pass z >> 8).
 *   - normals: Q1.14 int16 (16384 = 1.0), dequantized to double and normalized per vertex.
 *   - or, for unlit `tri` records, 8-bit vertex colours (Gouraud, no lighting).
 *
 * Coverage (exact integer arithmetic on the Q12.4 values, int64 products, no rounding):
 *   Both windings are drawn; a clockwise-on-screen triangle is reordered first. With the
 *   vertices ordered so that area2 = (b-a) x (c-a) > 0 (y down), the edge function of the
 *   directed edge p->q at a point s is E(s) = (qx-px)(sy-py) - (qy-py)(sx-px), positive inside.
 *   A pixel centre is covered when all three E >= 0, where E == 0 counts only on a top edge
 *   (dy == 0 and dx > 0: horizontal with the interior below) or a left edge (dy < 0: the
 *   interior to its right). So two triangles sharing an edge never both own a centre on it.
 *   A triangle with area2 == 0 covers nothing (no division is attempted).
 *   Pixels outside the framebuffer are never touched.
 *
 * Depth: z is interpolated linearly in screen space (barycentric weights from the same exact
 * edge functions) in double. A pixel is written when z < zbuf (strictly nearer wins); on a tie
 * the triangle drawn first (lower index) keeps the pixel. zbuf starts at +infinity, so even
 * z = 0xffffff is drawn over the background.
 *
 * Lighting (one directional light, the viewer at infinity), per channel c of R, G, B:
 *   out_c = clamp(C_c (ka + kd max(0, N.L)) + 255 ks max(0, N.H)^n, 0, 255)
 *   H = normalize(L + V), V = (0, 0, -1) (toward the viewer; z points away from the viewer).
 * N is the screen-space linear interpolation of the unit vertex normals, renormalized. If the
 * interpolated normal has length < 1e-12 (antiparallel vertex normals, docs/METHODS.md H10) the
 * pixel gets the ambient term only. The 8-bit value is floor(exact + 0.5) (round half up);
 * the unrounded, clamped value is kept in ref_image.exact for sub-level metrics.
 * For unlit triangles: out_c = clamp(sum_k w_k C_k,c), rounded the same way.
 */
#ifndef HOST_TOOLS_REF_REF_H
#define HOST_TOOLS_REF_REF_H

#include <math.h>
#include <stddef.h>
#include <stdint.h>

#define REF_Q4_ONE    16      /* Q12.4: 16 units per pixel */
#define REF_Q14_ONE   16384   /* Q1.14: 1.0 */
#define REF_Z_MAX     0xffffffu
#define REF_MAX_DIM   8192    /* largest framebuffer side accepted */

struct ref_vertex {
    int32_t x, y;      /* Q12.4 pixel units */
    uint32_t z;        /* 24-bit depth, 0 nearest; values above REF_Z_MAX are rejected */
    int16_t n[3];      /* Q1.14 normal (lit triangles); any nonzero length */
    uint8_t rgb[3];    /* vertex colour (unlit triangles) */
};

struct ref_tri {
    struct ref_vertex v[3];
    uint16_t material; /* index into ref_scene.materials (lit triangles) */
    uint8_t lit;       /* 1: `trin` (lit with L and the material); 0: `tri` (vertex colours) */
};

struct ref_material {
    double ka, kd, ks; /* ambient, diffuse, specular coefficients, each in [0, 2] */
    double n;          /* shininess, in [1, 1000] (need not be an integer) */
    uint8_t rgb[3];    /* material colour C */
};

struct ref_scene {
    int width, height;                    /* framebuffer, 1..REF_MAX_DIM */
    double light[3];                      /* direction toward the light; normalized here */
    uint8_t background[3];                /* colour of uncovered pixels */
    const struct ref_material *materials; /* n_materials entries */
    size_t n_materials;
    const struct ref_tri *tris;           /* drawn in index order */
    size_t n_tris;
};

/* A rendered or loaded image. rgb is always present; the other planes are NULL for an image
 * read from a file. All planes are row-major, top row first, width * height pixels. */
struct ref_image {
    int width, height;
    uint8_t *rgb;      /* 3 bytes per pixel */
    uint8_t *mask;     /* 1 = covered by some triangle */
    int32_t *tri_id;   /* index of the triangle that owns the pixel, -1 if none */
    double *exact;     /* 3 per pixel: the unrounded clamped value in [0, 255] */
};

/* Render scene into out (which must be empty or freed; all planes are allocated here).
 * Return: 0, -EINVAL for a bad scene (size, material index or range, z range, coordinates
 * beyond +-2^24 Q12.4 units, a zero vertex normal of a lit triangle, a non-finite or zero light,
 * L + V == 0), -ENOMEM. On error out holds nothing. */
int ref_render(const struct ref_scene *scene, struct ref_image *out);

/* Allocate rgb only (planes = 0: rgb; REF_PLANES_ALL: every plane), zero-filled.
 * Return 0, -EINVAL (size) or -ENOMEM. */
#define REF_PLANES_ALL 1
int ref_image_alloc(struct ref_image *img, int width, int height, int planes);
void ref_image_free(struct ref_image *img);

/* The lighting model on one normal (any nonzero length; normalized here), in double.
 * light: direction toward the light (normalized here). out[c]: unrounded, clamped to
 * [0, 255]. Return 0 or -EINVAL (L + V == 0 or a non-finite input). For analytic tests. */
int ref_shade_normal(const double light[3], const struct ref_material *m, const double normal[3],
                     double out[3]);

/* Coverage of one pixel centre (i, j) by the triangle (x[k], y[k]) in Q12.4, by the rule
 * above. Independent of the framebuffer. Return 1 covered, 0 not. */
int ref_covers(const int32_t x[3], const int32_t y[3], int i, int j);

/* Number of pixel centres of the framebuffer [0, width) x [0, height) that tri covers (before
 * any depth test). */
size_t ref_tri_coverage(const struct ref_tri *tri, int width, int height);

/* Round a clamped exact value to the 8-bit level: floor(v + 0.5), clamped to [0, 255]. */
uint8_t ref_round8(double v);

/* Pack a double RGB triple as 0xRRGGBB: each channel rounded by nearbyint (the current rounding
 * mode, ties to even by default; not ref_round8's half up) and clamped to [0, 255], NaN to 0.
 * The one colour key the bench's evaluation and tristream's palette both use. */
static inline uint32_t
ref_pack_rgb(const double rgb[3])
{
    uint32_t key = 0;
    int c;

    for (c = 0; c < 3; c++) {
        double v = nearbyint(rgb[c]);

        key = key << 8 | (v > 0.0 ? (v < 255.0 ? (uint32_t)v : 255u) : 0u);
    }
    return key;
}

#endif /* HOST_TOOLS_REF_REF_H */
