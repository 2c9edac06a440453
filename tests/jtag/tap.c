/*
 * tests/jtag/tap.c: the IEEE 1149.1 TAP state machine and the two FPGA TAP flavours (tap.h).
 */
#include "tests/jtag/tap.h"

#include <stdlib.h>
#include <string.h>

/* TAP controller states (IEEE 1149.1 figure 6-1). */
enum {
    TLR, RTI, SELECT_DR, CAPTURE_DR, SHIFT_DR, EXIT1_DR, PAUSE_DR, EXIT2_DR, UPDATE_DR,
    SELECT_IR, CAPTURE_IR, SHIFT_IR, EXIT1_IR, PAUSE_IR, EXIT2_IR, UPDATE_IR,
};

/* next[state][tms] */
static const unsigned char next_state[16][2] = {
    [TLR] = {RTI, TLR},
    [RTI] = {RTI, SELECT_DR},
    [SELECT_DR] = {CAPTURE_DR, SELECT_IR},
    [CAPTURE_DR] = {SHIFT_DR, EXIT1_DR},
    [SHIFT_DR] = {SHIFT_DR, EXIT1_DR},
    [EXIT1_DR] = {PAUSE_DR, UPDATE_DR},
    [PAUSE_DR] = {PAUSE_DR, EXIT2_DR},
    [EXIT2_DR] = {SHIFT_DR, UPDATE_DR},
    [UPDATE_DR] = {RTI, SELECT_DR},
    [SELECT_IR] = {CAPTURE_IR, TLR},
    [CAPTURE_IR] = {SHIFT_IR, EXIT1_IR},
    [SHIFT_IR] = {SHIFT_IR, EXIT1_IR},
    [EXIT1_IR] = {PAUSE_IR, UPDATE_IR},
    [PAUSE_IR] = {PAUSE_IR, EXIT2_IR},
    [EXIT2_IR] = {SHIFT_IR, UPDATE_IR},
    [UPDATE_IR] = {RTI, SELECT_DR},
};

/* IR values. The IR captures ...01 (1149.1 requires the two low bits to be 01). */
#define IR_CAPTURE   0x01u
#define XC7_IDCODE   0x09u
#define XC7_USER4    0x23u
#define XC7_CFG_IN   0x05u
#define XC7_JPROGRAM 0x0bu
#define XC7_JSTART   0x0cu
#define XC7_INIT_COMPLETE 0x10u /* IR capture bits (UG470 table 10-3) */
#define XC7_DONE     0x20u
#define ECP5_IDCODE  0xe0u
#define ECP5_ER1     0x32u
#define ECP5_ER2     0x38u
/* The DTM's own instructions, as tunneled through USER4 (debug spec 6.1.2). */
#define DTM_IR_LEN   5u
#define DTM_IDCODE   0x01u
#define DTM_DTMCS    0x10u
#define DTM_DMI      0x11u
#define DTM_IDCODE_VALUE 0x10000913u /* an arbitrary JEDEC-shaped id for the nested DTM */

#define TUN_HEADER 8u /* 1 select bit + 7 width bits */

static enum dr_kind
dr_for_ir(const struct tap *tap)
{
    if (tap->cfg.kind == TAP_XC7) {
        if (tap->ir == XC7_IDCODE) {
            return DR_IDCODE;
        }
        if (tap->ir == XC7_USER4 && !tap->cfg.no_dm) {
            return DR_TUNNEL;
        }
        if (tap->ir == XC7_CFG_IN) {
            return DR_CFG_IN;
        }
    } else {
        if (tap->ir == ECP5_IDCODE) {
            return DR_IDCODE;
        }
        if (tap->ir == ECP5_ER1 && !tap->cfg.no_dm) {
            return DR_DTMCS;
        }
        if (tap->ir == ECP5_ER2 && !tap->cfg.no_dm) {
            return DR_DMI;
        }
    }
    return DR_BYPASS;
}

void
tap_reset(struct tap *tap)
{
    tap->state = TLR;
    /* 1149.1: Test-Logic-Reset selects IDCODE (the FPGA has one). */
    tap->ir = tap->cfg.kind == TAP_XC7 ? XC7_IDCODE : ECP5_IDCODE;
}

