/*
 * firmware/link/msg.h - TRILINK v1 payloads: structs in host form and their encoders and
 * bounds-checked decoders.
 *
 * The byte layouts (offsets, sizes) are written once, in firmware/link/msg_layout.def, and come
 * from there as firmware/link/gen/msg_layout.h (MSG_<LAYOUT>_SIZE, MSG_<LAYOUT>_<FIELD>) and as
 * the tables of PROTOCOL.md section 12; the header is in wire.h. Encoders return the payload
 * length written (<= LINK_MAX_PAYLOAD) or -EMSGSIZE; decoders return 0 or -EBADMSG and never
 * read past len. All integers are little-endian. Integer only, no allocation: the same code
 * runs in the firmware, the host tool and the tests.
 */
#ifndef FIRMWARE_LINK_MSG_H
#define FIRMWARE_LINK_MSG_H

#include <stddef.h>
#include <stdint.h>

#include "firmware/link/gen/msg_layout.h"
#include "firmware/link/wire.h"

/* ---- handshake ---------------------------------------------------------------------- */

/* ANNOUNCE (fw->host, layout ANNOUNCE). */
struct msg_announce {
    uint8_t proto_min;
    uint8_t proto_max;
    uint16_t board;
    uint32_t boot_id;
};

/* HELLO (host->fw, layout HELLO), then TLVs (type u8, len u8, value). Host TLV:
 * MSG_TLV_RX_SLOTS (how many frames the host holds beyond its ack). */
struct msg_hello {
    uint16_t nonce;
    uint8_t proto_min;
    uint8_t proto_max;
    uint8_t rx_slots; /* 0 if the TLV was absent */
};

/* Capability TLV types (HELLO and HELLO_ACK); the value of type MSG_TLV_X has layout TLV_X,
 * except FW: the firmware id, up to MSG_FW_ID_MAX bytes of text (git describe). Unknown TLVs
 * are skipped. */
enum msg_tlv {
    MSG_TLV_PROTO = 1,
    MSG_TLV_BOARD = 2,
    MSG_TLV_FW = 3,
    MSG_TLV_BOOT_ID = 4,
    MSG_TLV_MAX_FRAME = 5,
    MSG_TLV_RX_SLOTS = 6,
    MSG_TLV_FEATURES = 7, /* MSG_FEAT_* */
    MSG_TLV_LIMITS = 8,
    MSG_TLV_RAST = 9,
    MSG_TLV_MESH = 10, /* v1.1, with MSG_FEAT_MESH: firmware/link/msg_mesh.h */
    MSG_TLV_RATES = 11 /* v1.1: 1..MSG_RATES_MAX values of layout TLV_RATE (baud switch) */
};

#define MSG_FEAT_READBACK 0x01u
#define MSG_FEAT_TRI_RGB  0x02u /* TRI_BATCH format MSG_TRI_FMT_RGB */
#define MSG_FEAT_STATUS   0x04u
#define MSG_FEAT_MESH     0x08u /* v1.1 retained meshes: MESH_* and DRAW, TLV MESH (msg_mesh.h) */
#define MSG_FEAT_READBACK_RLE 0x10u /* v1.1: READBACK_RLE_REQ, BEGIN_FRAME MSG_BEGIN_NO_FB_CRC
                                       (firmware/link/msg_rle.h) */
#define MSG_FEAT_BAUD     0x20u /* v1.1: CONFIG/CONFIG_ACK and TLV 11 RATES (firmware/link/baud.h) */

#define MSG_RATES_MAX 12u /* rates in TLV 11 at most (hal/uart_rates.h considers 11) */

#define MSG_FW_ID_MAX 16u

