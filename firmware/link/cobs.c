/*
 * firmware/link/cobs.c - COBS encoder and the bounded incremental decoder (rules in cobs.h).
 *
 * A block is a code byte c (1..255) followed by c-1 data bytes; a block with c < 255 implies
 * one 0x00 after its data unless it is the last block of the frame. The decoder therefore
 * owes that 0x00 ("pend") and writes it only when another code byte arrives; at the
 * delimiter an owed zero is simply dropped. This is also why a non-canonical trailing 01
 * block decodes to the same bytes as the canonical encoding.
 */
#include "firmware/link/cobs.h"

#include <errno.h>

int
cobs_encode(const uint8_t *src, size_t n, uint8_t *dst, size_t cap)
{
    size_t code_at = 0, out = 1;
    uint8_t code = 1;

    if (cap < COBS_MAX_ENCODED(n)) {
        return -ENOSPC;
    }
    for (size_t i = 0; i < n; i++) {
        if (src[i] == 0) {
            dst[code_at] = code;
            code_at = out++;
            code = 1;
            continue;
        }
        dst[out++] = src[i];
        code++;
        /* A full block (254 data bytes) closes without an implied zero; start a new block
         * only if more data follows, so 254 bytes encode as FF + 254 bytes exactly. */
        if (code == 0xFF && i + 1 < n) {
            dst[code_at] = code;
            code_at = out++;
            code = 1;
        }
    }
    dst[code_at] = code;
    return (int)out;
}

int
cobs_decode(const uint8_t *src, size_t n, uint8_t *dst, size_t cap)
{
    struct cobs_dec dec;
    enum cobs_rx r = COBS_MORE;

    if (n == 0) {
        return -EBADMSG;
    }
    cobs_dec_init(&dec, dst, (uint16_t)(cap > 0xFFFFu ? 0xFFFFu : cap));
    for (size_t i = 0; i < n; i++) {
        if (src[i] == 0) {
            return -EBADMSG; /* a zero code or a zero inside a run */
        }
        r = cobs_dec_byte(&dec, src[i]);
        if (r == COBS_OVERSIZE) {
            return -ENOSPC;
        }
    }
    r = cobs_dec_byte(&dec, 0);
    if (r == COBS_FRAME) {
        return dec.len;
    }
    return -EBADMSG;
}

void
cobs_dec_reset(struct cobs_dec *dec, uint8_t *buf, uint16_t cap)
{
    dec->buf = buf;
    dec->cap = cap;
    dec->len = 0;
    dec->code = 0;
    dec->left = 0;
    dec->discard = 0;
    dec->started = 0;
    dec->pend = 0;
}

void
cobs_dec_init(struct cobs_dec *dec, uint8_t *buf, uint16_t cap)
{
    cobs_dec_reset(dec, buf, cap);
}

/* Store one decoded byte; returns 0, or -1 when the buffer is full (bound checked first). */
static int
put(struct cobs_dec *dec, uint8_t b)
{
    if (dec->len >= dec->cap) {
        dec->discard = 1;
        return -1;
    }
    dec->buf[dec->len++] = b;
    return 0;
}

enum cobs_rx
cobs_dec_byte(struct cobs_dec *dec, uint8_t byte)
{
    if (byte == 0) {
        enum cobs_rx r;

        if (dec->discard) {
            r = COBS_MORE; /* the oversize frame was already reported */
        } else if (!dec->started) {
            r = COBS_EMPTY;
        } else if (dec->left != 0) {
            r = COBS_BAD; /* the code pointed past the end (or a zero cut a run short) */
        } else {
            r = COBS_FRAME;
        }
        uint16_t len = dec->len;
        cobs_dec_reset(dec, dec->buf, dec->cap);
        dec->len = (r == COBS_FRAME) ? len : 0;
        return r;
    }
    if (dec->discard) {
        return COBS_MORE;
    }
    if (!dec->started) {
        dec->started = 1;
        dec->len = 0; /* a previous frame's length is forgotten once new bytes arrive */
    }
    if (dec->left == 0) {
        /* a code byte */
        if (dec->pend && put(dec, 0) < 0) {
            return COBS_OVERSIZE;
        }
        dec->code = byte;
        dec->left = (uint8_t)(byte - 1u);
        dec->pend = (byte != 0xFF && dec->left == 0) ? 1 : 0;
        return COBS_MORE;
    }
    if (put(dec, byte) < 0) {
        return COBS_OVERSIZE;
    }
    dec->left--;
    dec->pend = (dec->left == 0 && dec->code != 0xFF) ? 1 : 0;
    return COBS_MORE;
}
