/*
 * host-tools/tristream/retained.c - retained mode over a session and on the host model
 * (retained.h).
 */
#include "host-tools/tristream/retained.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "firmware/app/draw.h"
#include "firmware/app/frame.h"
#include "firmware/app/retained.h"
#include "firmware/link/crc32c.h"
#include "hal/dma.h"
#include "host-tools/tristream/progress.h"
#include "host-tools/tristream/tool.h"

/* Times an upload may be re-synchronised (MESH_CHUNK, retained_frame) before giving up. */
#define RETAINED_MAX_RESYNCS 8u

enum rphase { RP_STATE, RP_BEGIN, RP_WAIT_BEGIN, RP_DATA, RP_WAIT_READY, RP_DRAW, RP_RESULT,
              RP_RBREQ, RP_RBDATA, RP_DONE };

void
retained_open(struct rsession *rs, struct session *ss, const struct rmesh *q)
{
    memset(rs, 0, sizeof(*rs));
    rs->ss = ss;
    rs->q = q;
}

void
rframe_free(struct rframe *f)
{
    free(f->fb);
    memset(f, 0, sizeof(*f));
}

static uint64_t
line_bytes(const struct session *ss)
{
    const struct link_stats *st = link_get_stats(ss->link);

    return (uint64_t)st->c[LINK_C_BYTES_TX] + st->c[LINK_C_BYTES_RX];
}

static size_t
in_flight(const struct link *l)
{
    size_t n = 0;

    for (size_t i = 0; i < LINK_MAX_SLOTS; i++) {
        n += l->tx[i].used != 0;
    }
    return n;
}

struct rrun {
    enum rphase ph;
    int item;           /* next state item */
    uint32_t next;      /* next upload byte */
    uint64_t bytes0;
    double t0;
    size_t rb_got;
    int readback;       /* read the framebuffer back after the result */
};

/* Queues what the phase has to send while the window allows. Returns 0 or EXIT_INTERNAL. */
static int
feed(struct rsession *rs, struct rrun *run, const struct msg_draw *d, const struct rframe *f)
{
    const struct rmesh *q = rs->q;
    uint8_t p[LINK_MAX_PAYLOAD];
    int n = 0, after;
    uint8_t type;

    while (link_send_space(rs->ss->link) > 0 && in_flight(rs->ss->link) < rs->ss->o.window) {
        after = run->item;
        switch (run->ph) {
        case RP_STATE:
            n = (int)stream_state_payload(&q->state, &after, p, sizeof(p));
            if (n == 0) {
                run->ph = RP_BEGIN;
                continue;
            }
            type = LINK_T_SET_STATE;
            break;
        case RP_BEGIN:
            n = msg_mesh_begin_put(p, sizeof(p), &q->begin);
            type = LINK_T_MESH_BEGIN;
            break;
        case RP_DATA: {
            uint32_t k = q->lay.total - run->next;

            if (k == 0) {
                run->ph = RP_WAIT_READY;
                return 0;
            }
            k = k > MSG_MESH_CHUNK_MAX ? MSG_MESH_CHUNK_MAX : k;
            n = msg_mesh_data_put(p, sizeof(p), q->begin.mesh, run->next, q->bytes + run->next, k);
            type = LINK_T_MESH_DATA;
            break;
        }
        case RP_DRAW:
            n = msg_draw_put(p, sizeof(p), d);
            type = LINK_T_DRAW;
            run->bytes0 = line_bytes(rs->ss);
            run->t0 = tool_now_s();
            break;
        case RP_RBREQ: {
            struct msg_readback_req r = {0, 0, (uint32_t)f->fb_len};

            n = msg_readback_req_put(p, sizeof(p), &r);
            type = LINK_T_READBACK_REQ;
            break;
        }
        default:
            return 0;
        }
        n = link_send(rs->ss->link, type, p, (size_t)n);
        if (n == -EAGAIN) {
            return 0;
        }
        if (n != 0) {
            return tool_error(EXIT_INTERNAL, "cannot queue a retained-mode message: %s",
                              strerror(-n));
        }
        switch (run->ph) {
        case RP_STATE:
            run->item = after;
            break;
        case RP_BEGIN:
            run->ph = RP_WAIT_BEGIN;
            break;
        case RP_DATA: {
            uint32_t k = q->lay.total - run->next;

            k = k > MSG_MESH_CHUNK_MAX ? MSG_MESH_CHUNK_MAX : k;
            run->next += k;
            rs->upload_bytes += k;
            break;
        }
        case RP_DRAW:
            run->ph = RP_RESULT;
            break;
        default: /* RP_RBREQ */
            run->ph = RP_RBDATA;
            break;
        }
    }
    return 0;
}

