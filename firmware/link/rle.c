/*
 * firmware/link/rle.c - the READBACK_RLE pixel code (see rle.h for the ops).
 */
#include "firmware/link/rle.h"

#include <errno.h>
#include <string.h>

#define OP_INDEX 0x00u
#define OP_DIFF  0x40u
#define OP_LUMA  0x80u
#define OP_RUN   0xC0u
#define OP_RGB   0xFEu
#define OP_XRGB  0xFFu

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
    return (uint32_t)p[0] | (uint32_t)p[1] << 8 | (uint32_t)p[2] << 16 | (uint32_t)p[3] << 24;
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

/* The prediction of the next pixel from the rectangle's pixels already coded, read from fb
 * (the source when encoding, the copy being decoded into when decoding: the same values). */
static uint32_t
predict(const struct rle_state *s, const uint8_t *fb)
{
    const uint8_t *p = fb + offset(s);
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
    if (dr >= -2 && dr <= 1 && dg >= -2 && dg <= 1 && db >= -2 && db <= 1) {
        out[0] = (uint8_t)(OP_DIFF | (dr + 2) << 4 | (dg + 2) << 2 | (db + 2));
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
        pred = predict(e, fb);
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
        n += put_op(e, px, pred, out + n);
    }
    return n;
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
        px = predict(d, fb);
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
        } else if ((b & 0xC0u) == OP_INDEX) {
            px = d->table[b & 0x3Fu];
            stored = 0;
        } else if ((b & 0xC0u) == OP_DIFF) {
            px = (px & 0xFF000000u) |
                 (((px >> 16) + ((b >> 4) & 3u) - 2u) & 0xFFu) << 16 |
                 (((px >> 8) + ((b >> 2) & 3u) - 2u) & 0xFFu) << 8 |
                 ((px + (b & 3u) - 2u) & 0xFFu);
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
            uint8_t *p = fb + offset(d);

            if (k > 0) {
                px = predict(d, fb); /* a RUN: each pixel is its own prediction */
            }
            p[0] = (uint8_t)px;
            p[1] = (uint8_t)(px >> 8);
            p[2] = (uint8_t)(px >> 16);
            p[3] = (uint8_t)(px >> 24);
            advance(d);
        }
    }
    return 0;
}
