/*
 * tests/mesh/test_mesh_link.c - the retained-mesh protocol end to end on the host: a host
 * endpoint (firmware/link) and the device's command handler (firmware/app/app.c, retained.c,
 * mesh_store.c, draw.c with the real vertex stage) over tests/link/frame_sim.c, exchanging wire
 * frames in memory. Checks the upload and DRAW (FRAME_RESULT's counts equal a direct vx_draw of
 * the same mesh), every refusal of firmware/link/PROTOCOL.md section 13 (its ERROR code, and
 * nothing lost: the store and the next frame as before), resuming an upload after a
 * re-handshake without sending it again, a repeated DRAW, replacing, freeing and listing.
 */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "firmware/app/app.h"
#include "firmware/link/crc32c.h"
#include "firmware/link/link.h"
#include "firmware/link/msg_mesh.h"
#include "tests/link/sim_tri.h"
#include "tests/target/check.h"

static struct link host;
static struct app dev;
static uint32_t now;
static uint64_t host_bytes; /* wire bytes the host sent */

/* What the host received. */
static struct msg_mesh_status st, list[MESH_STORE_SLOTS];
static unsigned got_status, got_result, got_list, nlist;
static struct msg_frame_result fr;
static struct msg_error err;
static unsigned got_error;

static void
host_drain(void)
{
    struct link_msg m;

    while (link_recv(&host, &m) > 0) {
        if (m.type == LINK_T_MESH_STATUS && msg_mesh_status_get(m.payload, m.len, &st) == 0) {
            got_status++;
        } else if (m.type == LINK_T_FRAME_RESULT && msg_frame_result_get(m.payload, m.len, &fr) == 0) {
            got_result++;
        } else if (m.type == LINK_T_MESH_LIST) {
            got_list++;
            for (nlist = 0; msg_mesh_list_get(m.payload, m.len, nlist, &list[nlist]) == 0; nlist++) {
            }
        }
        link_recv_done(&host);
    }
    if (link_events(&host) & LINK_EV_ERROR) {
        err = *link_last_error(&host);
        got_error++;
    }
}

/* Both sides, losslessly, for ms simulated milliseconds. */
static void
run_ms(unsigned ms)
{
    uint8_t w[LINK_MAX_WIRE + 4];
    int n;

    for (unsigned i = 0; i < ms; i++) {
        while ((n = link_tx(&host, now, w, sizeof(w))) > 0) {
            host_bytes += (uint64_t)n;
            app_rx(&dev, w, (size_t)n, now);
        }
        while ((n = app_tx(&dev, now, w, sizeof(w))) > 0) {
            link_rx(&host, w, (size_t)n, now);
        }
        host_drain();
        now += 1000;
    }
}

static void
connect(uint16_t seed)
{
    struct link_config hc;

    memset(&hc, 0, sizeof(hc));
    hc.role = LINK_ROLE_HOST;
    hc.rx_slots = 16;
    hc.byte_time_ns = 10850;
    hc.nonce_seed = seed;
    link_init(&host, &hc, now);
    link_connect(&host, now);
    run_ms(5);
}

/* One message, then the exchange. Time first moves on 100 ms: the device's ERROR replies pass a
 * token bucket of 10 a second (firmware/link/PROTOCOL.md section 4), and every refusal here
 * must be seen. */
static void
send(uint8_t type, const uint8_t *p, size_t len)
{
    run_ms(100);
    got_status = got_result = got_list = got_error = 0;
    memset(&err, 0, sizeof(err));
    if (link_send(&host, type, p, len) != 0) {
        fprintf(stderr, "link_send refused type 0x%02x\n", type);
    }
    run_ms(3);
}

/* ---- the test mesh: a grid facing the viewer ----------------------------------------------- */

#define GN    9 /* vertices a side */
#define NV    (GN * GN)
#define NT    ((GN - 1) * (GN - 1) * 2)
#define SPAN  (1 << 18)

struct upload {
    uint8_t bytes[NV * 18 + 4 + NT * 3 * 4 + NT * 2];
    struct msg_mesh_layout lay;
    struct msg_mesh_begin b;
};

