/*
 * firmware/link/wire.h - TRILINK v1 wire constants and the 12-byte frame header.
 *
 * One fact, one place: every number that appears on the wire is defined here (frame types,
 * flags, sizes, error codes, counter ids); payload layouts are in firmware/link/msg.h and the
 * prose is firmware/link/PROTOCOL.md. Fields are read and written through the little-endian
 * getters below; no struct is ever cast onto a buffer.
 *
 * Decoded frame:  header[12] payload[len] crc32c_le[4]    (16 + len bytes, <= LINK_MAX_FRAME)
 */
#ifndef FIRMWARE_LINK_WIRE_H
#define FIRMWARE_LINK_WIRE_H

#include <stddef.h>
#include <stdint.h>

#define LINK_PROTO_MAJOR 1u
#define LINK_PROTO_MINOR 1u /* v1.1: features by FEATURES bit, PROTOCOL.md section 4 */
#define LINK_MAGIC_BASE  0xB0u
#define LINK_MAGIC_VER   (LINK_MAGIC_BASE | LINK_PROTO_MAJOR) /* 0xB1 */

#define LINK_HDR_SIZE     12u
#define LINK_CRC_SIZE     4u
#define LINK_OVERHEAD     (LINK_HDR_SIZE + LINK_CRC_SIZE) /* 16 */
#define LINK_MAX_FRAME    254u                            /* decoded, one COBS block  */
#define LINK_MAX_PAYLOAD  (LINK_MAX_FRAME - LINK_OVERHEAD) /* 238 */
#define LINK_MAX_WIRE     256u /* LINK_MAX_FRAME + 1 code byte + 1 delimiter: one RX slot */

/* Frame types (header byte 1): X(NAME, value, direction and reliability). The one list of
 * the types: it makes enum link_type (LINK_T_<NAME>) and wire_type_name() (the NAME, which is
 * the name PROTOCOL.md section 4 uses and the host's -v -v trace prints). */
#define LINK_TYPE_LIST(X)                                               \
    X(ANNOUNCE, 0x01, "fw->host, unreliable, sessionless")              \
    X(HELLO, 0x02, "host->fw, unreliable, sessionless")                 \
    X(HELLO_ACK, 0x03, "fw->host, unreliable, sessionless")             \
    X(RESET, 0x04, "either, unreliable, own session")                   \
    X(PING, 0x05, "either, unreliable")                                 \
    X(PONG, 0x06, "either, unreliable")                                 \
    X(ACK, 0x07, "either, unreliable")                                  \
    X(ERROR, 0x08, "either, unreliable, rate-limited")                  \
    X(STATUS_REQ, 0x09, "host->fw, reliable")                           \
    X(STATUS, 0x0A, "fw->host, reliable")                               \
    X(CONFIG, 0x0B, "host->fw, reliable (v1.1, FEATURES BAUD)")         \
    X(CONFIG_ACK, 0x0C, "fw->host, reliable (v1.1, FEATURES BAUD)")     \
    X(BEGIN_FRAME, 0x20, "host->fw, reliable")                          \
    X(TRI_BATCH, 0x21, "host->fw, reliable")                            \
    X(SET_STATE, 0x22, "host->fw, reliable")                            \
    X(END_FRAME, 0x23, "host->fw, reliable")                            \
    X(FRAME_RESULT, 0x24, "fw->host, reliable")                         \
    X(READBACK_REQ, 0x25, "host->fw, reliable")                         \
    X(READBACK_DATA, 0x26, "fw->host, reliable")                        \
    X(READBACK_RLE_REQ, 0x27, "host->fw, reliable, v1.1")               \
    X(READBACK_REGION, 0x28, "fw->host, reliable, v1.1")                \
    X(READBACK_RLE_DATA, 0x29, "fw->host, reliable, v1.1")              \
    X(READBACK_RLE_END, 0x2A, "fw->host, reliable, v1.1")               \
    X(MESH_BEGIN, 0x30, "host->fw, reliable, v1.1 MESH")                \
    X(MESH_DATA, 0x31, "host->fw, reliable, v1.1 MESH")                 \
    X(MESH_QUERY, 0x32, "host->fw, reliable, v1.1 MESH")                \
    X(MESH_FREE, 0x33, "host->fw, reliable, v1.1 MESH")                 \
    X(DRAW, 0x34, "host->fw, reliable, v1.1 MESH")                      \
    X(MESH_STATUS, 0x38, "fw->host, reliable, v1.1 MESH")               \
    X(MESH_LIST, 0x39, "fw->host, reliable, v1.1 MESH")

