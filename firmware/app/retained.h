/*
 * firmware/app/retained.h - the device's retained-mesh commands (TRILINK v1.1, FEATURES
 * MSG_FEAT_MESH; firmware/link/PROTOCOL.md section 13): MESH_BEGIN / MESH_DATA / MESH_QUERY /
 * MESH_FREE -> MESH_STATUS or MESH_LIST, DRAW -> FRAME_RESULT. The command handler
 * (firmware/app/app.c) passes these types here; the store is firmware/app/mesh_store.h, the
 * frame firmware/app/draw.h.
 *
 * The store lives in the application, not in the link session: a re-handshake (a host that
 * restarted, a lost link) keeps every mesh and every partial upload, so the host asks
 * (MESH_BEGIN of the same mesh, or MESH_QUERY) and resumes where it stood. A reboot of the
 * device empties it (RAM); MESH_STATUS then says FREE and the host uploads from the start.
 *
 * The arena and the vertex cache are static (one struct app per program): MESH_ARENA_BYTES per
 * board (firmware/app/app.mk), MESH_CACHE_SLOTS transformed vertices (32 bytes each).
 */
#ifndef FIRMWARE_APP_RETAINED_H
#define FIRMWARE_APP_RETAINED_H

#include <stdint.h>

#include "firmware/app/mesh_store.h"
#include "firmware/link/link.h"

#ifndef MESH_ARENA_BYTES
#define MESH_ARENA_BYTES (16u << 20)
#endif
/* A mesh of at most this many vertices is transformed once a frame, in order (the per-frame
 * array of firmware/vertex/README.md "Which cache"); a larger one through the same slots as a
 * direct-mapped cache. 2 MiB. */
#define MESH_CACHE_SLOTS 65536u

struct app;

struct retained {
    struct mesh_store store;
    struct vx_cache cache;
    struct msg_frame_result result; /* the last DRAW's, re-sent for a repeated DRAW */
    uint8_t have_result;
};

/* Sets up the store and the capabilities (FEATURES MESH, TLV MESH) in caps. */
void retained_init(struct retained *r, struct msg_hello_ack *caps);

/* Whether the handler below owns message type t (every one of them replies, so the caller
 * holds the message until the link has a send slot). */
int retained_owns(uint8_t t);

/* Handles one MESH_* or DRAW message (a refusal: ERROR(code), and for DRAW a
 * FRAME_RESULT(REJECTED) too, so the host's wait for it ends). */
void retained_handle(struct app *a, const struct link_msg *m);

#endif /* FIRMWARE_APP_RETAINED_H */
