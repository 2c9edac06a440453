/*
 * host-tools/tristream/stream.h - one frame as the device receives it: the wire records, the
 * SET_STATE items, the batches and the END_FRAME digest.
 *
 * Built once from a screen-space scene and the lighting; the link session (session.h) sends
 * it, replaying it whole after a device reset, and the --model path feeds the same records to
 * the firmware's frame renderer, so both see identical bytes. The reference renderer gets the
 * same records too (stream_ref_scene), which makes its error metrics measure shading only.
 *
 * Materials: the light's material (--material, --color) is material 0. When the mesh gave
 * its faces colours (screen_tri.colored), every lit triangle gets the material of its colour
 * instead (faces without one: the --color), up to MSG_MAX_MATERIALS materials (palette.h),
 * all with the light's ka, kd, ks and shininess; the reference renders the same materials.
 */
#ifndef TRISTREAM_STREAM_H
#define TRISTREAM_STREAM_H

#include <stddef.h>
#include <stdint.h>

#include "firmware/link/msg.h"
#include "host-tools/ref/ref.h"
#include "host-tools/tristream/screen.h"

/* Viewport, shading, light, clear and the materials. */
#define STREAM_MAX_ITEMS (4 + MSG_MAX_MATERIALS)

struct stream {
    int width, height;
    size_t ntri;
    struct msg_tri *tri;    /* quantized triangles */
    uint8_t *rec;           /* wire record of tri i at rec + i * MSG_TRI_LIT_SIZE */
    uint32_t stream_crc;    /* CRC-32C of every record, in index order */
    struct msg_state_item item[STREAM_MAX_ITEMS];
    int nitems;
    uint8_t begin_flags;    /* MSG_BEGIN_* */
    struct ref_material ref_mat[MSG_MAX_MATERIALS];
    size_t nmat;            /* materials 0 .. nmat-1 are set */
    double ref_light[3];
};

/* Quantizes S and the lighting into F, with the shading method and BRDF ids of msg.h. */
void stream_build(struct stream *f, const struct screen *s, const struct screen_light *l,
                  int method, int brdf);

/* A SET_STATE payload: the items from *next on that fit in cap bytes (16 materials do not
 * fit in one message); *next moves past them. Returns the length (0 when *next is at the end:
 * every item sent). */
size_t stream_state_payload(const struct stream *f, int *next, uint8_t *buf, size_t cap);

/* DST: the frame F with only the triangles whose keep[i] is set (in order), the same state
 * items, and the records' CRC recomputed. */
void stream_subset(const struct stream *f, const uint8_t *keep, struct stream *dst);

/* TRI_BATCH payload starting at triangle FIRST: as many consecutive records of the same format
 * as fit. Returns the payload length and sets *count. */
size_t stream_batch_payload(const struct stream *f, uint32_t frame_id, size_t first,
                            uint8_t *buf, size_t cap, size_t *count);

/* Bytes the frame's messages (SET_STATE .. END_FRAME, each sent once) take on the wire from
 * the host: per message its decoded frame (header, payload, CRC) plus the COBS code byte and
 * the delimiter (firmware/link/wire.h). Retransmissions, ACKs and idle resynchronisation
 * zeros are not counted; nor is the readback, which does not depend on the triangles. */
size_t stream_wire_bytes(const struct stream *f);

/* The reference renderer's view of the same frame (tris allocated here; ref_scene_free). */
void stream_ref_scene(const struct stream *f, struct ref_scene *rs);
void stream_ref_scene_free(struct ref_scene *rs);

void stream_free(struct stream *f);

#endif