/* Builds the grid's upload with 16- or 32-bit indices; bad_index puts index NV in triangle 5. */
static void
grid(struct upload *u, uint8_t mesh, uint8_t bits, int bad_index)
{
    int32_t(*pos)[3];
    int16_t(*nrm)[3];
    uint8_t *idx;
    uint16_t *mat;
    unsigned t = 0;

    memset(u, 0, sizeof(*u));
    (void)msg_mesh_layout(NV, NT, bits, MSG_MESH_F_MATERIALS, &u->lay);
    pos = (int32_t(*)[3])(void *)u->bytes;
    nrm = (int16_t(*)[3])(void *)(u->bytes + u->lay.nrm);
    idx = u->bytes + u->lay.idx;
    mat = (uint16_t *)(void *)(u->bytes + u->lay.mat);
    for (int j = 0; j < GN; j++) {
        for (int i = 0; i < GN; i++) {
            pos[j * GN + i][0] = (i - GN / 2) * SPAN;
            pos[j * GN + i][1] = (j - GN / 2) * SPAN;
            pos[j * GN + i][2] = (i * j) * (SPAN / 8);
            nrm[j * GN + i][2] = -16384;
        }
    }
    for (int j = 0; j + 1 < GN; j++) {
        for (int i = 0; i + 1 < GN; i++) {
            uint32_t a = (uint32_t)(j * GN + i), q[6] = {a, a + GN, a + 1, a + 1, a + GN, a + GN + 1};

            for (int k = 0; k < 6; k++) {
                uint32_t v = (bad_index && t == 5 && k % 3 == 1) ? NV : q[k];

                if (bits == 16) {
                    ((uint16_t *)(void *)idx)[t * 3 + (unsigned)(k % 3)] = (uint16_t)v;
                } else {
                    ((uint32_t *)(void *)idx)[t * 3 + (unsigned)(k % 3)] = v;
                }
                if (k % 3 == 2) {
                    mat[t] = (uint16_t)(t % 3);
                    t++;
                }
            }
        }
    }
    u->b.mesh = mesh;
    u->b.idx_bits = bits;
    u->b.flags = MSG_MESH_F_MATERIALS;
    u->b.nvert = NV;
    u->b.ntri = NT;
    u->b.key = crc32c(u->bytes, u->lay.total);
}

static void
begin(const struct msg_mesh_begin *b)
{
    uint8_t p[MSG_MESH_BEGIN_SIZE];

    send(LINK_T_MESH_BEGIN, p, (size_t)msg_mesh_begin_put(p, sizeof(p), b));
}

static void
chunk(uint8_t mesh, const struct upload *u, uint32_t off, uint32_t n)
{
    uint8_t p[LINK_MAX_PAYLOAD];

    send(LINK_T_MESH_DATA, p, (size_t)msg_mesh_data_put(p, sizeof(p), mesh, off, u->bytes + off, n));
}

/* Sends [from, to) of the upload in chunks of at most 200 bytes. */
static void
upload(const struct upload *u, uint32_t from, uint32_t to)
{
    while (from < to) {
        uint32_t n = to - from < 200 ? to - from : 200;

        chunk(u->b.mesh, u, from, n);
        from += n;
    }
}

static void
ref(uint8_t type, uint8_t mesh)
{
    uint8_t p[1];

    send(type, p, (size_t)msg_mesh_ref_put(p, sizeof(p), mesh));
}

/* The view: the grid 4 spans in front, focal 64 px (the sim's viewport is 4 x 1 px: the grid
 * reaches into the guard band). */
static void
view(struct msg_draw *d, uint32_t frame_id, uint8_t mesh)
{
    memset(d, 0, sizeof(*d));
    d->frame_id = frame_id;
    d->mesh = mesh;
    d->flags = MSG_BEGIN_CLEAR_COLOR | MSG_BEGIN_CLEAR_DEPTH | MSG_DRAW_F_RECORD_CRC;
    d->m[0][0] = d->m[1][1] = d->m[2][2] = 1 << 29; /* 0.5 */
    d->t[2] = 4 * SPAN;
    d->focal = 64u << 16;
    d->near = 16;
    d->far = 8 * SPAN;
}

static void
draw(const struct msg_draw *d)
{
    uint8_t p[MSG_DRAW_SIZE];

    send(LINK_T_DRAW, p, (size_t)msg_draw_put(p, sizeof(p), d));
}

/* The records a direct vx_draw of the same mesh and view emits: count and CRC. */
struct count {
    uint32_t n, crc;
};

static int
count_rec(void *ctx, const struct msg_tri *t)
{
    struct count *c = ctx;
    uint8_t rec[MSG_TRI_LIT_SIZE];
    int n = msg_tri_put(rec, sizeof(rec), t);

    c->crc = crc32c_update(c->crc, rec, (size_t)n);
    c->n++;
    return 0;
}