static const char *
err_name(uint16_t code)
{
    switch (code) {
    case LINK_E_BAD_PAYLOAD: return "malformed payload";
    case LINK_E_BAD_STATE: return "scene state refused";
    case LINK_E_BUSY: return "busy";
    case LINK_E_MESH_LIMIT: return "mesh over the device's limits";
    case LINK_E_MESH_CHUNK: return "upload chunk out of order or damaged";
    case LINK_E_MESH_UNKNOWN: return "no such mesh";
    case LINK_E_MESH_INCOMPLETE: return "mesh not completely uploaded";
    case LINK_E_MESH_INDEX: return "index or position out of range";
    case LINK_E_BAD_MATRIX: return "singular model-view or view range exceeded";
    case LINK_E_BAD_PROJECTION: return "projection out of range";
    default: return "refused";
    }
}

/* One delivered message. Returns 0 or an EXIT_* code. */
static int
handle(struct rsession *rs, struct rrun *run, const struct msg_draw *d, struct rframe *f,
       const struct link_msg *m)
{
    const struct rmesh *q = rs->q;

    if (m->type == LINK_T_MESH_STATUS) {
        struct msg_mesh_status st;

        if (msg_mesh_status_get(m->payload, m->len, &st) != 0 || st.mesh != q->begin.mesh) {
            return 0;
        }
        if (st.state != MSG_MESH_FREE && st.key == q->begin.key && st.total == q->lay.total) {
            if (st.state == MSG_MESH_READY && run->ph >= RP_WAIT_BEGIN && run->ph <= RP_WAIT_READY) {
                rs->synced = 1;
                run->ph = RP_DRAW;
            } else if (st.state == MSG_MESH_LOADING && run->ph == RP_WAIT_BEGIN) {
                rs->resumed += st.received != 0;
                run->next = st.received;
                run->ph = RP_DATA;
            }
        }
        return 0;
    }
    if (m->type == LINK_T_FRAME_RESULT && run->ph == RP_RESULT) {
        struct msg_frame_result fr;

        if (msg_frame_result_get(m->payload, m->len, &fr) != 0) {
            return tool_error(EXIT_DEVICE, "malformed FRAME_RESULT from the device");
        }
        if (fr.frame_id != d->frame_id) {
            return 0;
        }
        if (fr.status != MSG_FR_OK) {
            return tool_error(EXIT_DEVICE, "the device could not draw retained frame %lu "
                              "(status %u, %lu records rejected)", (unsigned long)fr.frame_id,
                              fr.status, (unsigned long)fr.rejected);
        }
        f->fr = fr;
        f->link_bytes = line_bytes(rs->ss) - run->bytes0;
        f->seconds = tool_now_s() - run->t0;
        f->fb_w = fr.fb_w;
        f->fb_h = fr.fb_h;
        f->fb_bpp = rs->ss->caps.fb_bpp;
        f->fb_format = rs->ss->caps.fb_format;
        run->ph = RP_DONE;
        if (run->readback) {
            free(f->fb);
            f->fb_len = (size_t)fr.fb_w * fr.fb_h * f->fb_bpp;
            f->fb = tool_calloc(f->fb_len ? f->fb_len : 1, 1);
            run->rb_got = 0;
            run->ph = f->fb_len ? RP_RBREQ : RP_DONE;
        }
        return 0;
    }
    if (m->type == LINK_T_READBACK_DATA && run->ph == RP_RBDATA) {
        struct msg_readback_data rd;

        if (msg_readback_data_get(m->payload, m->len, &rd) != 0 || rd.offset != run->rb_got ||
            rd.n > f->fb_len - run->rb_got) {
            return tool_error(EXIT_DEVICE, "READBACK_DATA does not continue the readback");
        }
        memcpy(f->fb + run->rb_got, rd.data, rd.n);
        run->rb_got += rd.n;
        if (run->rb_got == f->fb_len) {
            run->ph = RP_DONE;
        }
    }
    return 0;
}

