/*
 * firmware/link/rle.c - the READBACK_RLE pixel code (see rle.h for the ops).
 */
#include "firmware/link/rle.h"

#include <errno.h>
#include <string.h>

#define OP_INDEX 0x00u /* .. 0x33 */
#define OP_PAIR  0x34u /* .. 0x64: 0x34 + 7 * first + second, each a STEP */
#define OP_DIFF  0x65u /* .. 0x7F: 0x65 + 9 * (dr + 1) + 3 * (dg + 1) + (db + 1) */
#define OP_LUMA  0x80u
#define OP_RUN   0xC0u
#define OP_RGB   0xFEu
#define OP_XRGB  0xFFu

/* The seven residuals a PAIR codes per pixel: none, or one channel off by +-1. */
static const uint32_t step[RLE_STEPS] = {0, 0x010000u, 0xFF0000u, 0x0100u, 0xFF00u, 0x01u, 0xFFu};

/* pred with PAIR step k applied (each channel mod 256). */
static uint32_t
apply_step(uint32_t pred, unsigned k)
{
    return (pred & 0xFF000000u) | ((pred + (step[k] & 0xFF0000u)) & 0xFF0000u) |
           ((pred + (step[k] & 0xFF00u)) & 0xFF00u) | ((pred + (step[k] & 0xFFu)) & 0xFFu);
}

/* px predicted as pred, as a PAIR step (0..6), or -1 when px is not one of them. */
static int
step_of(uint32_t px, uint32_t pred)
{
    int dr = (int8_t)(uint8_t)((px >> 16) - (pred >> 16));
    int dg = (int8_t)(uint8_t)((px >> 8) - (pred >> 8));
    int db = (int8_t)(uint8_t)(px - pred);

    if ((px >> 24) != (pred >> 24)) {
        return -1;
    }
    if (dg == 0 && db == 0) {
        return dr == 0 ? 0 : dr == 1 ? 1 : dr == -1 ? 2 : -1;
    }
    if (dr == 0 && db == 0) {
        return dg == 1 ? 3 : dg == -1 ? 4 : -1;
    }
    if (dr == 0 && dg == 0) {
        return db == 1 ? 5 : db == -1 ? 6 : -1;
    }
    return -1;
}

static void
state_init(struct rle_state *s, const struct rle_rect *r)
{
    memset(s, 0, sizeof(*s));
    s->r = *r;
    if (r->w == 0) {
        s->y = r->h; /* an empty rectangle is complete */
    }
}

/* Moves to the next pixel of the rectangle. */
static inline void
advance(struct rle_state *s)
{
    if (++s->x == s->r.w) {
        s->x = 0;
        s->y++;
    }
}

static inline uint32_t
offset(const struct rle_state *s)
{
    return ((s->r.y0 + s->y) * s->r.stride + s->r.x0 + s->x) * 4u;
}

static inline uint32_t
get_px(const uint8_t *p)
{
#if defined(__BYTE_ORDER__) && __BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__
    uint32_t v;

    memcpy(&v, __builtin_assume_aligned(p, 4), 4); /* one load: pixels are 4-byte aligned */
    return v;
#else
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
#endif
}

/* The plane through the left (a), upper (b) and upper-left (c) values, clamped: exact on a
 * linear ramp (Gouraud's colours, and nearly the other methods'); LOCO-I's median edge
 * detector cost 4 % more code on the demo frame, losing on smooth gradients. */
static inline uint32_t
plane(uint32_t a, uint32_t b, uint32_t c)
{
    int32_t p = (int32_t)a + (int32_t)b - (int32_t)c;

    return p < 0 ? 0u : p > 255 ? 255u : (uint32_t)p;
}

/* The prediction of the next pixel, at p, from the rectangle's pixels already coded around it
 * (in the source when encoding, in the copy being decoded into when decoding: the same). */