/* HELLO_ACK (fw->host, layout HELLO_ACK), then capability TLVs. */
struct msg_hello_ack {
    uint16_t nonce;
    uint8_t major;
    uint8_t minor;
    uint8_t session;
    uint32_t boot_id;
    /* capabilities (TLVs) */
    uint16_t board_vendor, board_id;
    uint8_t board_rev;
    char fw_id[MSG_FW_ID_MAX + 1]; /* NUL-terminated */
    uint16_t max_frame;
    uint8_t rx_slots;
    uint32_t features;
    uint32_t max_tris;
    uint8_t n_materials, n_lights;
    uint16_t fb_w, fb_h;
    uint8_t fb_format, fb_bpp;
    uint32_t rast_id, rast_version;
    uint8_t n_rates;                  /* TLV 11: the line rates the device can switch to */
    uint32_t rates[MSG_RATES_MAX];
    /* TLV MESH (all 0 when absent: no retained meshes) */
    uint32_t mesh_max_vert, mesh_max_tri, mesh_arena;
    uint8_t mesh_slots;
};

/* RESET: layout RESET. */

/* PING / PONG: layout PING. */
struct msg_ping {
    uint32_t token;
    uint32_t boot_id;
    uint16_t ack;
    uint8_t credit;
};

/* ACK: empty, or a SACK block (layout ACK_SACK). */
struct msg_ack {
    uint8_t has_sack;
    uint32_t sack;
    uint8_t rx_errors;
};

/* ERROR: layout ERROR. */
struct msg_error {
    uint16_t code;
    uint8_t ref_type;
    uint16_t ref_seq;
    uint32_t detail;
};

/* ---- application ---------------------------------------------------------------------- */

/* SET_STATE: a sequence of state TLVs (type u8, len u8, value), each ABSOLUTE (replaying a
 * SET_STATE is harmless). The value of type MSG_ST_X has layout ST_X, and its len must be
 * MSG_ST_X_SIZE. */
enum msg_state {
    MSG_ST_LIGHT = 1,
    MSG_ST_MATERIAL = 2,
    MSG_ST_VIEWPORT = 3,
    MSG_ST_SHADING = 4,
    MSG_ST_CLEAR = 5
};

/* Method ids on the wire (names: docs/DESIGN.md section 10); never renumbered. */
enum msg_shade {
    MSG_SHADE_VERTEX = 0,
    MSG_SHADE_FLAT = 1,
    MSG_SHADE_GOURAUD = 2,
    MSG_SHADE_GOURAUD_SW = 3,
    MSG_SHADE_HIGHLIGHT = 4,
    MSG_SHADE_PHONG = 5,
    MSG_SHADE_BISHOP_WEIMER = 6,
    MSG_SHADE_SEGMENTS = 7,
    MSG_SHADE_BISECTION = 8,
    MSG_SHADE_SLERP = 9,
    MSG_SHADE_ADAPTIVE = 10,
    MSG_SHADE_COUNT
};

enum msg_brdf {
    MSG_BRDF_EXACT = 0,
    MSG_BRDF_TABLE = 1,
    MSG_BRDF_COSK = 2,
    MSG_BRDF_SCHLICK = 3,
    MSG_BRDF_SCHLICK_MOD = 4,
    MSG_BRDF_POLY2 = 5,
    MSG_BRDF_POLY3 = 6,
    MSG_BRDF_LYON = 7,
    MSG_BRDF_COUNT
};

#define MSG_MAX_LIGHTS    4u
#define MSG_MAX_MATERIALS 16u

struct msg_light {
    uint8_t index;
    int16_t dir[3]; /* Q1.14 */
};

struct msg_material {
    uint8_t index;
    uint8_t rgb[3];
    uint16_t ka, kd, ks; /* UQ1.15 */
    uint16_t shininess;
};

/* One decoded state item; SET_STATE carries one or more. */
struct msg_state_item {
    uint8_t type; /* MSG_ST_* */
    union {
        struct msg_light light;
        struct msg_material material;
        struct {
            uint16_t w, h;
        } viewport;
        struct {
            uint8_t method, brdf;
        } shading;
        struct {
            uint8_t rgb[3];
            uint32_t depth;
        } clear;
    } u;
};

