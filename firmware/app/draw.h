/*
 * firmware/app/draw.h - one retained frame: a stored mesh through the vertex stage
 * (firmware/vertex) into the frame renderer (firmware/app/frame.h), with FRAME_RESULT's figures.
 * No link here: the device's DRAW handler (firmware/app/retained.c) and the host tool's
 * `spin --model` / `render --model` (host-tools/tristream/retained.c) call the same function, so
 * their framebuffers are bit-identical.
 */
#ifndef FIRMWARE_APP_DRAW_H
#define FIRMWARE_APP_DRAW_H

#include "firmware/app/scene.h"
#include "firmware/link/msg_mesh.h"
#include "firmware/vertex/vertex.h"

/*
 * Draws mesh m (checked) with the model-view and projection of d (the viewport is the scene's)
 * into a new frame of the scene's size, cleared per d->flags, and fills res as END_FRAME would:
 * frame_end's fields, tri_count = records the vertex stage emitted, rejected = those the
 * renderer refused, stream_crc = CRC-32C of the emitted records' wire bytes with
 * MSG_DRAW_F_RECORD_CRC (what the device drew, in order: the host's model gets the same), else
 * 0, cpu_instr = frame_end's count plus the
 * vertex stage's own instructions (everything from the DRAW's prepare to its fence: the
 * frame's device cost, link work excluded).
 * Returns 0 (res filled; its status is the caller's), a positive LINK_E_* code when nothing was
 * drawn (the framebuffer untouched): LINK_E_BAD_MATRIX (vx_view_prepare's -EDOM: singular, or
 * the mesh's box past the view range), LINK_E_BAD_PROJECTION (-ERANGE), LINK_E_BUSY (the
 * rasterizer could not be programmed); or a negative errno of frame_end (-ETIMEDOUT, -EIO:
 * res filled).
 */
int draw_mesh(const struct scene *s, const struct vx_mesh *m, struct vx_cache *c,
              const struct msg_draw *d, struct msg_frame_result *res);

#endif /* FIRMWARE_APP_DRAW_H */