int
tap_init(struct tap *tap, const struct tap_config *cfg, struct dm *dm)
{
    memset(tap, 0, sizeof(*tap));
    tap->cfg = *cfg;
    tap->dm = dm;
    tap->irlen = cfg->kind == TAP_XC7 ? 6u : 8u;
    tap->nested_ir = DTM_IDCODE;
    if (cfg->kind == TAP_XC7) {
        tap->cfg_stream = calloc(1, TAP_CFG_MAX);
        if (!tap->cfg_stream) {
            return -1;
        }
    }
    tap_reset(tap);
    return 0;
}

void
tap_free(struct tap *tap)
{
    free(tap->cfg_stream);
    tap->cfg_stream = NULL;
}

/* --- the BSCAN tunnel ----------------------------------------------------------------------- */

static uint64_t
tun_field(const struct tap *tap, unsigned from, unsigned n)
{
    uint64_t v = 0;

    for (unsigned i = 0; i < n && i < 64; i++) {
        v |= (uint64_t)tap->tun_bits[from + i] << i;
    }
    return v;
}

static unsigned
nested_dr_len(uint32_t ir)
{
    return ir == DTM_DMI ? dtm_dmi_width() : ir == DTM_DTMCS || ir == DTM_IDCODE ? 32u : 1u;
}

static void
tun_header_done(struct tap *tap)
{
    tap->tun_is_dr = tap->tun_bits[0] != 0;
    tap->tun_width = (unsigned)tun_field(tap, 1, 7);
    if (!tap->tun_is_dr) {
        tap->nested_cap = IR_CAPTURE;
    } else if (tap->nested_ir == DTM_DTMCS) {
        tap->nested_cap = dtm_dtmcs_capture(tap->dm);
    } else if (tap->nested_ir == DTM_DMI) {
        tap->nested_cap = dtm_dmi_capture(tap->dm);
    } else if (tap->nested_ir == DTM_IDCODE) {
        tap->nested_cap = DTM_IDCODE_VALUE;
    } else {
        tap->nested_cap = 0;
    }
}

static void
tun_update(struct tap *tap)
{
    unsigned w = tap->tun_width;

    if (tap->tun_n < TUN_HEADER + w) {
        return; /* a short scan (e.g. the chain check's bypass test) changes nothing */
    }
    uint64_t v = tun_field(tap, TUN_HEADER, w);
    if (!tap->tun_is_dr) {
        if (w == DTM_IR_LEN) {
            tap->nested_ir = (uint32_t)v;
        }
        return;
    }
    if (w != nested_dr_len(tap->nested_ir)) {
        return; /* a DR scan of the wrong length leaves the nested register alone */
    }
    if (tap->nested_ir == DTM_DTMCS) {
        dtm_dtmcs_update(tap->dm, (uint32_t)v);
    } else if (tap->nested_ir == DTM_DMI) {
        dtm_dmi_update(tap->dm, v);
    }
}

/* --- configuration (XC7) -------------------------------------------------------------------- */

static uint32_t
ir_capture(const struct tap *tap)
{
    if (tap->cfg.kind != TAP_XC7) {
        return IR_CAPTURE;
    }
    /* The configuration memory is always cleared in a model: INIT_COMPLETE is high. */
    return IR_CAPTURE | XC7_INIT_COMPLETE | (tap->done ? XC7_DONE : 0u);
}

static void
ir_update(struct tap *tap)
{
    tap->ir = tap->ir_sr;
    tap->scans_ir++;
    if (tap->cfg.kind != TAP_XC7) {
        return;
    }
    if (tap->ir == XC7_JPROGRAM) {
        tap->jprograms++;
        tap->cfg_bits = 0;
        tap->done = false;
    } else if (tap->ir == XC7_JSTART && tap->cfg_bits > 0) {
        tap->done = true;
    }
}

