/*
 * firmware/shade/shade.h - public API of the shading kernels (docs/METHODS.md methods 1-11 and the
 * classic baselines), used by the firmware app and by the host's `render --model` path.
 *
 * Owns: method/BRDF names, light and material state (prepared on the device from integer
 * parameters), and shade_triangle(), which lights one screen-space triangle with the chosen
 * method and emits rasterizer commands through firmware/setup (TRI commands with R, G, B, Z
 * planes for the Gouraud family; PIXELS spans for the per-pixel methods). Integer only.
 *
 * Lighting model (docs/DESIGN.md 7), per channel c, one directional light, viewer at infinity:
 *     out_c = clamp(C_c * (ka + kd * max(0, N.L)) + 255 * ks * max(0, N.H)^n, 0, 255)
 *     V = (0, 0, -1), H = normalize(L + V); axes: x right, y down, z away from the viewer.
 * The specular power is evaluated from lambda = |N - H|^2 / 2 (= 1 - N.H for unit N), which has
 * no cancellation at large n (docs/METHODS.md 0, H12).
 */
#ifndef FIRMWARE_SHADE_SHADE_H
#define FIRMWARE_SHADE_SHADE_H

#include <stdint.h>

#include "firmware/fixed/q.h"

/* Method ids. The numbering equals the wire's (firmware/link/msg.h enum msg_shade); names are
 * those of docs/DESIGN.md 10 and never change meaning. */
enum shade_method {
    SHADE_VERTEX = 0,        /* "vertex": raw vertex colours interpolated, no lighting   */
    SHADE_FLAT = 1,          /* "flat": one colour per triangle (centroid normal)        */
    SHADE_GOURAUD = 2,       /* "gouraud": vertex-lit, the rasterizer interpolates (TRI) */
    SHADE_GOURAUD_SW = 3,    /* "gouraud-sw": same planes, CPU spans (PIXELS)            */
    SHADE_HIGHLIGHT = 4,     /* "highlight": split at edge maxima t1..t3 (docs/METHODS.md 4)     */
    SHADE_PHONG = 5,         /* "phong": per-pixel normalized baseline                   */
    SHADE_BISHOP_WEIMER = 6, /* "bishop-weimer": 2nd-order Taylor (corrected e5)         */
    SHADE_SEGMENTS = 7,      /* "segments": 2^m Gouraud/Phong segments (docs/METHODS.md 8)       */
    SHADE_BISECTION = 8,     /* "bisection": adaptive normalization (docs/METHODS.md 9)          */
    SHADE_SLERP = 9,         /* "slerp": Chebyshev recurrence in Q2.30 (docs/METHODS.md 10)      */
    SHADE_ADAPTIVE = 10,     /* "adaptive": per-triangle choice (docs/METHODS.md 11), default    */
    SHADE_METHOD_COUNT
};

/* Specular functions, chosen apart from the method (numbering = enum msg_brdf). */
enum shade_brdf {
    SHADE_BRDF_EXACT = 0,       /* "exact": x^n by squaring (integer n) or exp2/log2      */
    SHADE_BRDF_TABLE = 1,       /* "table": per-material table in u = n*lambda, interpolated */
    SHADE_BRDF_COSK = 2,        /* "cosk": cos^k(alpha(n) gamma), k in {1, 3} (docs/METHODS.md 5) */
    SHADE_BRDF_SCHLICK = 3,     /* "schlick": x / (n - n x + x)                           */
    SHADE_BRDF_SCHLICK_MOD = 4, /* "schlick-mod": [x/(n_p lambda + x)]^(2^p) (docs/METHODS.md 6) */
    SHADE_BRDF_POLY2 = 5,       /* "poly2": (1 - sigma)^2, sigma = lambda n / 2.81        */
    SHADE_BRDF_POLY3 = 6,       /* "poly3": universal cubic in sigma (docs/METHODS.md 7)          */
    SHADE_BRDF_LYON = 7,        /* "lyon": max(0, 1 - beta lambda)^(2^q)                  */
    SHADE_BRDF_COUNT
};

/* Name <-> id. *_name returns NULL for an out-of-range id; *_from_name returns the id or
 * -EINVAL for an unknown name (exact, case-sensitive match). */
const char *shade_method_name(int method);
int shade_method_from_name(const char *name);
const char *shade_brdf_name(int brdf);
int shade_brdf_from_name(const char *name);

/* Material parameters as the host sends them. ka, kd, ks in [0, 2] and n in [1, 1000], all
 * Q16.16 (so n = 1.5 works); colour 0-255 per channel. */
struct shade_material_params {
    uint8_t rgb[3];
    q16_16_t ka, kd, ks, n;
};

#define SHADE_POW_LUT_BITS 9
#define SHADE_POW_LUT_SIZE (1 << SHADE_POW_LUT_BITS)

/* A prepared material: constants and tables each BRDF needs (filled by shade_material_prepare;
 * treat as read-only). About 2.1 KB. */
