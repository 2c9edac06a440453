/*
 * tests/fuzz/lib_msg.c - the payload oracle shared by the device and host harnesses: decodes a
 * payload of a given frame type with the firmware/link/msg.h decoder the receiving side uses,
 * and checks what a successful decode promises:
 *   - lengths are exact (fixed layouts) or every TLV lies inside the payload;
 *   - counts and pointers stay inside the payload (TRI_BATCH records, READBACK_DATA bytes);
 *   - decode and encode agree: put(get(p)) decodes again to a value that encodes to the same
 *     bytes (idempotence), so no field is silently mangled or read from outside its place.
 * Returns 1 when the payload decoded, 0 when the decoder rejected it, -1 for a type without a
 * payload decoder.
 */
#include <string.h>

#include "firmware/link/baud.h"
#include "firmware/link/msg.h"
#include "firmware/link/msg_rle.h"
#include "firmware/link/msg_mesh.h"
#include "tests/fuzz/fuzz.h"
#include "tests/fuzz/lib_msg.h"

/* get -> put -> get -> put; both encodings must be equal. */
#define ROUNDTRIP(T, get, put, p, len)                                                          \
    do {                                                                                        \
        T a_, b_;                                                                               \
        uint8_t e1_[LINK_MAX_PAYLOAD], e2_[LINK_MAX_PAYLOAD];                                   \
        int n1_, n2_;                                                                           \
        memset(&a_, 0, sizeof(a_));                                                             \
        memset(&b_, 0, sizeof(b_));                                                             \
        if (get(p, len, &a_) != 0) {                                                            \
            return 0;                                                                           \
        }                                                                                       \
        n1_ = put(e1_, sizeof(e1_), &a_);                                                       \
        FZ_CHECK(n1_ >= 0 && (size_t)n1_ <= LINK_MAX_PAYLOAD, #put " returned %d", n1_);        \
        FZ_CHECK(get(e1_, (size_t)n1_, &b_) == 0, #get " rejects what " #put " wrote");          \
        n2_ = put(e2_, sizeof(e2_), &b_);                                                       \
        FZ_CHECK(n2_ == n1_ && memcmp(e1_, e2_, (size_t)n1_) == 0, #put " not idempotent");     \
        return 1;                                                                               \
    } while (0)

static int
check_state(const uint8_t *p, size_t len)
{
    struct msg_state_item it, it2;
    uint8_t e[LINK_MAX_PAYLOAD], e2[LINK_MAX_PAYLOAD];
    size_t off = 0, prev, elen = 0, e2len = 0, off2 = 0;
    int r, items = 0;

    while ((prev = off, r = msg_state_next(p, len, &off, &it)) > 0) {
        FZ_CHECK(off > prev && off <= len, "TLV iterator moved from %zu to %zu of %zu", prev,
                 off, len);
        FZ_CHECK(++items <= (int)(len / 2), "%d items in %zu bytes", items, len);
        if (it.type >= MSG_ST_LIGHT && it.type <= MSG_ST_CLEAR) {
            FZ_CHECK(msg_state_append(e, sizeof(e), &elen, &it) >= 0,
                     "cannot re-encode state item %u", it.type);
        }
    }
    if (r < 0) {
        return 0;
    }
    FZ_CHECK(off == len, "iterator ended at %zu of %zu", off, len);
    while ((r = msg_state_next(e, elen, &off2, &it2)) > 0) {
        FZ_CHECK(msg_state_append(e2, sizeof(e2), &e2len, &it2) >= 0, "re-append failed");
    }
    FZ_CHECK(r == 0 && e2len == elen && memcmp(e, e2, elen) == 0,
             "SET_STATE re-encoding is not idempotent");
    return 1;
}

static int
check_tri_batch(const uint8_t *p, size_t len)
{
    struct msg_tri_batch b;
    size_t sz;

    if (msg_tri_batch_get(p, len, &b) != 0) {
        return 0;
    }
    sz = msg_tri_size(b.format);
    FZ_CHECK(sz != 0 && len == MSG_TRI_BATCH_HDR + (size_t)b.count * sz,
             "TRI_BATCH count %u format %u accepted in %zu bytes", b.count, b.format, len);
    FZ_CHECK(b.records == p + MSG_TRI_BATCH_HDR, "records do not follow the batch header");
    for (unsigned i = 0; i < b.count; i++) {
        struct msg_tri t, t2;
        uint8_t e1[MSG_TRI_LIT_SIZE], e2[MSG_TRI_LIT_SIZE];
        struct msg_tri_batch one = {.count = 1, .format = b.format, .records = e1};

        memset(&t, 0, sizeof(t));
        msg_tri_get(&b, i, &t);
        FZ_CHECK(t.format == b.format, "record %u has format %u in a format %u batch", i,
                 t.format, b.format);
        FZ_CHECK(msg_tri_put(e1, sizeof(e1), &t) == (int)sz, "record %u does not re-encode", i);
        memset(&t2, 0, sizeof(t2));
        msg_tri_get(&one, 0, &t2);
        FZ_CHECK(msg_tri_put(e2, sizeof(e2), &t2) == (int)sz && memcmp(e1, e2, sz) == 0,
                 "record %u re-encoding is not idempotent", i);
    }
    return 1;
}

static int
check_readback_data(const uint8_t *p, size_t len)
{
    struct msg_readback_data d;

    if (msg_readback_data_get(p, len, &d) != 0) {
        return 0;
    }
    FZ_CHECK(len >= MSG_READBACK_HDR && d.n == len - MSG_READBACK_HDR && d.n <= MSG_READBACK_CHUNK &&
                 d.data == p + MSG_READBACK_HDR,
             "READBACK_DATA of %zu bytes claims %u data bytes", len, d.n);
    return 1;
}

static int
check_rle_data(const uint8_t *p, size_t len)
{
    struct msg_rle_data d;

    if (msg_rle_data_get(p, len, &d) != 0) {
        return 0;
    }
    FZ_CHECK(len >= MSG_RLE_HDR && d.n == len - MSG_RLE_HDR && d.n <= MSG_RLE_CHUNK &&
                 d.data == p + MSG_RLE_HDR,
             "READBACK_RLE_DATA of %zu bytes claims %u code bytes", len, d.n);
    return 1;
}

static int
check_status(const uint8_t *p, size_t len)
{
    size_t off = 0, prev;
    uint8_t id;
    uint32_t v;
    int r, n = 0;

    while ((prev = off, r = msg_status_next(p, len, &off, &id, &v)) > 0) {
        FZ_CHECK(off > prev && off <= len, "STATUS iterator moved from %zu to %zu of %zu", prev,
                 off, len);
        FZ_CHECK(++n <= (int)(len / 2), "%d counters in %zu bytes", n, len);
    }
    return r == 0;
}

static int
check_hello_ack(const uint8_t *p, size_t len)
{
    struct msg_hello_ack a;

    memset(&a, 0, sizeof(a));
    if (msg_hello_ack_get(p, len, &a) != 0) {
        return 0;
    }
    FZ_CHECK(memchr(a.fw_id, 0, sizeof(a.fw_id)) != NULL, "firmware id not NUL-terminated");
    ROUNDTRIP(struct msg_hello_ack, msg_hello_ack_get, msg_hello_ack_put, p, len);
}

/* CONFIG (v1.1): one u32; the encoder takes the value, not a struct. */
static int
check_config(const uint8_t *p, size_t len)
{
    uint8_t e[MSG_CONFIG_SIZE];
    uint32_t a = 0, b = 0;

    if (baud_config_get(p, len, &a) != 0) {
        return 0;
    }
    FZ_CHECK(baud_config_put(e, sizeof(e), a) == (int)MSG_CONFIG_SIZE &&
                 baud_config_get(e, sizeof(e), &b) == 0 && a == b,
             "CONFIG does not round-trip");
    return 1;
}

/* MESH_DATA: the encoder recomputes the chunk CRC, so the round trip compares the rest. */
static int
check_mesh_data(const uint8_t *p, size_t len)
{
    struct msg_mesh_data a, b;
    uint8_t e[LINK_MAX_PAYLOAD];
    int n;

    if (msg_mesh_data_get(p, len, &a) != 0) {
        return 0;
    }
    FZ_CHECK(a.data == p + MSG_MESH_DATA_HDR_SIZE && a.n == len - MSG_MESH_DATA_HDR_SIZE,
             "MESH_DATA's chunk is the payload's tail");
    n = msg_mesh_data_put(e, sizeof(e), a.mesh, a.offset, a.data, a.n);
    FZ_CHECK(n == (int)len && msg_mesh_data_get(e, (size_t)n, &b) == 0 && b.mesh == a.mesh &&
                 b.offset == a.offset && b.n == a.n && memcmp(b.data, a.data, a.n) == 0,
             "MESH_DATA round trip");
    return 1;
}

/* MESH_QUERY / MESH_FREE: one byte. */
static int
check_mesh_ref(const uint8_t *p, size_t len)
{
    uint8_t id, e[4];

    if (msg_mesh_ref_get(p, len, &id) != 0) {
        return 0;
    }
    FZ_CHECK(msg_mesh_ref_put(e, sizeof(e), id) == 1 && e[0] == p[0], "MESH_REF round trip");
    return 1;
}

/* MESH_LIST: whole MESH_STATUS records, each decoded and encoded back to its bytes. */
static int
check_mesh_list(const uint8_t *p, size_t len)
{
    struct msg_mesh_status st;
    uint8_t e[MSG_MESH_STATUS_SIZE];
    unsigned i;

    if (len % MSG_MESH_STATUS_SIZE != 0) {
        FZ_CHECK(msg_mesh_list_get(p, len, 0, &st) != 0, "MESH_LIST of a partial record");
        return 0;
    }
    for (i = 0; msg_mesh_list_get(p, len, i, &st) == 0; i++) {
        FZ_CHECK(msg_mesh_status_put(e, sizeof(e), &st) == (int)MSG_MESH_STATUS_SIZE &&
                     memcmp(e, p + i * MSG_MESH_STATUS_SIZE, sizeof(e)) == 0,
                 "MESH_LIST record %u round trip", i);
    }
    FZ_CHECK(i == len / MSG_MESH_STATUS_SIZE, "MESH_LIST: %u of %zu records", i,
             len / MSG_MESH_STATUS_SIZE);
    return 1;
}

int
fz_msg_check(uint8_t type, const uint8_t *p, size_t len)
{
    switch (type) {
    case LINK_T_ANNOUNCE:
        ROUNDTRIP(struct msg_announce, msg_announce_get, msg_announce_put, p, len);
    case LINK_T_HELLO:
        ROUNDTRIP(struct msg_hello, msg_hello_get, msg_hello_put, p, len);
    case LINK_T_HELLO_ACK:
        return check_hello_ack(p, len);
    case LINK_T_PING:
    case LINK_T_PONG:
        ROUNDTRIP(struct msg_ping, msg_ping_get, msg_ping_put, p, len);
    case LINK_T_ACK:
        ROUNDTRIP(struct msg_ack, msg_ack_get, msg_ack_put, p, len);
    case LINK_T_ERROR:
        ROUNDTRIP(struct msg_error, msg_error_get, msg_error_put, p, len);
    case LINK_T_STATUS:
        return check_status(p, len);
    case LINK_T_BEGIN_FRAME:
        ROUNDTRIP(struct msg_begin_frame, msg_begin_frame_get, msg_begin_frame_put, p, len);
    case LINK_T_TRI_BATCH:
        return check_tri_batch(p, len);
    case LINK_T_SET_STATE:
        return check_state(p, len);
    case LINK_T_END_FRAME:
        ROUNDTRIP(struct msg_end_frame, msg_end_frame_get, msg_end_frame_put, p, len);
    case LINK_T_FRAME_RESULT:
        ROUNDTRIP(struct msg_frame_result, msg_frame_result_get, msg_frame_result_put, p, len);
    case LINK_T_READBACK_REQ:
        ROUNDTRIP(struct msg_readback_req, msg_readback_req_get, msg_readback_req_put, p, len);
    case LINK_T_READBACK_DATA:
        return check_readback_data(p, len);
    case LINK_T_READBACK_RLE_REQ:
        ROUNDTRIP(struct msg_rle_req, msg_rle_req_get, msg_rle_req_put, p, len);
    case LINK_T_READBACK_REGION:
        ROUNDTRIP(struct msg_rle_region, msg_rle_region_get, msg_rle_region_put, p, len);
    case LINK_T_READBACK_RLE_DATA:
        return check_rle_data(p, len);
    case LINK_T_READBACK_RLE_END:
        ROUNDTRIP(struct msg_rle_end, msg_rle_end_get, msg_rle_end_put, p, len);
    case LINK_T_CONFIG:
        return check_config(p, len);
    case LINK_T_CONFIG_ACK:
        ROUNDTRIP(struct baud_config_ack, baud_config_ack_get, baud_config_ack_put, p, len);
    case LINK_T_MESH_BEGIN:
        ROUNDTRIP(struct msg_mesh_begin, msg_mesh_begin_get, msg_mesh_begin_put, p, len);
    case LINK_T_MESH_DATA:
        return check_mesh_data(p, len);
    case LINK_T_MESH_QUERY:
    case LINK_T_MESH_FREE:
        return check_mesh_ref(p, len);
    case LINK_T_DRAW:
        ROUNDTRIP(struct msg_draw, msg_draw_get, msg_draw_put, p, len);
    case LINK_T_MESH_STATUS:
        ROUNDTRIP(struct msg_mesh_status, msg_mesh_status_get, msg_mesh_status_put, p, len);
    case LINK_T_MESH_LIST:
        return check_mesh_list(p, len);
    default:
        return -1;
    }
}