/* BEGIN_FRAME (layout BEGIN_FRAME; flags MSG_BEGIN_*). Resets that frame on the device (replay
 * after a reset starts here). */
#define MSG_BEGIN_CLEAR_COLOR 0x01u
#define MSG_BEGIN_CLEAR_DEPTH 0x02u
/* v1.1, devices with MSG_FEAT_READBACK_RLE: the host does not want fb_crc, FRAME_RESULT carries
 * 0 there and the device saves the CRC's ~10 instructions a framebuffer byte. A v1.0 device
 * ignores the bit and a v1.0 host never sets it, so both keep the CRC. */
#define MSG_BEGIN_NO_FB_CRC   0x04u
struct msg_begin_frame {
    uint32_t frame_id;
    uint8_t flags;
};

/* Triangle records (PROTOCOL.md "Triangle records"). Vertex positions: x, y int16 Q12.4
 * pixels (y down, pixel (i,j) centred at (i+0.5, j+0.5)), z u32 Q0.32 depth in [0,1), smaller
 * is nearer. Two formats, chosen per TRI_BATCH:
 *   MSG_TRI_FMT_LIT: layout TRI_LIT (MSG_TRI_LIT_SIZE bytes)
 *   MSG_TRI_FMT_RGB: layout TRI_RGB (the `tri` records of the .tri format, rendered with
 *                    --shading vertex) */
#define MSG_TRI_FMT_LIT 0u
#define MSG_TRI_FMT_RGB 1u

struct msg_tri {
    uint8_t format; /* MSG_TRI_FMT_* */
    struct {
        int16_t x, y; /* Q12.4 */
        uint32_t z;   /* Q0.32 */
        int16_t n[3]; /* Q1.14, LIT only */
        uint8_t rgb[3]; /* RGB only */
    } v[3];
    uint16_t material; /* LIT only */
};

/* TRI_BATCH (header: layout TRI_BATCH_HDR, then count records): frame_id is the low 8 bits of
 * the frame id, first_index the low 16 bits of the index of the first record in the frame,
 * count (bits 3:0, 1..15) | format (bits 7:4). Payload length must equal MSG_TRI_BATCH_HDR +
 * count * record size. The header is short because at a BER of 1e-3 the best batch is one triangle and
 * every byte costs throughput; the truncated id and index still catch a batch of another
 * frame or a gap/duplicate, and END_FRAME's count and CRC-32C catch everything else.
 * Encode: frame_id and first_index hold the full values (only the low bits travel). Decode:
 * they hold the low bits; compare with MSG_TRI_BATCH_ID_MASK / MSG_TRI_BATCH_INDEX_MASK. */
#define MSG_TRI_BATCH_HDR MSG_TRI_BATCH_HDR_SIZE
#define MSG_TRI_BATCH_ID_MASK 0xFFu
#define MSG_TRI_BATCH_INDEX_MASK 0xFFFFu
#define MSG_TRI_BATCH_MAX_LIT ((LINK_MAX_PAYLOAD - MSG_TRI_BATCH_HDR) / MSG_TRI_LIT_SIZE) /* 5 */
#define MSG_TRI_BATCH_MAX_RGB ((LINK_MAX_PAYLOAD - MSG_TRI_BATCH_HDR) / MSG_TRI_RGB_SIZE) /* 6 */

struct msg_tri_batch {
    uint32_t frame_id;
    uint32_t first_index;
    uint8_t count;
    uint8_t format;
    const uint8_t *records; /* decode: points into the payload; count * size bytes */
};

/* END_FRAME (layout END_FRAME): stream_crc = CRC-32C over the record bytes of every TRI_BATCH
 * of the frame, in index order (as they appear on the wire). */
struct msg_end_frame {
    uint32_t frame_id;
    uint32_t tri_count;
    uint32_t stream_crc;
};

