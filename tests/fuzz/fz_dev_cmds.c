/*
 * tests/fuzz/fz_dev_cmds.c - harness "dev_cmds": the firmware's side of a session under a
 * hostile host. CRC-correct frames (the CRC is recomputed after mutation, so the fuzzer reaches
 * the header, window and payload parsers) and raw bytes go to a DEVICE endpoint in a session;
 * every message it delivers goes to the device's command decoders (SET_STATE TLVs,
 * BEGIN_FRAME, TRI_BATCH records, END_FRAME, READBACK_REQ, STATUS_REQ) and the payload oracle
 * of lib_msg.c. Script format: lib_script.c. Oracles: ASan/UBSan, fz_link_check after every
 * operation, fz_msg_check on every delivered message, only device-bound types delivered.
 */
#include "tests/fuzz/fuzz.h"
#include "tests/fuzz/lib_msg.h"
#include "tests/fuzz/lib_script.h"

static const uint8_t rx_types[] = {LINK_T_SET_STATE, LINK_T_BEGIN_FRAME, LINK_T_TRI_BATCH,
                                   LINK_T_END_FRAME, LINK_T_READBACK_REQ, LINK_T_STATUS_REQ};
static const uint8_t tx_types[] = {LINK_T_FRAME_RESULT, LINK_T_READBACK_DATA, LINK_T_STATUS};

static void
app(struct link *l, const struct link_msg *m, uint32_t now)
{
    int r = fz_msg_check(m->type, m->payload, m->len);

    (void)l;
    (void)now;
    FZ_CHECK(m->type == LINK_T_STATUS_REQ ? r == -1 : r >= 0,
             "device delivered type %02x (decoder %d)", m->type, r);
}

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static const struct fz_script s = {
        .target_role = LINK_ROLE_DEVICE,
        .rx_types = rx_types, .n_rx_types = sizeof(rx_types),
        .tx_types = tx_types, .n_tx_types = sizeof(tx_types),
        .app = app,
    };

    fz_script_run(&s, data, size);
    return 0;
}