/* The progress bar of the upload or the readback, on a terminal (session_opts.progress). */
struct bar {
    int kind;          /* 0 none drawn, 1 upload, 2 readback */
    double t0, drawn;  /* the phase's start, the last redraw */
};

static void
draw_bar(const struct rsession *rs, const struct rrun *run, const struct rframe *f,
         struct bar *b)
{
    int kind = (run->ph == RP_DATA || run->ph == RP_WAIT_READY) ? 1
               : run->ph == RP_RBDATA || (run->ph == RP_DONE && run->readback) ? 2 : 0;
    double now = tool_now_s();

    if (kind != b->kind) {
        if (b->kind != 0) {
            fputc('\n', stderr); /* the finished phase's bar stays on its line */
        }
        b->kind = kind;
        b->t0 = now;
        b->drawn = 0.0;
    }
    if (kind != 0 && (now - b->drawn > 0.1 || run->ph == RP_WAIT_READY || run->ph == RP_DONE)) {
        size_t got = kind == 2 ? run->rb_got : run->next;
        size_t total = kind == 2 ? f->fb_len : rs->q->lay.total;

        progress_draw_bytes(kind == 2 ? "readback" : "upload", got, total,
                            now > b->t0 ? got / (now - b->t0) : 0.0, 0);
        b->drawn = now;
    }
}