static struct count
expected(const struct upload *u, const struct msg_draw *d)
{
    static struct vx_vert slots[128];
    struct vx_mesh m = {.nvert = NV, .ntri = NT, .pos = (const int32_t(*)[3])(const void *)u->bytes,
                        .nrm = (const int16_t(*)[3])(const void *)(u->bytes + u->lay.nrm),
                        .idx = u->bytes + u->lay.idx, .idx_bits = u->b.idx_bits,
                        .material = (const uint16_t *)(const void *)(u->bytes + u->lay.mat)};
    struct vx_modelview mv;
    struct vx_projection pr = {d->focal, d->near, d->far, SIM_FB_W, SIM_FB_H};
    struct vx_view v;
    struct vx_cache c;
    struct count k = {0, CRC32C_INIT};
    uint32_t bad;

    memcpy(mv.m, d->m, sizeof(mv.m));
    memcpy(mv.t, d->t, sizeof(mv.t));
    if (vx_mesh_check(&m, &bad) != 0 || vx_cache_init(&c, slots, 128) != 0 ||
        vx_view_prepare(&v, &m, &mv, &pr) != 0 || vx_draw(&m, &v, &c, count_rec, &k, NULL) != 0) {
        k.n = UINT32_MAX;
    }
    k.crc ^= CRC32C_XOROUT;
    return k;
}

static struct upload up0, up1, bad;

/* The capability TLV and a first upload and frame. */
static void
test_upload_draw(void)
{
    const struct msg_hello_ack *c = link_peer_caps(&host);
    struct msg_draw d;
    struct count k;

    CHECK((c->features & MSG_FEAT_MESH) != 0 && c->mesh_slots == MESH_STORE_SLOTS &&
              c->mesh_arena == MESH_ARENA_BYTES && c->mesh_max_vert == MESH_ARENA_BYTES / 18u &&
              c->minor == 1,
          "HELLO_ACK: FEATURES MESH, TLV MESH (%u slots, %lu bytes, %lu vertices), minor %u",
          c->mesh_slots, (unsigned long)c->mesh_arena, (unsigned long)c->mesh_max_vert,
          c->minor);
    grid(&up0, 0, 16, 0);
    begin(&up0.b);
    CHECK(got_status == 1 && st.state == MSG_MESH_LOADING && st.received == 0 &&
              st.total == up0.lay.total,
          "MESH_BEGIN: MESH_STATUS LOADING, 0 of %lu bytes", (unsigned long)st.total);
    upload(&up0, 0, up0.lay.total);
    CHECK(got_status == 1 && st.state == MSG_MESH_READY && st.received == up0.lay.total,
          "the last MESH_DATA: MESH_STATUS READY");
    view(&d, 100, 0);
    draw(&d);
    k = expected(&up0, &d);
    CHECK(got_result == 1 && fr.frame_id == 100 && fr.status == MSG_FR_OK && k.n > 0 &&
              fr.tri_count == k.n && fr.tris_drawn == k.n && fr.stream_crc == k.crc,
          "DRAW: FRAME_RESULT ok, %lu records = a direct vx_draw's %lu, same CRC",
          (unsigned long)fr.tri_count, (unsigned long)k.n);
}

/* A refusal: the expected ERROR and, for DRAW, FRAME_RESULT(REJECTED). */
static int
refused(uint16_t code, uint32_t detail, const char *what)
{
    return CHECK(got_error >= 1 && err.code == code && err.detail == detail,
                 "%s: ERROR %u detail %lu (got %u detail %lu)", what, code,
                 (unsigned long)detail, err.code, (unsigned long)err.detail);
}

/* Mesh 0 is READY and draws as in test_upload_draw. */
static void
still_draws(const char *after, uint32_t frame_id)
{
    struct msg_draw d;
    struct count k;

    view(&d, frame_id, 0);
    k = expected(&up0, &d);
    draw(&d);
    CHECK(got_result == 1 && fr.status == MSG_FR_OK && fr.tri_count == k.n &&
              fr.stream_crc == k.crc,
          "  nothing lost after %s: mesh 0 draws the same records", after);
}

