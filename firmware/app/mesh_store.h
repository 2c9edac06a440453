/*
 * firmware/app/mesh_store.h - the device's retained meshes: a static arena shared by
 * MESH_STORE_SLOTS mesh ids, each uploaded in checked chunks and then drawn by DRAW
 * (firmware/app/draw.h). No link and no hardware here (the command handler, firmware/app/retained.c,
 * turns its results into replies), so the host tests drive it directly.
 *
 * Rules (firmware/link/PROTOCOL.md section 13), each refusal a LINK_E_* code that changes nothing:
 *   begin   a new mesh, or a different one (key, sizes, flags) in place of the slot's: needs the
 *           arena's free bytes plus the old mesh's (MESH_LIMIT otherwise; the old one stays);
 *           the same mesh again is a resume: nothing changes, MESH_STATUS says where it stands.
 *   data    only at offset == received (MESH_CHUNK, detail = received: out of order, overlapping,
 *           past the end, or a chunk CRC that does not match); a free slot is MESH_UNKNOWN.
 *           The last chunk completes the mesh: the CRC of the whole upload must equal the key
 *           (MESH_CHUNK, detail = total) and vx_mesh_check must accept it (MESH_INDEX, detail =
 *           its `bad`); a refused mesh is freed (the host uploads it again).
 *   free    a slot (freeing a free slot is not an error: FREE is idempotent).
 * The arena holds the uploads verbatim (the upload format is little-endian and aligned,
 * firmware/link/msg_mesh.h), packed from its start; freeing or replacing moves the meshes above
 * down, so the free bytes are always one block.
 */
#ifndef FIRMWARE_APP_MESH_STORE_H
#define FIRMWARE_APP_MESH_STORE_H

#include <stdint.h>

#include "firmware/link/msg_mesh.h"
#include "firmware/vertex/vertex.h"

#define MESH_STORE_SLOTS 8u

_Static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__,
               "the store keeps the little-endian upload as the mesh's arrays");

struct mesh_slot {
    struct msg_mesh_status st; /* state, sizes, key, received, total (MESH_STATUS) */
    struct msg_mesh_layout lay;
    uint32_t off;              /* start in the arena (a multiple of 4) */
    uint32_t crc;              /* CRC-32C state over bytes [0, received) */
    struct vx_mesh vx;         /* READY: checked by vx_mesh_check */
};

struct mesh_store {
    uint8_t *arena;
    uint32_t size, used;       /* bytes; [0, used) holds the slots' uploads */
    uint32_t max_vert, max_tri;
    struct mesh_slot slot[MESH_STORE_SLOTS];
};

/* arena: size bytes, 4-aligned. Limits: a mesh's vertices and triangles (TLV MESH). */
void mesh_store_init(struct mesh_store *s, uint8_t *arena, uint32_t size, uint32_t max_vert,
                     uint32_t max_tri);

/* MESH_BEGIN. Returns 0 (st filled) or LINK_E_MESH_UNKNOWN (id >= slots), LINK_E_BAD_PAYLOAD
 * (index width, no vertices or triangles, a size the layout cannot hold), LINK_E_MESH_LIMIT
 * (*detail = the bytes a mesh may have now, or the vertex / triangle limit). */
int mesh_store_begin(struct mesh_store *s, const struct msg_mesh_begin *b, uint32_t *detail);

/* MESH_DATA. Returns 0 (*ready = 1 when this chunk completed the mesh) or a code as above. */
int mesh_store_data(struct mesh_store *s, const struct msg_mesh_data *d, int *ready,
                    uint32_t *detail);

/* MESH_FREE. Returns 0 or LINK_E_MESH_UNKNOWN (id >= slots). */
int mesh_store_free(struct mesh_store *s, uint8_t id);

/* The slot's MESH_STATUS, or NULL for an id >= slots. */
const struct msg_mesh_status *mesh_store_status(const struct mesh_store *s, uint8_t id);

/* The checked mesh of a READY slot. Returns it, or NULL with *code = LINK_E_MESH_UNKNOWN (no such
 * id, or free) or LINK_E_MESH_INCOMPLETE (*detail = received). */
const struct vx_mesh *mesh_store_get(const struct mesh_store *s, uint8_t id, int *code,
                                     uint32_t *detail);

#endif /* FIRMWARE_APP_MESH_STORE_H */
