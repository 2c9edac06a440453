/*
 * firmware/shade/spans.c - the span loop of the CPU methods (gouraud-sw, phong, slerp, segments,
 * bisection; methods.h): the rasterizer's own coverage (setup_span_next), the normal planes of
 * setup (Q1.14 normals -> Q2.30 planes; gouraud-sw: the lit vertices' colour planes), spans cut
 * into chunks of at most SHADE_CHUNK pixels (slerp: whole spans) whose first normal comes from
 * the exact plane, a kernel of span.h per chunk, and PIXELS commands.
 */
#include "firmware/shade/methods.h"

#include "firmware/shade/span.h"

/* Chunk length of the CPU span loop: bounds the line buffer and the plane-increment drift
 * (<= 256 * 2^-30 per normal component). slerp takes whole spans (<= SHADE_SPAN_MAX px; its
 * normals n0 + j dn are the plane's at0 + dx i all the same, wrapping): a chunk would cost it a
 * bound set-up, an exact first end and a cut piece (~4 instructions per pixel on the bench's
 * 1248-px spans). */
#define SHADE_CHUNK 256

static uint8_t line_rgb[3 * SHADE_SPAN_MAX];

/* The CPU span loop shared by gouraud-sw and the per-pixel kernels, in chunks of at most
 * chunk px (a constant at each caller below, so each gets its own copy). */
static inline __attribute__((always_inline)) int
draw_spans_chunked(struct tri_job *j, enum shade_method m, int chunk)
{
    struct setup_vertex sv[3];
    struct setup_tri t;
    struct setup_plane pl[3];
    struct setup_span_iter it;
    struct setup_span sp;
    uint8_t lit_rgb[3][3];
    int seg_m = -1;
    int err;
    int k;
    int c;

    if (m == SHADE_GOURAUD_SW) {
        for (k = 0; k < 3; k++) {
            q8_16_t lit[3];

            (void)shade_eval_unit(&j->env, j->nu[k], lit);
            tri_to_u8(lit, lit_rgb[k]);
        }
    }
    /* gouraud-sw: the TRI's colour planes; others: the Q1.14 normal planes (Q2.30) */
    err = tri_setup_planes(j, sv, &t, pl, m == SHADE_GOURAUD_SW ? lit_rgb : NULL);
    if (err != 0) {
        return err > 0 ? 0 : err;
    }
    if (m == SHADE_SEGMENTS) {
        seg_m = span_segments_tri_m(&j->env, (const int32_t(*)[3])j->nu,
                                    (q2_30_t[3]){pl[0].dx, pl[1].dx, pl[2].dx});
    }
    j->st->pieces = 1;
    setup_span_begin(&it, &t);
    while (setup_span_next(&it, &sp)) {
        int x;

        for (x = sp.x0; x < sp.x1; x += chunk) {
            int w = sp.x1 - x < chunk ? sp.x1 - x : chunk;
            int px = x - t.bx0;
            int py = sp.y - t.by0;

            if (m == SHADE_GOURAUD_SW) {
                q8_16_t i0[3];
                q8_16_t di[3];

                for (c = 0; c < 3; c++) {
                    i0[c] = q_add_wrap(setup_plane_at(&pl[c], px, py), 1 << 15);
                    di[c] = pl[c].dx;
                }
                span_gouraud(i0, di, w, line_rgb);
            } else {
                struct shade_span_in s;

                s.w = w;
                for (c = 0; c < 3; c++) {
                    s.n0[c] = setup_plane_at(&pl[c], px, py);
                    s.dn[c] = pl[c].dx;
                }
                switch (m) {
                case SHADE_PHONG:
                    span_phong(&j->env, &s, line_rgb);
                    break;
                case SHADE_SLERP:
                    span_slerp(&j->env, &s, line_rgb);
                    break;
                case SHADE_SEGMENTS:
                    span_segments_fixed(&j->env, &s, seg_m, line_rgb);
                    break;
                default:
                    span_bisection(&j->env, &s, line_rgb);
                    break;
                }
            }
            err = tri_emit_span(j, sp.y, x, w, line_rgb);
            if (err != 0) {
                return err;
            }
        }
    }
    return 0;
}

int
spans_draw(struct tri_job *j, enum shade_method m)
{
    return draw_spans_chunked(j, m, SHADE_CHUNK);
}

int
spans_draw_slerp(struct tri_job *j)
{
    return draw_spans_chunked(j, SHADE_SLERP, SHADE_SPAN_MAX);
}