static void
test_refusals(void)
{
    struct msg_mesh_begin b;
    struct msg_draw d;
    uint8_t p[LINK_MAX_PAYLOAD];
    int n;

    b = up0.b;
    b.mesh = MESH_STORE_SLOTS;
    begin(&b);
    refused(LINK_E_MESH_UNKNOWN, MESH_STORE_SLOTS, "MESH_BEGIN of mesh id 8");
    b = up0.b;
    b.idx_bits = 8;
    b.mesh = 1;
    begin(&b);
    refused(LINK_E_BAD_PAYLOAD, 0, "MESH_BEGIN with 8-bit indices");
    b.idx_bits = 16;
    b.nvert = MESH_ARENA_BYTES / 18u + 1u;
    begin(&b);
    refused(LINK_E_MESH_LIMIT, MESH_ARENA_BYTES / 18u, "MESH_BEGIN over the vertex limit");
    b.nvert = MESH_ARENA_BYTES / 20u;
    b.ntri = MESH_ARENA_BYTES / 20u;
    begin(&b);
    CHECK(got_error == 1 && err.code == LINK_E_MESH_LIMIT && err.detail < MESH_ARENA_BYTES,
          "MESH_BEGIN over the arena's free bytes: MESH_LIMIT, detail = %lu bytes free",
          (unsigned long)err.detail);
    /* in place of mesh 0: refused, and mesh 0 stays */
    b.mesh = 0;
    begin(&b);
    refused(LINK_E_MESH_LIMIT, err.detail, "replacing mesh 0 by one too big");
    still_draws("a refused replacement", 200);

    /* chunks: to a free slot, out of order, overlapping, past the end, bad CRC */
    chunk(3, &up0, 0, 100);
    refused(LINK_E_MESH_UNKNOWN, 3, "MESH_DATA for a free slot");
    grid(&up1, 1, 32, 0);
    begin(&up1.b);
    upload(&up1, 0, 600);
    chunk(1, &up1, 800, 100);
    refused(LINK_E_MESH_CHUNK, 600, "MESH_DATA out of order (a gap)");
    chunk(1, &up1, 500, 150);
    refused(LINK_E_MESH_CHUNK, 600, "MESH_DATA overlapping what arrived");
    n = msg_mesh_data_put(p, sizeof(p), 1, 600, up1.bytes + 600, 100);
    p[MSG_MESH_DATA_HDR_SIZE + 7] ^= 0x40; /* the link's CRC is recomputed: only the chunk's fails */
    send(LINK_T_MESH_DATA, p, (size_t)n);
    refused(LINK_E_MESH_CHUNK, 600, "MESH_DATA whose bytes fail the chunk CRC");
    b = up1.b;
    draw((view(&d, 300, 1), &d));
    refused(LINK_E_MESH_INCOMPLETE, 600, "DRAW of a mesh still uploading");
    CHECK(got_result == 1 && fr.frame_id == 300 && fr.status == MSG_FR_REJECTED,
          "  and FRAME_RESULT(REJECTED) for its frame");
    ref(LINK_T_MESH_QUERY, 1);
    CHECK(got_status == 1 && st.state == MSG_MESH_LOADING && st.received == 600,
          "  the upload still stands at 600 bytes");
    upload(&up1, 600, up1.lay.total - 10);
    chunk(1, &up1, up1.lay.total - 10, 20);
    refused(LINK_E_MESH_CHUNK, up1.lay.total - 10, "MESH_DATA past the end of the upload");
    upload(&up1, up1.lay.total - 10, up1.lay.total);
    CHECK(got_status == 1 && st.state == MSG_MESH_READY, "  the right chunks complete it");
    chunk(1, &up1, up1.lay.total, 10);
    refused(LINK_E_MESH_CHUNK, up1.lay.total, "MESH_DATA after the mesh is complete");

    /* whole-mesh checks at the last chunk */
    grid(&bad, 2, 16, 1);
    begin(&bad.b);
    upload(&bad, 0, bad.lay.total);
    refused(LINK_E_MESH_INDEX, 5, "an index out of range (triangle 5)");
    CHECK(got_status == 1 && st.state == MSG_MESH_FREE, "  the refused mesh is freed");
    grid(&bad, 2, 16, 0);
    bad.b.key ^= 1;
    begin(&bad.b);
    upload(&bad, 0, bad.lay.total);
    refused(LINK_E_MESH_CHUNK, bad.lay.total, "a whole upload whose CRC is not the key");

    /* DRAW: unknown mesh, singular matrix, view past the range, bad projection, bad length */
    draw((view(&d, 301, 5), &d));
    refused(LINK_E_MESH_UNKNOWN, 5, "DRAW of a free mesh id");
    CHECK(got_result == 1 && fr.status == MSG_FR_REJECTED, "  FRAME_RESULT(REJECTED)");
    view(&d, 302, 0);
    d.m[2][0] = d.m[2][1] = d.m[2][2] = 0;
    draw(&d);
    refused(LINK_E_BAD_MATRIX, 302, "DRAW with a singular model-view");
    view(&d, 303, 0);
    d.t[2] = VX_VIEW_MAX;
    draw(&d);
    refused(LINK_E_BAD_MATRIX, 303, "DRAW putting the mesh's box past the view range");
    view(&d, 304, 0);
    d.near = d.far;
    draw(&d);
    refused(LINK_E_BAD_PROJECTION, 304, "DRAW with near = far");
    view(&d, 305, 0);
    d.focal = 0;
    draw(&d);
    refused(LINK_E_BAD_PROJECTION, 305, "DRAW with focal 0");
    n = msg_draw_put(p, sizeof(p), &d);
    send(LINK_T_DRAW, p, (size_t)n - 1);
    refused(LINK_E_BAD_PAYLOAD, 0, "DRAW one byte short");
    still_draws("every refusal", 400);
}