/* FRAME_RESULT status. */
enum msg_frame_status {
    MSG_FR_OK = 0,
    MSG_FR_MISMATCH = 1,   /* count or stream CRC differ from END_FRAME: host re-sends   */
    MSG_FR_RAST_ERROR = 2, /* the rasterizer reported an error                          */
    MSG_FR_TIMEOUT = 3,    /* the rasterizer fence did not arrive in time               */
    MSG_FR_REJECTED = 4    /* some commands of the frame were rejected (ERROR sent)     */
};

/* FRAME_RESULT (layout FRAME_RESULT). cpu_instr counts the instructions the frame's rendering
 * retired: begin, every triangle's setup and shading, the end's fence, and fb_crc when it is
 * computed (not after MSG_BEGIN_NO_FB_CRC: then fb_crc is 0); link work and idle polling
 * excluded. */
struct msg_frame_result {
    uint32_t frame_id;
    uint16_t status;
    uint16_t rast_status;
    uint32_t tri_count;
    uint32_t tris_drawn;
    uint32_t stream_crc;
    uint32_t fb_crc;
    uint64_t cpu_instr;
    uint64_t link_instr;
    uint64_t rast_cycles;
    uint32_t rast_pixels;
    uint16_t fb_w, fb_h;
    uint32_t rejected;
};

/* READBACK_REQ (layout READBACK_REQ): offset and length in bytes of the framebuffer, as
 * described by LIMITS: fb_w * fb_h * fb_bpp, rows top to bottom. The device answers with READBACK_DATA chunks covering [offset, offset+length). */
struct msg_readback_req {
    uint32_t frame_id;
    uint32_t offset;
    uint32_t length;
};

/* READBACK_DATA: header (layout READBACK_HDR), then up to MSG_READBACK_CHUNK bytes. */
#define MSG_READBACK_HDR   MSG_READBACK_HDR_SIZE
#define MSG_READBACK_CHUNK (LINK_MAX_PAYLOAD - MSG_READBACK_HDR) /* 234 */
struct msg_readback_data {
    uint32_t offset;
    uint16_t n;
    const uint8_t *data; /* decode: points into the payload */
};

/* STATUS_REQ: empty. STATUS: counter TLVs (id u8, len u8, value: layout TLV_COUNTER); ids are
 * enum link_ctr (LINK_CTR_LIST in wire.h), plus these for the application and the UART:
 * X(NAME, id, lowercase name, meaning), the one list (enum, msg_status_name(), the table of
 * firmware/link/README.md). */
#define MSG_STATUS_LIST(X)                                                                  \
    X(UART_OVERFLOW, 0x80, uart_overflow, "bytes the UART receive ring had to drop")      \
    X(UPTIME_MS, 0x81, uptime_ms, "milliseconds since boot")                             \
    X(BOOT_ID, 0x82, boot_id, "this boot's id (as in ANNOUNCE)")                          \
    X(APP_REJECTS, 0x83, app_rejects, "commands the application rejected with ERROR")    \
    X(FRAMES_DONE, 0x84, frames_done, "frames completed (FRAME_RESULT sent)")

enum msg_status_id {
#define MSG_STATUS_ENUM_(name, id, lower, doc) MSG_STATUS_##name = id,
    MSG_STATUS_LIST(MSG_STATUS_ENUM_)
#undef MSG_STATUS_ENUM_
};

/* The lowercase name of STATUS counter id (a link counter or MSG_STATUS_*), or NULL for an id
 * this version does not know. */
const char *msg_status_name(uint8_t id);

