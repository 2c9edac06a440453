/*
 * host-tools/tristream/retained.h - retained mode on the host: a mesh uploaded once to a device
 * that offers FEATURES MSG_FEAT_MESH (TRILINK v1.1, firmware/link/PROTOCOL.md section 13), then
 * one DRAW a frame; and the same frame on the host (--model) through the firmware's own
 * draw_mesh (firmware/app/draw.h) and the rasterizer model, so both framebuffers are
 * bit-identical.
 *
 * Delivery, as for immediate frames (session.h): after any device reset, lost link or lost port
 * the host shakes hands again, re-sends the state and the same MESH_BEGIN, and the device says
 * where the upload stands (MESH_STATUS received): the upload resumes there, it does not start
 * over (a rebooted device says 0). The DRAW is then sent again under the same frame id; a
 * device that had drawn it answers with the same FRAME_RESULT. Every wait is bounded by the
 * session's timeout without progress.
 */
#ifndef TRISTREAM_RETAINED_H
#define TRISTREAM_RETAINED_H

#include "host-tools/tristream/rmesh.h"
#include "host-tools/tristream/session.h"

/* One retained frame's result. */
struct rframe {
    struct msg_frame_result fr;
    uint8_t *fb;          /* the framebuffer (readback or model), fb_len bytes, or NULL */
    size_t fb_len;
    int fb_w, fb_h, fb_bpp, fb_format;
    uint64_t link_bytes;  /* wire bytes both ways for the frame, readback excluded: from the
                             DRAW's send to its FRAME_RESULT (acks included) on a port; the
                             DRAW's and FRAME_RESULT's frames encoded for --model */
    double seconds;       /* DRAW sent to FRAME_RESULT */
};

struct rsession {
    struct session *ss;
    const struct rmesh *q;
    int synced;                /* the state is sent and the mesh READY in this session */
    struct session_result st;  /* device resets, replays, reconnects, errors */
    uint64_t upload_bytes;     /* MESH_DATA payload bytes sent (all attempts) */
    uint32_t resumed;          /* uploads resumed at a non-zero offset */
};

void retained_open(struct rsession *rs, struct session *ss, const struct rmesh *q);

/* Draws frame d on the device (uploading the mesh first when this session has not, or after a
 * reset), reads the framebuffer back when READBACK. Returns 0 or an EXIT_* code (reported):
 * EXIT_DEVICE for a refusal (its ERROR code named), a FRAME_RESULT that is not OK, too many
 * resets, no progress; EXIT_LINK; EXIT_MISMATCH when the readback's CRC is not FRAME_RESULT's. */
int retained_frame(struct rsession *rs, const struct msg_draw *d, int readback, struct rframe *f);

/* The same frame on the host model (always with the framebuffer). */
int retained_model_frame(const struct rmesh *q, const struct msg_draw *d, struct rframe *f);

void rframe_free(struct rframe *f);



/* `render`'s retained path: mesh M seen through the camera view_project uses with VO, lit and shaded as stream_build would, drawn as one DRAW on the session SS (NULL:
 * the model), with the readback; R is filled as session_render / devmodel_render fill it
 * (fr.tri_count = records drawn). *link_bytes gets the frame's bytes (struct rframe). Returns 0
 * or an EXIT_* code (reported). */
int retained_render(const struct mesh *m, const struct view_opts *vo,
                    const struct screen_light *l, int method, int brdf, struct session *ss,
                    struct session_result *r, uint64_t *link_bytes);
#endif
