/*
 * tests/shade/vectors.c - deterministic, integer-only kernel inputs shared by the host and the
 * rv32 build (see vectors.h): the same spans through every span kernel and BRDF, and the same
 * lit triangles through shade_triangle(), each reduced to a CRC-32C of the output bytes.
 */
#include "tests/shade/vectors.h"

#include "firmware/fixed/fxmath.h"
#include "firmware/link/crc32c.h"
#include "firmware/shade/span.h"

static uint32_t rng;

static uint32_t
rnd(void)
{
    rng ^= rng << 13;
    rng ^= rng >> 17;
    rng ^= rng << 5;
    return rng;
}

/* A random int in [-r, r]. */
static int32_t
rnd_pm(int32_t r)
{
    return (int32_t)(rnd() % (uint32_t)(2 * r + 1)) - r;
}

const char *const vec_kernel_names[VEC_KERNELS] = {"gouraud", "phong", "duff", "slerp", "segments",
                                                   "bisection"};

static const q16_16_t vec_ns[4] = {Q16_C(1.0), Q16_C(1.5), Q16_C(40.0), Q16_C(1000.0)};

void
vec_scene(int idx, struct shade_material *m, struct shade_light *lt)
{
    struct shade_material_params p = {
        {(uint8_t)(100 + 40 * idx), 200, 250}, Q16_C(0.1), Q16_C(0.6), Q16_C(0.4), vec_ns[idx & 3]};
    int32_t l[3] = {-3000 + 1000 * idx, -5000, -16000};

    (void)shade_material_prepare(m, &p);
    (void)shade_light_set(lt, l);
}

void
vec_span(int i, int w, const struct shade_light *lt, struct shade_span_in *s)
{
    int32_t a[3];
    int32_t b[3];
    int32_t na[3];
    int32_t nb[3];
    int c;

    rng = 0x9e3779b9u ^ (uint32_t)(i * 7919 + w);
    /* a start normal near H (highlights present), an end normal up to ~0.6 rad away */
    for (c = 0; c < 3; c++) {
        a[c] = (lt->h[c] >> 8) + rnd_pm(1 << 19);
        b[c] = a[c] + rnd_pm(1 << 21);
    }
    (void)fx_normalize3(a, na);
    (void)fx_normalize3(b, nb);
    s->w = w;
    for (c = 0; c < 3; c++) {
        s->n0[c] = na[c];
        s->dn[c] = w > 1 ? (nb[c] - na[c]) / (w - 1) : 0;
    }
}

void
vec_run_kernel(int kernel, struct shade_env *env, const struct shade_span_in *s, uint8_t *rgb)
{
    switch (kernel) {
    case VEC_GOURAUD: {
        q8_16_t i0[3] = {10 << 16, 100 << 16, 250 << 16};
        q8_16_t di[3] = {s->n0[0] >> 12, s->n0[1] >> 12, -(s->n0[2] >> 13)};

        span_gouraud(i0, di, s->w, rgb);
        break;
    }
    case VEC_PHONG:
        span_phong(env, s, rgb);
        break;
    case VEC_DUFF:
        span_duff(env, s, rgb);
        break;
    case VEC_SLERP:
        span_slerp(env, s, rgb);
        break;
    case VEC_SEGMENTS:
        span_segments(env, s, rgb);
        break;
    default:
        span_bisection(env, s, rgb);
        break;
    }
}

uint32_t
vec_crc(int kernel, int brdf, uint8_t *buf)
{
    uint32_t crc = CRC32C_INIT;
    int sc;
    int i;

    for (sc = 0; sc < 4; sc++) {
        struct shade_material m;
        struct shade_light lt;

        vec_scene(sc, &m, &lt);
        for (i = 0; i < VEC_SPANS; i++) {
            struct shade_span_in s;
            struct shade_env env = {&m, (enum shade_brdf)brdf, &lt, 1 << 15, 0};
            int w = 1 + (i * 37) % 160;

            vec_span(i, w, &lt, &s);
            vec_run_kernel(kernel, &env, &s, buf);
            crc = crc32c_update(crc, buf, (size_t)(3 * w));
            crc = crc32c_update(crc, &env.exact_evals, sizeof(env.exact_evals));
        }
    }
    return crc ^ CRC32C_XOROUT;
}