/* ---- encoders: return the payload length or -EMSGSIZE ---- */
int msg_announce_put(uint8_t *p, size_t cap, const struct msg_announce *m);
int msg_hello_put(uint8_t *p, size_t cap, const struct msg_hello *m);
int msg_hello_ack_put(uint8_t *p, size_t cap, const struct msg_hello_ack *m);
int msg_ping_put(uint8_t *p, size_t cap, const struct msg_ping *m);
int msg_ack_put(uint8_t *p, size_t cap, const struct msg_ack *m);
int msg_error_put(uint8_t *p, size_t cap, const struct msg_error *m);
int msg_begin_frame_put(uint8_t *p, size_t cap, const struct msg_begin_frame *m);
int msg_end_frame_put(uint8_t *p, size_t cap, const struct msg_end_frame *m);
int msg_frame_result_put(uint8_t *p, size_t cap, const struct msg_frame_result *m);
int msg_readback_req_put(uint8_t *p, size_t cap, const struct msg_readback_req *m);

/* SET_STATE: append one item to a payload being built (p + *len); returns the new length or
 * -EMSGSIZE when it does not fit (start with *len = 0). */
int msg_state_append(uint8_t *p, size_t cap, size_t *len, const struct msg_state_item *it);

/* TRI_BATCH: write the header then append records with msg_tri_put. */
int msg_tri_batch_hdr_put(uint8_t *p, size_t cap, const struct msg_tri_batch *m);
/* Record size for a format, or 0 if unknown. */
size_t msg_tri_size(uint8_t format);
/* Encode one record at p (room for msg_tri_size(t->format)); returns its size or -EINVAL. */
int msg_tri_put(uint8_t *p, size_t cap, const struct msg_tri *t);

/* READBACK_DATA: offset + n bytes from data. */
int msg_readback_data_put(uint8_t *p, size_t cap, uint32_t offset, const uint8_t *data,
                          size_t n);

/* STATUS: append one counter TLV (same contract as msg_state_append). */
int msg_status_append(uint8_t *p, size_t cap, size_t *len, uint8_t id, uint32_t value);

/* ---- decoders: 0 or -EBADMSG ---- */
int msg_announce_get(const uint8_t *p, size_t len, struct msg_announce *m);
int msg_hello_get(const uint8_t *p, size_t len, struct msg_hello *m);
int msg_hello_ack_get(const uint8_t *p, size_t len, struct msg_hello_ack *m);
int msg_ping_get(const uint8_t *p, size_t len, struct msg_ping *m);
int msg_ack_get(const uint8_t *p, size_t len, struct msg_ack *m);
int msg_error_get(const uint8_t *p, size_t len, struct msg_error *m);
int msg_begin_frame_get(const uint8_t *p, size_t len, struct msg_begin_frame *m);
int msg_end_frame_get(const uint8_t *p, size_t len, struct msg_end_frame *m);
int msg_frame_result_get(const uint8_t *p, size_t len, struct msg_frame_result *m);
int msg_readback_req_get(const uint8_t *p, size_t len, struct msg_readback_req *m);
int msg_readback_data_get(const uint8_t *p, size_t len, struct msg_readback_data *m);

/* TRI_BATCH: checks len == MSG_TRI_BATCH_HDR + count * size(format) and format known; records
 * points into p. */
int msg_tri_batch_get(const uint8_t *p, size_t len, struct msg_tri_batch *m);
/* Decode record i of a decoded batch (i < m->count). */
void msg_tri_get(const struct msg_tri_batch *m, unsigned i, struct msg_tri *t);

/* SET_STATE iterator: *off starts at 0. Returns 1 and fills it for each item, 0 at the end,
 * -EBADMSG for a TLV that overruns the payload or a known type with the wrong length.
 * Unknown types are skipped (returned with it->type set and no value decoded). */
int msg_state_next(const uint8_t *p, size_t len, size_t *off, struct msg_state_item *it);

/* STATUS iterator: same contract; fills id and value (unknown-length TLVs are skipped). */
int msg_status_next(const uint8_t *p, size_t len, size_t *off, uint8_t *id, uint32_t *value);

#endif /* FIRMWARE_LINK_MSG_H */