int
retained_frame(struct rsession *rs, const struct msg_draw *draw, int readback, struct rframe *f)
{
    struct session *ss = rs->ss;
    /* the device's framebuffer CRC only when asked (about 10 instructions a framebuffer byte,
     * 3 M cycles at 320x240, counted in cpu_instr); otherwise fb_crc is the readback's own */
    struct msg_draw dd = *draw;
    const struct msg_draw *d = &dd;
    struct rrun run;
    struct link_msg m;
    double last_progress = tool_now_s();
    struct bar bar = {0, 0.0, 0.0};
    enum rphase seen = RP_STATE;
    uint32_t next_seen = 0;
    uint16_t acked = 0;
    unsigned resyncs = 0;
    int rc = 0, ev;

    if (!ss->o.want_fb_crc) {
        dd.flags |= MSG_BEGIN_NO_FB_CRC;
    }
    memset(f, 0, sizeof(*f));
    memset(&run, 0, sizeof(run));
    run.ph = rs->synced ? RP_DRAW : RP_STATE;
    run.readback = readback;
    while (rc == 0 && run.ph != RP_DONE) {
        rc = feed(rs, &run, d, f);
        if (rc) {
            break;
        }
        ev = session_pump(ss, 20);
        if (ev == SESSION_PUMP_FAILED) {
            rc = EXIT_LINK;
            break;
        }
        while (rc == 0 && ev >= 0 && link_recv(ss->link, &m) > 0) {
            rc = handle(rs, &run, d, f, &m);
            link_recv_done(ss->link);
        }
        if (rc) {
            break;
        }
        if (ev >= 0 && (ev & LINK_EV_ERROR)) {
            const struct msg_error *e = link_last_error(ss->link);

            rs->st.errors++;
            if (e->code == LINK_E_MESH_CHUNK && e->ref_type == LINK_T_MESH_DATA &&
                (run.ph == RP_DATA || run.ph == RP_WAIT_READY || run.ph == RP_WAIT_BEGIN) &&
                e->detail < rs->q->lay.total) {
                /* The device stands elsewhere than we thought (a chunk of an earlier session
                 * was applied after all, or one was refused): ask again and go on from there.
                 * The chunks still in flight are refused too; ignored while we ask. */
                if (run.ph != RP_WAIT_BEGIN && ++resyncs > RETAINED_MAX_RESYNCS) {
                    rc = tool_error(EXIT_DEVICE, "%s: the device keeps refusing the upload's "
                                    "chunks", ss->port->name);
                    break;
                }
                if (run.ph != RP_WAIT_BEGIN) {
                    run.ph = RP_BEGIN;
                }
            } else if (e->ref_type == LINK_T_SET_STATE || e->ref_type == LINK_T_DRAW ||
                (e->ref_type >= LINK_T_MESH_BEGIN && e->ref_type <= LINK_T_MESH_FREE)) {
                char buf[24];
                const char *t = wire_type_name(e->ref_type);

                snprintf(buf, sizeof(buf), "%s", t != NULL ? t : "?");
                rc = tool_error(EXIT_DEVICE, "%s: the device refused %s: %s (error %u, detail "
                                "%lu)", ss->port->name, buf, err_name(e->code), e->code,
                                (unsigned long)e->detail);
                break;
            }
        }
        if (ev < 0 || link_get_state(ss->link) != LINK_S_UP ||
            (ev & (LINK_EV_PEER_RESET | LINK_EV_LOST))) {
            rs->st.device_resets += ev >= 0 && (ev & LINK_EV_PEER_RESET) != 0;
            if (++rs->st.replays > 4u * SESSION_MAX_REPLAYS) {
                rc = tool_error(EXIT_DEVICE, "%s: the device reset or dropped the link %u times; "
                                "giving up", ss->port->name, rs->st.replays);
                break;
            }
            rc = session_rehandshake(ss, &rs->st);
            if (rc) {
                break;
            }
            /* the state again, then the same MESH_BEGIN: the device says where it stands */
            rs->synced = 0;
            memset(&run, 0, sizeof(run));
            run.ph = RP_STATE;
            run.readback = readback;
            last_progress = tool_now_s();
            continue;
        }
        if (ss->o.progress) {
            draw_bar(rs, &run, f, &bar);
        }
        if (run.ph != seen || run.next != next_seen || ss->link->peer_ack != acked) {
            seen = run.ph;
            next_seen = run.next;
            acked = ss->link->peer_ack;
            last_progress = tool_now_s();
        } else if (tool_now_s() - last_progress > ss->o.timeout_s) {
            rc = tool_error(EXIT_DEVICE, "%s: the retained frame makes no progress for %u s "
                            "(phase %d)", ss->port->name, ss->o.timeout_s, run.ph);
        }
    }
    if (ss->o.progress && rc == 0) {
        draw_bar(rs, &run, f, &bar); /* the bar complete */
    }
    if (bar.kind != 0) {
        fputc('\n', stderr);
    }
    if (rc == 0 && f->fb != NULL && !ss->o.want_fb_crc) {
        f->fr.fb_crc = crc32c(f->fb, f->fb_len);
    } else if (rc == 0 && f->fb != NULL && crc32c(f->fb, f->fb_len) != f->fr.fb_crc) {
        rc = tool_error(EXIT_MISMATCH, "the framebuffer read back has CRC %08lx, FRAME_RESULT "
                        "said %08lx", (unsigned long)crc32c(f->fb, f->fb_len),
                        (unsigned long)f->fr.fb_crc);
    }
    return rc;
}

/* The wire size of one frame of type t with an n-byte payload. */
static size_t
wire_size(uint8_t t, const uint8_t *p, size_t n)
{
    uint8_t w[LINK_MAX_WIRE + 1];
    struct link_hdr h = {LINK_MAGIC_VER, t, 0, 1, 0, 0, 0, 0, 0};
    int k = wire_frame_encode(w, sizeof(w), &h, p, n);

    return k > 0 ? (size_t)k : 0;
}