static uint32_t
predict(const struct rle_state *s, const uint8_t *p)
{
    uint32_t a, b, c, up = s->r.stride * 4u;

    if (s->y == 0) {
        return s->x == 0 ? 0u : get_px(p - 4);
    }
    if (s->x == 0) {
        return get_px(p - up);
    }
    a = get_px(p - 4);
    b = get_px(p - up);
    c = get_px(p - up - 4);
    /* the plane is exact without clamping when two corners agree: flat areas, and edges
     * along a row or a column (the common case, and 4x cheaper on rv32) */
    if (a == c) {
        return (a & 0xFF000000u) | (b & 0x00FFFFFFu);
    }
    if (b == c) {
        return a;
    }
    return (a & 0xFF000000u) | plane(a >> 16 & 0xFFu, b >> 16 & 0xFFu, c >> 16 & 0xFFu) << 16 |
           plane(a >> 8 & 0xFFu, b >> 8 & 0xFFu, c >> 8 & 0xFFu) << 8 |
           plane(a & 0xFFu, b & 0xFFu, c & 0xFFu);
}

void
rle_enc_init(struct rle_state *e, const uint8_t *fb, const struct rle_rect *r)
{
    (void)fb;
    state_init(e, r);
}

int
rle_done(const struct rle_state *s)
{
    return s->y >= s->r.h && s->run == 0;
}

/* The op for px, predicted as prev (px != prev), at out; returns its length. */
static size_t
put_op(struct rle_state *e, uint32_t px, uint32_t prev, uint8_t *out)
{
    uint32_t h = RLE_HASH(px);
    int dr, dg, db;

    if (e->table[h] == px) {
        out[0] = (uint8_t)(OP_INDEX | h);
        return 1;
    }
    e->table[h] = px;
    if ((px >> 24) != (prev >> 24)) {
        out[0] = OP_XRGB;
        out[1] = (uint8_t)px;
        out[2] = (uint8_t)(px >> 8);
        out[3] = (uint8_t)(px >> 16);
        out[4] = (uint8_t)(px >> 24);
        return 5;
    }
    dr = (int8_t)(uint8_t)((px >> 16) - (prev >> 16));
    dg = (int8_t)(uint8_t)((px >> 8) - (prev >> 8));
    db = (int8_t)(uint8_t)(px - prev);
    if (dr >= -1 && dr <= 1 && dg >= -1 && dg <= 1 && db >= -1 && db <= 1) {
        out[0] = (uint8_t)(OP_DIFF + 9 * (dr + 1) + 3 * (dg + 1) + (db + 1));
        return 1;
    }
    if (dg >= -32 && dg <= 31 && dr - dg >= -8 && dr - dg <= 7 && db - dg >= -8 && db - dg <= 7) {
        out[0] = (uint8_t)(OP_LUMA | (dg + 32));
        out[1] = (uint8_t)((dr - dg + 8) << 4 | (db - dg + 8));
        return 2;
    }
    out[0] = OP_RGB;
    out[1] = (uint8_t)(px >> 16);
    out[2] = (uint8_t)(px >> 8);
    out[3] = (uint8_t)px;
    return 4;
}

/* px (predicted as pred, already passed) and the next pixel as one PAIR at out, when both are
 * steps (the first not 0: that pixel would be in a run); returns 1 if it did. */
static int
pair(struct rle_state *e, const uint8_t *fb, uint32_t px, uint32_t pred, uint8_t *out)
{
    int s1 = step_of(px, pred), s2;
    uint32_t next;

    if (s1 <= 0 || e->y >= e->r.h) {
        return 0;
    }
    next = get_px(fb + offset(e));
    s2 = step_of(next, predict(e, fb + offset(e)));
    if (s2 < 0) {
        return 0;
    }
    advance(e);
    e->table[RLE_HASH(px)] = px;
    e->table[RLE_HASH(next)] = next;
    out[0] = (uint8_t)(OP_PAIR + 7 * s1 + s2);
    return 1;
}