/* A re-handshake (a new session: the host restarted or the link was lost) mid-upload: the host
 * asks with the same MESH_BEGIN and continues from the offset the device reports. */
static void
test_resume(void)
{
    struct upload u;
    uint64_t before;
    struct count k;
    struct msg_draw d;

    grid(&u, 4, 16, 0);
    begin(&u.b);
    upload(&u, 0, 1000);
    connect(991); /* new session */
    CHECK(link_get_state(&host) == LINK_S_UP, "a new session mid-upload");
    before = host_bytes;
    begin(&u.b);
    CHECK(got_status == 1 && st.state == MSG_MESH_LOADING && st.received == 1000,
          "the same MESH_BEGIN again: the device stands at 1000 of %lu bytes",
          (unsigned long)st.total);
    upload(&u, st.received, u.lay.total);
    CHECK(got_status == 1 && st.state == MSG_MESH_READY &&
              host_bytes - before < (uint64_t)(u.lay.total - 1000) * 13u / 10u,
          "resumed, not restarted: %llu wire bytes for the remaining %lu",
          (unsigned long long)(host_bytes - before), (unsigned long)(u.lay.total - 1000));
    view(&d, 500, 4);
    k = expected(&u, &d);
    draw(&d);
    CHECK(fr.status == MSG_FR_OK && fr.stream_crc == k.crc, "the resumed mesh draws right");
    /* a new session between a DRAW and its result (the result lost): the DRAW again */
    before = dev.frames_done;
    draw(&d);
    CHECK(got_result == 1 && fr.frame_id == 500 && fr.stream_crc == k.crc &&
              dev.frames_done == before,
          "a repeated DRAW: the same FRAME_RESULT, not drawn again");
}

static void
test_manage(void)
{
    struct upload u;
    struct count k;
    struct msg_draw d;

    ref(LINK_T_MESH_QUERY, MSG_MESH_ALL);
    CHECK(got_list == 1 && nlist == 3 && list[0].mesh == 0 && list[1].mesh == 1 &&
              list[2].mesh == 4 && list[2].state == MSG_MESH_READY,
          "MESH_QUERY(all): MESH_LIST of meshes 0, 1, 4 (%u entries)", nlist);
    ref(LINK_T_MESH_FREE, 0); /* the lowest in the arena: 1 and 4 move down */
    CHECK(got_status == 1 && st.state == MSG_MESH_FREE, "MESH_FREE: mesh 0 free");
    view(&d, 600, 4);
    k = expected(&up0, &d);
    draw(&d);
    CHECK(fr.status == MSG_FR_OK && fr.stream_crc == k.crc,
          "mesh 4 moved down in the arena and draws the same");
    grid(&u, 4, 32, 0);
    begin(&u.b);
    CHECK(got_status == 1 && st.state == MSG_MESH_LOADING && st.received == 0,
          "MESH_BEGIN of another mesh (32-bit indices) under id 4: replaced, from 0");
    upload(&u, 0, u.lay.total);
    view(&d, 601, 4);
    draw(&d);
    CHECK(fr.status == MSG_FR_OK && fr.stream_crc == k.crc,
          "the replacement (same grid, 32-bit indices) draws the same records");
    ref(LINK_T_MESH_FREE, 0);
    CHECK(got_status == 1 && got_error == 0, "freeing a free mesh: not an error");
    ref(LINK_T_MESH_FREE, 200);
    refused(LINK_E_MESH_UNKNOWN, MESH_STORE_SLOTS, "MESH_FREE of id 200");
}

int
main(void)
{
    struct app_config ac;

    memset(&ac, 0, sizeof(ac));
    ac.boot_id = 0x1234;
    ac.byte_time_ns = 10850;
    ac.rx_slots = 8;
    app_init(&dev, &ac, now);
    connect(77);
    if (!CHECK(link_get_state(&host) == LINK_S_UP, "handshake")) {
        return check_done();
    }
    test_upload_draw();
    test_refusals();
    test_resume();
    test_manage();
    return check_done();
}
