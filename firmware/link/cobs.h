/*
 * firmware/link/cobs.h - COBS framing (Cheshire & Baker) with 0x00 as the frame delimiter.
 *
 * Owns the byte-stuffing only: the encoder turns a decoded frame into a zero-free block (the
 * caller appends the 0x00 delimiter); the incremental decoder turns wire bytes back into a
 * frame in a caller-provided, bounded buffer and enforces every decoder rule of the protocol
 * (firmware/link/PROTOCOL.md section "Framing"):
 *   - a zero code byte cannot occur inside a frame (a 0x00 is always the delimiter);
 *   - a code that points past the end of the frame is rejected at the delimiter;
 *   - a 0x00 inside a run is, by construction, the delimiter, so the frame it cuts short is
 *     rejected as "points past end" (the {02 00 00} case);
 *   - the bound is checked before every store; on overflow the decoder discards until the
 *     next delimiter and reports COBS_OVERSIZE once for that frame;
 *   - a final 0xFF block (254 non-zero bytes at the end of the frame) is accepted; the
 *     non-canonical trailing 01 code after such a block is ALSO accepted (it decodes to the
 *     same bytes; some encoders emit it). Pinned by tests/link.
 * Sans-IO, integer only, no allocation.
 */
#ifndef FIRMWARE_LINK_COBS_H
#define FIRMWARE_LINK_COBS_H

#include <stddef.h>
#include <stdint.h>

/* Largest encoded size of n decoded bytes, without the delimiter: n + ceil(n/254), at least 1. */
#define COBS_MAX_ENCODED(n) ((n) + ((n) + 253u) / 254u + ((n) == 0u ? 1u : 0u))

/* Encode src[0..n) into dst (capacity cap). Returns the encoded length (no 0x00 in it, no
 * delimiter appended) or -ENOSPC if cap < COBS_MAX_ENCODED(n). */
int cobs_encode(const uint8_t *src, size_t n, uint8_t *dst, size_t cap);

/* One-shot decode of a complete encoded block (no delimiter): returns the decoded length or
 * -EBADMSG (malformed) or -ENOSPC (would exceed cap). Used by tests and tools. */
int cobs_decode(const uint8_t *src, size_t n, uint8_t *dst, size_t cap);

/* Result of feeding one byte to the incremental decoder. */
enum cobs_rx {
    COBS_MORE = 0,  /* byte consumed, frame still open (or discarding)           */
    COBS_FRAME,     /* delimiter closed a well-formed frame; length in dec->len  */
    COBS_EMPTY,     /* delimiter with no bytes before it (sync / idle filler)    */
    COBS_BAD,       /* delimiter closed a malformed frame (code past the end)    */
    COBS_OVERSIZE,  /* the frame grew past the buffer: now discarding until 0x00 */
};

struct cobs_dec {
    uint8_t *buf;     /* decoded bytes land here                          */
    uint16_t cap;     /* capacity of buf                                  */
    uint16_t len;     /* decoded length so far                            */
    uint8_t code;     /* current block's code byte (0: expecting a code)   */
    uint8_t left;     /* data bytes left in the current block             */
    uint8_t discard;  /* 1: dropping bytes until the next delimiter        */
    uint8_t started;  /* 1: at least one byte of this frame was seen       */
    uint8_t pend;     /* 1: a block ended; its implied 0x00 is owed if more follows */
};

void cobs_dec_init(struct cobs_dec *dec, uint8_t *buf, uint16_t cap);

/* Point the decoder at a new landing buffer (used for the slot swap) and reset it. */
void cobs_dec_reset(struct cobs_dec *dec, uint8_t *buf, uint16_t cap);

/* Feed one wire byte. Bounded work per byte; never writes past buf[cap-1]. */
enum cobs_rx cobs_dec_byte(struct cobs_dec *dec, uint8_t byte);

#endif /* FIRMWARE_LINK_COBS_H */
