/*
 * firmware/link/wire.c - the 12-byte header, frame building, the header/length/CRC checks and
 * the names of the frame types and counters (from wire.h's lists).
 *
 * The frame check is CRC-32C. A test-only build (-DLINK_WEAK_CHECK=8 or 16) replaces it by an
 * 8-bit sum or CRC-16/CCITT in the low bytes of the trailer: tests/link's positive control
 * uses it to prove that the channel simulator's oracle does catch undetected corruption.
 * Products never set LINK_WEAK_CHECK.
 */
#include "firmware/link/wire.h"

#include <errno.h>
#include <string.h>

#include "firmware/link/cobs.h"
#include "firmware/link/crc32c.h"

#ifndef LINK_WEAK_CHECK
#define LINK_WEAK_CHECK 0
#endif

const char *
wire_type_name(uint8_t t)
{
    switch (t) {
#define LINK_TYPE_CASE_(name, value, doc) \
    case value:                           \
        return #name;
        LINK_TYPE_LIST(LINK_TYPE_CASE_)
#undef LINK_TYPE_CASE_
    default:
        return NULL;
    }
}

const char *
wire_ctr_name(uint8_t id)
{
    static const char *const names[LINK_C_COUNT] = {
#define LINK_CTR_NAME_(name, lower, doc) #lower,
        LINK_CTR_LIST(LINK_CTR_NAME_)
#undef LINK_CTR_NAME_
    };

    return id < LINK_C_COUNT ? names[id] : NULL;
}

static uint32_t
check_value(const uint8_t *p, size_t n)
{
#if LINK_WEAK_CHECK == 8
    uint8_t sum = 0;

    for (size_t i = 0; i < n; i++) {
        sum = (uint8_t)(sum + p[i]);
    }
    return sum;
#elif LINK_WEAK_CHECK == 16
    uint16_t crc = 0xFFFF; /* CRC-16/CCITT-FALSE, polynomial 0x1021 */

    for (size_t i = 0; i < n; i++) {
        crc ^= (uint16_t)(p[i] << 8);
        for (int k = 0; k < 8; k++) {
            crc = (crc & 0x8000u) ? (uint16_t)((crc << 1) ^ 0x1021u) : (uint16_t)(crc << 1);
        }
    }
    return crc;
#else
    return crc32c(p, n);
#endif
}

void
wire_hdr_put(uint8_t *out, const struct link_hdr *hdr)
{
    out[0] = hdr->magic_ver;
    out[1] = hdr->type;
    out[2] = hdr->flags;
    out[3] = hdr->session;
    wire_put16(out + 4, hdr->seq);
    wire_put16(out + 6, hdr->ack);
    out[8] = hdr->credit;
    out[9] = hdr->rsvd;
    wire_put16(out + 10, hdr->len);
}

void
wire_hdr_get(const uint8_t *in, struct link_hdr *hdr)
{
    hdr->magic_ver = in[0];
    hdr->type = in[1];
    hdr->flags = in[2];
    hdr->session = in[3];
    hdr->seq = wire_get16(in + 4);
    hdr->ack = wire_get16(in + 6);
    hdr->credit = in[8];
    hdr->rsvd = in[9];
    hdr->len = wire_get16(in + 10);
}

int
wire_frame_build(uint8_t *out, size_t cap, struct link_hdr *hdr, const uint8_t *payload,
                 size_t len)
{
    if (len > LINK_MAX_PAYLOAD || cap < LINK_OVERHEAD + len) {
        return -EMSGSIZE;
    }
    hdr->len = (uint16_t)len;
    wire_hdr_put(out, hdr);
    if (len > 0) {
        memmove(out + LINK_HDR_SIZE, payload, len);
    }
    wire_put32(out + LINK_HDR_SIZE + len, check_value(out, LINK_HDR_SIZE + len));
    return (int)(LINK_OVERHEAD + len);
}

int
wire_frame_encode(uint8_t *out, size_t cap, struct link_hdr *hdr, const uint8_t *payload,
                  size_t len)
{
    uint8_t frame[LINK_MAX_FRAME];
    int n, m;

    n = wire_frame_build(frame, sizeof(frame), hdr, payload, len);
    if (n < 0) {
        return n;
    }
    if (cap < 1) {
        return -ENOSPC;
    }
    m = cobs_encode(frame, (size_t)n, out, cap - 1);
    if (m < 0) {
        return m;
    }
    out[m] = 0x00;
    return m + 1;
}

int
wire_frame_check(const uint8_t *frame, size_t n, struct link_hdr *hdr)
{
    if (n < LINK_OVERHEAD) {
        return LINK_C_RUNT;
    }
    wire_hdr_get(frame, hdr);
    if (n > LINK_MAX_FRAME || hdr->len != n - LINK_OVERHEAD) {
        return LINK_C_LEN_ERR;
    }
    if (wire_get32(frame + n - LINK_CRC_SIZE) != check_value(frame, n - LINK_CRC_SIZE)) {
        return LINK_C_CRC_ERR;
    }
    if (hdr->magic_ver != LINK_MAGIC_VER) {
        return LINK_C_BAD_MAGIC;
    }
    if ((hdr->flags & LINK_F_INCOMPAT & ~LINK_F_KNOWN_INCOMPAT) != 0 || hdr->rsvd != 0) {
        return LINK_C_BAD_FLAGS;
    }
    return 0;
}