/* UG470: the stream's bytes enter MSB first. */
static void
cfg_shift(struct tap *tap, int tdi)
{
    if (tap->cfg_bits < 8ull * TAP_CFG_MAX) {
        uint8_t *b = &tap->cfg_stream[tap->cfg_bits / 8];
        unsigned bit = 7u - (unsigned)(tap->cfg_bits % 8);
        *b = (uint8_t)((*b & ~(1u << bit)) | ((unsigned)(tdi & 1) << bit));
    }
    tap->cfg_bits++;
}

/* --- DR and IR actions ---------------------------------------------------------------------- */

static void
dr_capture(struct tap *tap)
{
    tap->dr = dr_for_ir(tap);
    switch (tap->dr) {
    case DR_IDCODE:
        tap->dr_sr = tap->cfg.idcode;
        tap->dr_len = 32;
        break;
    case DR_DTMCS:
        tap->dr_sr = dtm_dtmcs_capture(tap->dm);
        tap->dr_len = 32;
        break;
    case DR_DMI:
        tap->dr_sr = dtm_dmi_capture(tap->dm);
        tap->dr_len = dtm_dmi_width();
        break;
    case DR_TUNNEL:
        tap->tun_n = 0;
        tap->tun_width = 0;
        break;
    case DR_CFG_IN:
    case DR_BYPASS:
    default:
        tap->dr_sr = 0;
        tap->dr_len = 1;
        break;
    }
}

static void
dr_shift(struct tap *tap, int tdi)
{
    if (tap->dr == DR_TUNNEL) {
        if (tap->tun_n < TUNNEL_MAX_BITS) {
            tap->tun_bits[tap->tun_n] = (uint8_t)tdi;
        }
        tap->tun_n++;
        if (tap->tun_n == TUN_HEADER) {
            tun_header_done(tap);
        }
        return;
    }
    if (tap->dr == DR_CFG_IN) {
        cfg_shift(tap, tdi);
    }
    tap->dr_sr = (tap->dr_sr >> 1) | ((uint64_t)(tdi & 1) << (tap->dr_len - 1));
}

static void
dr_update(struct tap *tap)
{
    tap->scans_dr++;
    switch (tap->dr) {
    case DR_DTMCS:
        dtm_dtmcs_update(tap->dm, (uint32_t)tap->dr_sr);
        break;
    case DR_DMI:
        dtm_dmi_update(tap->dm, tap->dr_sr);
        break;
    case DR_TUNNEL:
        tun_update(tap);
        break;
    default:
        break;
    }
}

void
tap_clock(struct tap *tap, int tms, int tdi)
{
    switch (tap->state) {
    case CAPTURE_DR:
        dr_capture(tap);
        break;
    case SHIFT_DR:
        dr_shift(tap, tdi);
        break;
    case CAPTURE_IR:
        tap->ir_sr = ir_capture(tap);
        break;
    case SHIFT_IR:
        tap->ir_sr = (tap->ir_sr >> 1) | ((uint32_t)(tdi & 1) << (tap->irlen - 1));
        break;
    default:
        break;
    }
    tap->state = next_state[tap->state][tms & 1];
    if (tap->state == UPDATE_DR) {
        dr_update(tap);
    } else if (tap->state == UPDATE_IR) {
        ir_update(tap);
    } else if (tap->state == TLR) {
        tap_reset(tap);
    }
}

int
tap_tdo(const struct tap *tap)
{
    if (tap->state == SHIFT_IR) {
        return (int)(tap->ir_sr & 1u);
    }
    if (tap->state != SHIFT_DR) {
        return 0; /* TDO floats outside the shift states; the model reads it as 0 */
    }
    if (tap->dr == DR_TUNNEL) {
        /* One TCK of skew: data bit i comes out while tunnel bit TUN_HEADER + 1 + i goes in. */
        unsigned k = tap->tun_n;
        if (k >= TUN_HEADER + 1 && k - (TUN_HEADER + 1) < tap->tun_width &&
            k - (TUN_HEADER + 1) < 64) {
            return (int)((tap->nested_cap >> (k - (TUN_HEADER + 1))) & 1u);
        }
        return 0;
    }
    return (int)(tap->dr_sr & 1u);
}