size_t
rle_enc_fill(struct rle_state *e, const uint8_t *fb, uint8_t *out, size_t cap)
{
    size_t n = 0;

    while (n + RLE_FILL_MIN <= cap) {
        uint32_t px, pred;
        const uint8_t *p;

        if (e->y >= e->r.h) {
            if (e->run == 0) {
                break;
            }
            out[n++] = (uint8_t)(OP_RUN | (e->run - 1u));
            e->run = 0;
            break;
        }
        p = fb + offset(e);
        px = get_px(p);
        pred = predict(e, p);
        advance(e);
        if (px == pred) {
            if (++e->run == RLE_RUN_MAX) {
                out[n++] = (uint8_t)(OP_RUN | (RLE_RUN_MAX - 1u));
                e->run = 0;
            }
            continue;
        }
        if (e->run != 0) {
            out[n++] = (uint8_t)(OP_RUN | (e->run - 1u));
            e->run = 0;
        }
        if (pair(e, fb, px, pred, out + n)) {
            n++;
            continue;
        }
        n += put_op(e, px, pred, out + n);
    }
    return n;
}

/* Writes the next pixel of the rectangle and moves past it. */
static void
put(struct rle_state *d, uint8_t *fb, uint32_t px)
{
    uint8_t *p = fb + offset(d);

    p[0] = (uint8_t)px;
    p[1] = (uint8_t)(px >> 8);
    p[2] = (uint8_t)(px >> 16);
    p[3] = (uint8_t)(px >> 24);
    advance(d);
}

void
rle_dec_init(struct rle_state *d, const struct rle_rect *r)
{
    state_init(d, r);
}

int
rle_dec_feed(struct rle_state *d, uint8_t *fb, const uint8_t *in, size_t n)
{
    size_t i = 0;

    while (i < n) {
        uint64_t left = (uint64_t)(d->r.h - d->y) * d->r.w - d->x;
        uint32_t px, count = 1;
        int stored = 1; /* every op but INDEX and RUN enters the table (as the encoder does) */
        uint8_t b;
        int dg;

        if (d->y >= d->r.h) {
            return -EBADMSG; /* bytes after the last pixel */
        }
        b = in[i++];
        px = predict(d, fb + offset(d));
        if (b == OP_RGB) {
            if (n - i < 3) {
                return -EBADMSG;
            }
            px = (px & 0xFF000000u) | (uint32_t)in[i] << 16 | (uint32_t)in[i + 1] << 8 | in[i + 2];
            i += 3;
        } else if (b == OP_XRGB) {
            if (n - i < 4) {
                return -EBADMSG;
            }
            px = (uint32_t)in[i] | (uint32_t)in[i + 1] << 8 | (uint32_t)in[i + 2] << 16 |
                 (uint32_t)in[i + 3] << 24;
            i += 4;
        } else if (b < OP_PAIR) {
            px = d->table[b];
            stored = 0;
        } else if (b < OP_DIFF) {
            if (left < 2) {
                return -EBADMSG; /* a pair past the rectangle */
            }
            px = apply_step(px, (b - OP_PAIR) / 7u);
            d->table[RLE_HASH(px)] = px;
            put(d, fb, px);
            px = apply_step(predict(d, fb + offset(d)), (b - OP_PAIR) % 7u);
        } else if (b < OP_LUMA) {
            uint32_t c = b - OP_DIFF;

            px = (px & 0xFF000000u) | (((px >> 16) + c / 9u - 1u) & 0xFFu) << 16 |
                 (((px >> 8) + c / 3u % 3u - 1u) & 0xFFu) << 8 | ((px + c % 3u - 1u) & 0xFFu);
        } else if ((b & 0xC0u) == OP_LUMA) {
            if (n - i < 1) {
                return -EBADMSG;
            }
            dg = (int)(b & 0x3Fu) - 32;
            px = (px & 0xFF000000u) |
                 (((px >> 16) + (uint32_t)(dg + (in[i] >> 4) - 8)) & 0xFFu) << 16 |
                 (((px >> 8) + (uint32_t)dg) & 0xFFu) << 8 |
                 ((px + (uint32_t)(dg + (in[i] & 0xF) - 8)) & 0xFFu);
            i++;
        } else {
            count = (b & 0x3Fu) + 1u;
            stored = 0;
        }
        if (count > left) {
            return -EBADMSG; /* a run past the rectangle */
        }
        if (stored) {
            d->table[RLE_HASH(px)] = px;
        }
        for (uint32_t k = 0; k < count; k++) {
            /* a RUN: each pixel its own prediction */
            put(d, fb, k > 0 ? predict(d, fb + offset(d)) : px);
        }
    }
    return 0;
}
