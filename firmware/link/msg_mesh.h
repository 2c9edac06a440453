/*
 * firmware/link/msg_mesh.h - TRILINK v1.1 retained-mesh payloads (FEATURES bit MSG_FEAT_MESH):
 * MESH_BEGIN, MESH_DATA, MESH_QUERY / MESH_FREE, DRAW, MESH_STATUS / MESH_LIST and the HELLO_ACK
 * capability TLV MESH; structs in host form, encoders and bounds-checked decoders.
 *
 * Layouts in firmware/link/msg_layout.def (MESH_*, DRAW, TLV_MESH); the rules (upload order,
 * resume, refusals) in firmware/link/PROTOCOL.md section 13; the device's store is
 * firmware/app/mesh_store.h. Same contract as msg.h: encoders return the payload length or
 * -EMSGSIZE, decoders 0 or -EBADMSG and never read past len. Integer only.
 *
 * The upload is one byte string, sent in MESH_DATA chunks in order: positions (nvert x 3 int32
 * model units), normals (nvert x 3 int16 Q1.14), 0 or 2 zero bytes so that the indices start
 * at a multiple of 4, indices (ntri x 3, 16- or 32-bit), then, with MSG_MESH_F_MATERIALS,
 * materials (ntri x u16); all little-endian, so the device keeps it as it came (each array
 * aligned). msg_mesh_layout() gives the offsets.
 */
#ifndef FIRMWARE_LINK_MSG_MESH_H
#define FIRMWARE_LINK_MSG_MESH_H

#include <stddef.h>
#include <stdint.h>

#include "firmware/link/msg.h"

#define MSG_MESH_F_MATERIALS 0x01u
#define MSG_MESH_ALL         0xFFu /* MESH_QUERY: every slot, answered by MESH_LIST */
/* DRAW flags: MSG_BEGIN_* (clear colour, clear depth, no fb CRC), and this one: FRAME_RESULT.stream_crc
 * is the CRC-32C of the records the vertex stage emitted (a check for tests; it costs about
 * 650 instructions a record, 0.9 M cycles a WusonOBJ frame), else 0. */
#define MSG_DRAW_F_RECORD_CRC 0x80u
/* MESH_DATA carries at most this many bytes of the upload (LINK_MAX_PAYLOAD - header). */
#define MSG_MESH_CHUNK_MAX (LINK_MAX_PAYLOAD - MSG_MESH_DATA_HDR_SIZE)

enum msg_mesh_state { MSG_MESH_FREE = 0, MSG_MESH_LOADING = 1, MSG_MESH_READY = 2 };

struct msg_mesh_begin {
    uint8_t mesh, idx_bits, flags;
    uint32_t nvert, ntri;
    uint32_t key; /* CRC-32C of the whole upload */
};

struct msg_mesh_data {
    uint8_t mesh;
    uint32_t offset;
    uint32_t crc;        /* of data[0..n) */
    const uint8_t *data; /* points into the payload */
    uint16_t n;
};

struct msg_draw {
    uint32_t frame_id;
    uint8_t mesh, flags;
    int32_t m[3][3]; /* Q2.30 */
    int32_t t[3];
    uint32_t focal;  /* UQ16.16 px */
    int32_t near, far;
};

struct msg_mesh_status {
    uint8_t mesh, state, idx_bits, flags;
    uint32_t nvert, ntri, key, received, total;
};

/* Where each array of the upload starts, and its size. */
struct msg_mesh_layout {
    uint32_t nrm, idx, mat; /* byte offsets (positions at 0; mat == total without materials) */
    uint32_t total;
};

/* The layout of such a mesh's upload. Returns 0, or -EINVAL when the index width is not 16 or
 * 32 or the upload would exceed 2^32 - 1 bytes. */
int msg_mesh_layout(uint32_t nvert, uint32_t ntri, uint8_t idx_bits, uint8_t flags,
                    struct msg_mesh_layout *l);

int msg_mesh_begin_put(uint8_t *p, size_t cap, const struct msg_mesh_begin *m);
int msg_mesh_begin_get(const uint8_t *p, size_t len, struct msg_mesh_begin *m);
/* MESH_DATA: the header (crc computed here) and n bytes of data. */
int msg_mesh_data_put(uint8_t *p, size_t cap, uint8_t mesh, uint32_t offset, const uint8_t *data,
                      size_t n);
/* Checks the layout and n <= MSG_MESH_CHUNK_MAX, not the CRC (the store does, to name it). */
int msg_mesh_data_get(const uint8_t *p, size_t len, struct msg_mesh_data *m);
/* MESH_QUERY / MESH_FREE: one byte, the mesh id. */
int msg_mesh_ref_put(uint8_t *p, size_t cap, uint8_t mesh);
int msg_mesh_ref_get(const uint8_t *p, size_t len, uint8_t *mesh);
int msg_draw_put(uint8_t *p, size_t cap, const struct msg_draw *m);
int msg_draw_get(const uint8_t *p, size_t len, struct msg_draw *m);
/* MESH_STATUS, and record i of a MESH_LIST (len a multiple of the size, else -EBADMSG). */
int msg_mesh_status_put(uint8_t *p, size_t cap, const struct msg_mesh_status *m);
int msg_mesh_status_get(const uint8_t *p, size_t len, struct msg_mesh_status *m);
int msg_mesh_list_get(const uint8_t *p, size_t len, unsigned i, struct msg_mesh_status *m);

/* The capability TLV MESH value (MSG_TLV_MESH_SIZE bytes) from / into HELLO_ACK's fields. */
void msg_tlv_mesh_put(uint8_t *v, const struct msg_hello_ack *m);
void msg_tlv_mesh_get(const uint8_t *v, struct msg_hello_ack *m);

#endif /* FIRMWARE_LINK_MSG_MESH_H */
