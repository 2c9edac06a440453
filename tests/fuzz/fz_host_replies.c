/*
 * tests/fuzz/fz_host_replies.c - harness "host_replies": the host tool's side of a session
 * under a hostile device. CRC-correct device frames (FRAME_RESULT, READBACK_DATA, STATUS,
 * HELLO_ACK with its capability TLVs, ANNOUNCE, ERROR, ACK/SACK, PING/PONG, RESET) and raw
 * bytes go to a HOST endpoint in a session, which re-handshakes on resets as tristream's
 * session does; every delivered message goes through the host's decoders and the payload
 * oracle of lib_msg.c, and a READBACK_DATA chunk is copied into a framebuffer exactly as
 * host-tools/tristream/session.c does, against the length FRAME_RESULT announced.
 */
#include <string.h>

#include "tests/fuzz/fuzz.h"
#include "tests/fuzz/lib_msg.h"
#include "tests/fuzz/lib_script.h"

static const uint8_t rx_types[] = {LINK_T_FRAME_RESULT, LINK_T_READBACK_DATA, LINK_T_STATUS};
static const uint8_t tx_types[] = {LINK_T_SET_STATE, LINK_T_BEGIN_FRAME, LINK_T_TRI_BATCH,
                                   LINK_T_END_FRAME, LINK_T_READBACK_REQ, LINK_T_STATUS_REQ};

/* The readback target, sized by the last FRAME_RESULT like session.c (64 KiB cap here). */
static uint8_t fb[64 * 1024];
static size_t rb_len, rb_got;

static void
app_reset(void)
{
    rb_len = rb_got = 0;
}

static void
app(struct link *l, const struct link_msg *m, uint32_t now)
{
    int r = fz_msg_check(m->type, m->payload, m->len);
    const struct msg_hello_ack *caps = link_peer_caps(l);

    (void)now;
    FZ_CHECK(r >= 0, "host delivered type %02x", m->type);
    if (m->type == LINK_T_FRAME_RESULT && r == 1) {
        struct msg_frame_result fr;
        size_t len;

        FZ_CHECK(msg_frame_result_get(m->payload, m->len, &fr) == 0, "FRAME_RESULT");
        len = (size_t)fr.fb_w * fr.fb_h * caps->fb_bpp;
        if (len <= sizeof(fb)) {
            rb_len = len;
            rb_got = 0;
        }
    } else if (m->type == LINK_T_READBACK_DATA && r == 1) {
        struct msg_readback_data d;

        FZ_CHECK(msg_readback_data_get(m->payload, m->len, &d) == 0, "READBACK_DATA");
        if (d.offset == rb_got && d.n <= rb_len - rb_got) {
            memcpy(fb + rb_got, d.data, d.n);
            rb_got += d.n;
        }
    }
}

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static const struct fz_script s = {
        .target_role = LINK_ROLE_HOST,
        .rx_types = rx_types, .n_rx_types = sizeof(rx_types),
        .tx_types = tx_types, .n_tx_types = sizeof(tx_types),
        .app = app, .app_reset = app_reset,
    };

    fz_script_run(&s, data, size);
    return 0;
}