enum link_type {
#define LINK_TYPE_ENUM_(name, value, doc) LINK_T_##name = value,
    LINK_TYPE_LIST(LINK_TYPE_ENUM_)
#undef LINK_TYPE_ENUM_
};

/* Reliable types carry a sequence number and go through the ARQ; the others have seq 0.
 * Every type from 0x09 up is reliable (including unknown ones, which are acked and then
 * answered with ERROR(UNSUPPORTED_TYPE)). */
#define LINK_TYPE_IS_RELIABLE(t) ((t) >= 0x09u)
/* Types carried with session 0 (before or outside a session). RESET carries the session it
 * tears down, so a stale RESET cannot kill a newer session. */
#define LINK_TYPE_IS_SESSIONLESS(t) ((t) >= 0x01u && (t) <= 0x03u)

/* Header flags (byte 2). Low nibble: incompatible (unknown bit -> drop + ERROR). High
 * nibble: compatible (unknown bits ignored). */
#define LINK_F_SACK        0x01u /* defined by TRILINK v1, not emitted nor accepted by v1.0 */
#define LINK_F_INCOMPAT    0x0Fu
#define LINK_F_KNOWN_INCOMPAT 0x00u
#define LINK_F_ACK_NOW     0x10u /* ack this immediately                          */
#define LINK_F_RETX        0x20u /* a retransmission (Karn: no RTT sample)         */
#define LINK_F_ERR_HINT    0x40u /* the sender just dropped a damaged frame        */
#define LINK_F_DUP         0x80u /* the sender received a copy of a frame it already
                                    had: the peer's retransmission was spurious (one
                                    bit of DSACK, RFC 2883; PROTOCOL.md section 8)    */

/* ERROR codes (ERROR payload, u16). */
enum link_err {
    LINK_E_BAD_VERSION = 1,
    LINK_E_UNSUPPORTED_FLAG = 2,
    LINK_E_BAD_SESSION = 3,
    LINK_E_CREDIT_VIOLATION = 4,
    LINK_E_UNSUPPORTED_TYPE = 5,
    /* application rejects (firmware/app) */
    LINK_E_BAD_PAYLOAD = 16,    /* length/count/TLV inconsistent                */
    LINK_E_BAD_FRAME_ID = 17,   /* TRI_BATCH/END_FRAME for a frame not current  */
    LINK_E_BAD_INDEX = 18,      /* TRI_BATCH first_index leaves a gap           */
    LINK_E_BAD_MATERIAL = 19,   /* material index >= number of materials        */
    LINK_E_BAD_COORD = 20,      /* vertex outside the guard band                */
    LINK_E_TOO_MANY_TRIS = 21,  /* beyond LIMITS.max_tris_per_frame             */
    LINK_E_BAD_STATE = 22,      /* SET_STATE value out of range                 */
    LINK_E_BAD_REGION = 23,     /* READBACK region outside the framebuffer      */
    LINK_E_BUSY = 24,           /* command refused now (e.g. readback pending)  */
    /* retained meshes (v1.1, FEATURES MESH; firmware/app/mesh_store.h) */
    LINK_E_MESH_LIMIT = 25,     /* mesh over the device's limits (TLV MESH)      */
    LINK_E_MESH_CHUNK = 26,     /* MESH_DATA out of order, overlapping, bad CRC  */
    LINK_E_MESH_UNKNOWN = 27,   /* no such mesh slot, or the slot is free        */
    LINK_E_MESH_INCOMPLETE = 28, /* DRAW of a mesh still uploading              */
    LINK_E_MESH_INDEX = 29,     /* an index or position out of range             */
    LINK_E_BAD_MATRIX = 30,     /* DRAW model-view singular or past the range    */
    LINK_E_BAD_PROJECTION = 31, /* DRAW focal, near, far or viewport out of range */
    /* baud switch (CONFIG, v1.1; firmware/link/baud.h) */
    LINK_E_BAD_RATE = 32,       /* CONFIG names a rate the device does not list */
    LINK_E_RATE_BUSY = 33,      /* CONFIG while a switch is pending or a frame is open */
    /* v1.1 READBACK_RLE (40-44) */
    LINK_E_NO_SUCH_FRAME = 40   /* READBACK_RLE_REQ for a frame the framebuffer does not hold
                                   (detail: the frame it holds, 0 none)         */
};

