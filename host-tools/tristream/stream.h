/*
 * host-tools/tristream/stream.h - one frame as the device receives it: the wire records, the
 * SET_STATE items, the batches and the END_FRAME digest.
 *
 * Built once from a screen-space scene and the lighting; the link session (session.h) sends
 * it, replaying it whole after a device reset, and the --model path feeds the same records to
 * the firmware's frame renderer, so both see identical bytes. The reference renderer gets the
 * same records too (stream_ref_scene), which makes its error metrics measure shading only.
 */
#ifndef TRISTREAM_STREAM_H
#define TRISTREAM_STREAM_H

#include <stddef.h>
#include <stdint.h>

#include "firmware/link/msg.h"
#include "host-tools/ref/ref.h"
#include "host-tools/tristream/screen.h"

#define STREAM_MAX_ITEMS 6

struct stream {
    int width, height;
    size_t ntri;
    struct msg_tri *tri;    /* quantized triangles */
    uint8_t *rec;           /* wire record of tri i at rec + i * MSG_TRI_LIT_SIZE */
    uint32_t stream_crc;    /* CRC-32C of every record, in index order */
    struct msg_state_item item[STREAM_MAX_ITEMS];
    int nitems;
    uint8_t begin_flags;    /* MSG_BEGIN_* */
    struct ref_material ref_mat;
    double ref_light[3];
};

/* Quantizes S and the lighting into F, with the shading method and BRDF ids of msg.h. */
void stream_build(struct stream *f, const struct screen *s, const struct screen_light *l,
                  int method, int brdf);

/* The SET_STATE payload (every item). Returns its length. */
size_t stream_state_payload(const struct stream *f, uint8_t *buf, size_t cap);

/* TRI_BATCH payload starting at triangle FIRST: as many consecutive records of the same format
 * as fit. Returns the payload length and sets *count. */
size_t stream_batch_payload(const struct stream *f, uint32_t frame_id, size_t first,
                            uint8_t *buf, size_t cap, size_t *count);

/* The reference renderer's view of the same frame (tris allocated here; ref_scene_free). */
void stream_ref_scene(const struct stream *f, struct ref_scene *rs);
void stream_ref_scene_free(struct ref_scene *rs);

void stream_free(struct stream *f);

#endif