int
retained_model_frame(const struct rmesh *q, const struct msg_draw *d, struct rframe *f)
{
    static struct vx_vert *slots;
    static struct vx_cache cache;
    struct scene sc;
    uint32_t id, version;
    uint16_t max_w, max_h;
    uint8_t bpp, format, p[LINK_MAX_PAYLOAD];
    const uint8_t *fb;
    size_t len;
    int rc;

    memset(f, 0, sizeof(*f));
    if (slots == NULL) { /* the device's cache, so both take the same pass (retained.h) */
        slots = tool_calloc(MESH_CACHE_SLOTS, sizeof(*slots));
        (void)vx_cache_init(&cache, slots, MESH_CACHE_SLOTS);
    }
    dma_reset();
    rc = frame_init(&id, &version);
    if (rc) {
        return tool_error(EXIT_DEVICE, "model: the rasterizer model did not probe: %s",
                          strerror(-rc));
    }
    frame_limits(&max_w, &max_h, &bpp, &format);
    scene_init(&sc);
    for (int i = 0; i < q->state.nitems; i++) {
        if ((rc = scene_apply(&sc, &q->state.item[i], max_w, max_h)) != 0) {
            return tool_error(EXIT_DEVICE, "model: scene state item %d refused (error %d)", i, rc);
        }
    }
    rc = draw_mesh(&sc, &q->vx, &cache, d, &f->fr);
    if (rc != 0) {
        return tool_error(EXIT_DEVICE, "model: the retained frame was refused (%s, %d)",
                          rc > 0 ? err_name((uint16_t)rc) : "rasterizer", rc);
    }
    f->fr.status = f->fr.rejected ? MSG_FR_REJECTED : MSG_FR_OK;
    fb = frame_fb(&len);
    f->fb = tool_calloc(len ? len : 1, 1);
    memcpy(f->fb, fb, len);
    f->fb_len = len;
    f->fb_w = sc.width;
    f->fb_h = sc.height;
    f->fb_bpp = bpp;
    f->fb_format = format;
    f->link_bytes = wire_size(LINK_T_DRAW, p, (size_t)msg_draw_put(p, sizeof(p), d));
    f->link_bytes += wire_size(LINK_T_FRAME_RESULT, p,
                               (size_t)msg_frame_result_put(p, sizeof(p), &f->fr));
    if (f->fr.rejected) {
        return tool_error(EXIT_DEVICE, "model: %lu records of the retained frame rejected",
                          (unsigned long)f->fr.rejected);
    }
    return 0;
}

int
retained_render(const struct mesh *m, const struct view_opts *vo,
                const struct screen_light *l, int method, int brdf, struct session *ss,
                struct session_result *r, uint64_t *link_bytes)
{
    struct view_camera vc;
    struct rmesh q;
    struct msg_draw d;
    struct rframe f;
    struct rsession rs;
    double t0 = tool_now_s();
    int rc = view_camera(m, vo, &vc);

    if (rc) {
        return rc;
    }
    rc = rmesh_build(&q, m, l, method, brdf, vo->width, vo->height, 0);
    if (rc) {
        rmesh_free(&q);
        return rc;
    }
    rmesh_draw(&q, &vc, (uint32_t)time(NULL) << 8, &d);
    if (ss == NULL) {
        rc = retained_model_frame(&q, &d, &f);
    } else {
        retained_open(&rs, ss, &q);
        rc = retained_frame(&rs, &d, 1, &f);
        r->device_resets = rs.st.device_resets;
        r->replays = rs.st.replays;
        r->reconnects = rs.st.reconnects;
        r->errors = rs.st.errors;
        session_link_figures(ss, r);
        session_log_link(ss);
    }
    if (rc == 0) {
        r->fr = f.fr;
        r->fb = f.fb;
        r->fb_len = f.fb_len;
        r->fb_w = f.fb_w;
        r->fb_h = f.fb_h;
        r->fb_bpp = f.fb_bpp;
        r->fb_format = f.fb_format;
        r->seconds = tool_now_s() - t0;
        *link_bytes = f.link_bytes;
        f.fb = NULL;
    }
    rframe_free(&f);
    rmesh_free(&q);
    return rc;
}