/* RESET reasons (RESET payload, u8). */
enum link_reset_reason {
    LINK_RESET_HOST_CLOSE = 1,
    LINK_RESET_PROTOCOL = 2,
    LINK_RESET_REBOOT = 3
};

/* Link counter ids: the STATUS counter TLV ids and the index into struct link_stats.
 * X(NAME, lowercase name, meaning): the one list of the counters. It makes enum link_ctr
 * (LINK_C_<NAME>, numbered from 0 in this order: never reorder, the ids are on the wire),
 * wire_ctr_name() (the names `tristream info` prints and its --json keys) and the table of
 * firmware/link/README.md (tests/tristream/names-check.sh fails when it is stale). */
#define LINK_CTR_LIST(X)   \
    X(EMPTY, empty, "empty frames (00 00), ignored") \
    X(OVERSIZE, oversize, "frames longer than a slot, discarded to the delimiter") \
    X(COBS_ERR, cobs_err, "frames with bad COBS") \
    X(RUNT, runt, "frames shorter than the 16-byte minimum") \
    X(LEN_ERR, len_err, "frames whose len field disagrees with their size") \
    X(BAD_MAGIC, bad_magic, "frames with a good CRC and a bad magic/version byte") \
    X(CRC_ERR, crc_err, "frames failing the CRC-32C check, or marked bad by the UART") \
    X(BAD_FLAGS, bad_flags, "frames with an unknown incompatible flag or rsvd != 0") \
    X(BAD_SESSION, bad_session, "frames of a wrong or zero session") \
    X(DUP, dup, "reliable frames received again (seq below the ack)") \
    X(OUT_OF_WINDOW, out_of_window, "reliable frames beyond the receive window") \
    X(CREDIT_VIOLATION, credit_violation, "reliable frames in the window but past the credit") \
    X(UNSUPPORTED, unsupported, "reliable frames of an unknown type (acked, not executed)") \
    X(RX_TIMEOUT, rx_timeout, "partial frames dropped after 50 ms without a byte") \
    X(RATE_LIMITED, rate_limited, "ERROR replies suppressed by the token bucket") \
    X(FRAMES_RX_OK, frames_rx_ok, "frames received that passed every check") \
    X(FRAMES_TX, frames_tx, "frames sent, retransmissions included") \
    X(BYTES_RX, bytes_rx, "bytes received") \
    X(BYTES_TX, bytes_tx, "bytes sent") \
    X(RETX, retx, "reliable frames retransmitted: rto + fast_retx") \
    X(RTO, rto, "retransmission timer expiries (each resends; 8 in a row drop the session)") \
    X(FAST_RETX, fast_retx, "resends before the timer: SACK/RACK fast retransmit, loss probe") \
    X(SLOTS_HWM, slots_hwm, "most receive slots held at once (high-water mark)") \
    X(HANDSHAKES, handshakes, "sessions established") \
    X(LINK_LOST, link_lost, "sessions dropped after 8 consecutive RTOs without a valid frame") \
    X(PEER_RESETS, peer_resets, "peer resets seen: new boot id, RESET, host: ERROR(BAD_SESSION)")

