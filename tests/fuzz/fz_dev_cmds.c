/*
 * tests/fuzz/fz_dev_cmds.c - harness "dev_cmds": the firmware's command handler under a hostile
 * host. The real firmware application (firmware/app: app.c's command handling and idempotency
 * rules, scene.c's SET_STATE validation, frame.c rendering through firmware/shade and
 * firmware/setup into the rasterizer model behind the host MMIO seam) runs exactly as
 * firmware/main.c drives it (app_rx / app_tx), and receives CRC-correct frames (the CRC is
 * recomputed after mutation, so the fuzzer reaches the header, window and payload parsers:
 * SET_STATE TLVs, BEGIN_FRAME, TRI_BATCH records, END_FRAME, READBACK_REQ, STATUS_REQ) and
 * raw bytes, per the script of lib_script.c. Oracles: ASan/UBSan (every buffer of the app, the
 * scene, the shading and the model), the endpoint invariants after every operation, the
 * payload oracle of lib_msg.c on every frame the device's link accepts, and bounded work per
 * input (libFuzzer -timeout).
 */
#include <string.h>

#include "firmware/app/app.h"
#include "firmware/app/frame.h"
#include "tests/fuzz/fuzz.h"
#include "tests/fuzz/lib_msg.h"
#include "tests/fuzz/lib_script.h"

static const uint8_t rx_types[] = {LINK_T_SET_STATE, LINK_T_BEGIN_FRAME, LINK_T_TRI_BATCH,
                                   LINK_T_END_FRAME, LINK_T_READBACK_REQ, LINK_T_STATUS_REQ};
static const uint8_t tx_types[] = {LINK_T_FRAME_RESULT, LINK_T_READBACK_DATA, LINK_T_STATUS};

static struct app app;
static const uint32_t rates[] = {115200, 921600, 3000000}; /* CONFIG is handled (v1.1) */

/* Every frame the device's link accepts (CRC and header sound): its payload decoders. */
static void
on_frame(void *ctx, const uint8_t *f, size_t n)
{
    struct link_hdr h;

    (void)ctx;
    wire_hdr_get(f, &h);
    (void)fz_msg_check(h.type, f + LINK_HDR_SIZE, n - LINK_OVERHEAD);
}

static struct link *
ep_init(uint32_t now)
{
    struct app_config cfg;
    uint32_t id = 0, version = 0;

    memset(&cfg, 0, sizeof(cfg));
    (void)frame_init(&id, &version);
    cfg.boot_id = 0x5eed;
    cfg.rx_slots = 16;
    cfg.board = 1;
    cfg.fw_id = "fuzz";
    cfg.rast_id = id;
    cfg.rast_version = version;
    cfg.on_frame = on_frame;
    cfg.baud = 115200;
    cfg.rates = rates;
    cfg.n_rates = 3;
    app_init(&app, &cfg, now);
    return &app.link;
}

static void
ep_rx(const uint8_t *b, size_t n, uint32_t now)
{
    app_rx(&app, b, n, now);
}

/* As firmware/main.c: once nothing is left to send, a due rate is programmed. */
static int
ep_tx(uint32_t now, uint8_t *out, size_t cap)
{
    int n = app_tx(&app, now, out, cap);
    uint32_t rate = n == 0 ? baud_dev_due(&app.baud, &app.link, now) : 0;

    if (rate != 0) {
        baud_dev_switched(&app.baud, &app.link, rate, now);
    }
    return n;
}

int
LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static const struct fz_script s = {
        .target_role = LINK_ROLE_DEVICE,
        .rx_types = rx_types, .n_rx_types = sizeof(rx_types),
        .tx_types = tx_types, .n_tx_types = sizeof(tx_types),
        .ep_init = ep_init, .ep_rx = ep_rx, .ep_tx = ep_tx,
    };

    fz_script_run(&s, data, size);
    return 0;
}