struct shade_material {
    struct shade_material_params p;
    q8_16_t amb[3];  /* C_c * ka, Q8.16                                        */
    uq9_23_t dif[3]; /* C_c * kd, UQ9.23 (used as mulhu(dif, UQ1.31 N.L) >> 6) */
    uq9_23_t spec;   /* 255 * ks, UQ9.23                                       */
    /* table: pow_lut[i] = (1 - lambda_i)^n, lambda_i = i * lambda_max / SIZE, Q2.30, with
     * lambda_max = min(1, 16 / n); position (Q.16) = mulhu(lambda << 2, pow_mult), i.e.
     * pow_mult = SIZE * 2^16 / lambda_max (<= 2^31 for n <= 1000) */
    uint32_t pow_mult;
    int32_t pow_lut[SHADE_POW_LUT_SIZE + 1];
    /* cosk: alpha(n) (UQ8.24, radians per radian), k in {1, 3} */
    uint32_t cosk_alpha;
    uint8_t cosk_k;
    /* schlick-mod: p = max(0, floor(log2 n) - 2), n_p = n / 2^p (Q16.16) */
    uint8_t smod_p;
    q16_16_t smod_np;
    /* poly2 / poly3: K_n = n / kappa (Q16.16) */
    q16_16_t poly2_k, poly3_k;
    /* lyon: q = floor(log2 n) (0 at n < 2), beta = n / 2^q (Q16.16) */
    uint8_t lyon_q;
    q16_16_t lyon_beta;
    /* Below this lambda the highlight is visible (spec >= 1/4 level), Q2.30; used by plans. */
    q2_30_t cap_lambda;
};

/* Validate p and fill m. Returns 0 or -EINVAL (m is then unusable). Integer only. */
int shade_material_prepare(struct shade_material *m, const struct shade_material_params *p);

/* The light: unit L and H (Q2.30), derived from a direction toward the light. */
struct shade_light {
    q2_30_t l[3];
    q2_30_t h[3];
};

/* dir: any non-zero vector toward the light (e.g. Q1.14 on the wire); normalized here.
 * Returns 0, or -EINVAL for a zero vector or L = -V (light straight behind, H undefined). */
int shade_light_set(struct shade_light *lt, const int32_t dir[3]);

/* One screen-space vertex as it arrives from the link. */
struct shade_vertex {
    q12_4_t x, y;   /* Q12.4 pixels, y down, pixel (i, j) centred at (i + 0.5, j + 0.5)    */
    uint32_t z;     /* depth Q0.32 (the rasterizer keeps its top 24 bits), smaller nearer */
    q1_14_t n[3];   /* normal Q1.14, ~unit (the host normalizes; zero means "toward V")  */
    uint8_t rgb[3]; /* vertex colour, used only by SHADE_VERTEX                           */
};

/* Per-triangle statistics of the last shade_triangle call (for the bench). */
struct shade_tri_stats {
    uint8_t method;       /* the method actually used (adaptive: what the plan chose)     */
    uint8_t pieces;       /* sub-triangles emitted (highlight splits), 0 if culled        */
    uint8_t culled;       /* 1: zero area or no pixel centre covered                      */
    uint32_t exact_evals; /* full lighting-model evaluations (vertices, split points, ...) */
    uint32_t cpu_pixels;  /* pixels shaded on the CPU (PIXELS spans)                      */
    uint32_t spans;       /* PIXELS spans emitted                                          */
};

/* Totals since shade_ctx_init or shade_stats_reset. */
struct shade_stats {
    uint32_t triangles;
    uint32_t culled;
    uint32_t by_method[SHADE_METHOD_COUNT]; /* triangles per method actually used */
    uint32_t exact_evals;
    uint32_t cpu_pixels;
};

struct shade_ctx {
    enum shade_method method; /* requested method; SHADE_ADAPTIVE by default      */
    enum shade_brdf brdf;     /* specular function; SHADE_BRDF_TABLE by default    */
    struct shade_light light;
    q8_16_t delta; /* tolerance of adaptive choices, levels (0.5)       */
    struct shade_tri_stats last;
    struct shade_stats total;
};

/* Defaults: adaptive, table BRDF, light toward the viewer (0, 0, -1), delta 0.5 level. */
void shade_ctx_init(struct shade_ctx *ctx);
void shade_stats_reset(struct shade_ctx *ctx);

struct rast_dev;
struct setup_cfg;

/*
 * Shade one screen-space triangle with ctx->method / ctx->brdf and queue its rasterizer
 * commands on dev through firmware/setup (TRI for vertex/flat/gouraud/highlight, PIXELS spans
 * for the CPU methods; the caller rings the doorbell). cfg: scissor, culling, traversal mode and
 * z flags as setup_triangle() takes them (PIXELS spans are not z-tested by the rasterizer).
 * Zero-area and back-facing (per cfg) triangles are culled before any division.
 * Returns 0 (drawn or culled: see ctx->last), -EINVAL for a bad method/brdf id, -ERANGE for a
 * vertex outside Q12.4, or a negative errno from the driver (-EAGAIN ring full, -EIO device
 * stopped); the triangle may then be partly queued.
 */
int shade_triangle(struct shade_ctx *ctx, const struct shade_material *mat,
                   const struct shade_vertex v[3], struct rast_dev *dev,
                   const struct setup_cfg *cfg);

#endif /* FIRMWARE_SHADE_SHADE_H */