enum link_ctr {
#define LINK_CTR_ENUM_(name, lower, doc) LINK_C_##name,
    LINK_CTR_LIST(LINK_CTR_ENUM_)
#undef LINK_CTR_ENUM_
    LINK_C_COUNT
};

/* The 12-byte header, in host form. Encoded little-endian at these offsets:
 * 0 magic_ver, 1 type, 2 flags, 3 session, 4 seq u16, 6 ack u16, 8 credit, 9 rsvd, 10 len u16 */
struct link_hdr {
    uint8_t magic_ver;
    uint8_t type;
    uint8_t flags;
    uint8_t session;
    uint16_t seq;
    uint16_t ack;
    uint8_t credit;
    uint8_t rsvd;
    uint16_t len;
};

/* Little-endian accessors; p must have room (the callers check lengths first). */
static inline uint16_t
wire_get16(const uint8_t *p)
{
    return (uint16_t)(p[0] | (p[1] << 8));
}

static inline uint32_t
wire_get32(const uint8_t *p)
{
    return (uint32_t)p[0] | ((uint32_t)p[1] << 8) | ((uint32_t)p[2] << 16) |
           ((uint32_t)p[3] << 24);
}

static inline uint64_t
wire_get64(const uint8_t *p)
{
    return (uint64_t)wire_get32(p) | ((uint64_t)wire_get32(p + 4) << 32);
}

static inline void
wire_put16(uint8_t *p, uint16_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
}

static inline void
wire_put32(uint8_t *p, uint32_t v)
{
    p[0] = (uint8_t)v;
    p[1] = (uint8_t)(v >> 8);
    p[2] = (uint8_t)(v >> 16);
    p[3] = (uint8_t)(v >> 24);
}

static inline void
wire_put64(uint8_t *p, uint64_t v)
{
    wire_put32(p, (uint32_t)v);
    wire_put32(p + 4, (uint32_t)(v >> 32));
}

/* Serial-number arithmetic (RFC 1982) on 16-bit seqs: a - b as a signed distance. */
static inline int16_t
wire_seq_diff(uint16_t a, uint16_t b)
{
    return (int16_t)(uint16_t)(a - b);
}

/* The name of frame type t (LINK_TYPE_LIST: "SET_STATE"), or NULL for a type v1 does not
 * define. */
const char *wire_type_name(uint8_t t);

/* The lowercase name of link counter id (LINK_CTR_LIST: "crc_err"), or NULL past the list. */
const char *wire_ctr_name(uint8_t id);

/* Write hdr into out[0..12). */
void wire_hdr_put(uint8_t *out, const struct link_hdr *hdr);

/* Read out[0..12) into hdr (no validation). */
void wire_hdr_get(const uint8_t *in, struct link_hdr *hdr);

/* Build a complete decoded frame (header + payload + CRC) into out (capacity cap, at least
 * 16 + len). Returns the decoded length or -EMSGSIZE if len > LINK_MAX_PAYLOAD or the frame
 * does not fit. hdr->len is set from len. */
int wire_frame_build(uint8_t *out, size_t cap, struct link_hdr *hdr, const uint8_t *payload,
                     size_t len);

/* Build a frame and COBS-encode it, with the trailing 0x00 delimiter, into out (capacity cap,
 * LINK_MAX_WIRE is always enough). Returns the wire length or a negative errno. */
int wire_frame_encode(uint8_t *out, size_t cap, struct link_hdr *hdr, const uint8_t *payload,
                      size_t len);

/* Validation of a decoded frame of n bytes, in the order of PROTOCOL.md section "Bad input":
 * runt, length, CRC, magic, flags. Returns 0 and fills hdr when the frame is sound, else the
 * (positive) counter id that rejects it: LINK_C_RUNT, LINK_C_LEN_ERR, LINK_C_CRC_ERR,
 * LINK_C_BAD_MAGIC, LINK_C_BAD_FLAGS. The session and window are the endpoint's business. */
int wire_frame_check(const uint8_t *frame, size_t n, struct link_hdr *hdr);

#endif /* FIRMWARE_LINK_WIRE_H */
