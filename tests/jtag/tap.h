/*
 * tests/jtag/tap.h: the JTAG TAP of an FPGA whose soft core's Debug Transport Module is reached
 * through the FPGA's own TAP, the way the boards' SoCs do it (boards/<board>/README.md):
 *
 *   TAP_XC7  Xilinx 7-series (Arty A7): IR 6 bits, IDCODE 0x09, BYPASS 0x3f. USER4 (0x23) is a
 *            BSCANE2 data register carrying OpenOCD's "nested TAP" BSCAN tunnel
 *            (`riscv use_bscan_tunnel 5`): each USER4 DR scan is one tunneled scan,
 *            [1 bit: 0 = IR, 1 = DR][7 bits: width][width bits of data, +1 for DR][3 bits 0],
 *            and the data read back is skewed by one TCK.
 *   TAP_ECP5 Lattice ECP5 (ULX3S): IR 8 bits, IDCODE 0xe0, BYPASS 0xff. The JTAGG primitive's
 *            ER1 (0x32) and ER2 (0x38) instructions select the DTM's dtmcs and dmi registers
 *            (`riscv set_ir dtmcs 0x32`, `riscv set_ir dmi 0x38`).
 *
 * The XC7 TAP also takes a bitstream the way openFPGALoader sends one (UG470 "JTAG
 * configuration"): JPROGRAM (0x0b) clears the configuration, CFG_IN (0x05) is a data register
 * that collects the configuration stream, JSTART (0x0c) starts the device; the IR captures
 * INIT_COMPLETE (bit 4) and DONE (bit 5) like the real part. The stream is kept (up to
 * TAP_CFG_MAX bytes) so a test can compare it with the bitstream it sent.
 *
 * With no_dm the FPGA TAP is there but no soft core is (no bitstream, or a bitstream without
 * the debug module): the DTM instructions select a 1-bit bypass register.
 */
#ifndef TESTS_JTAG_TAP_H
#define TESTS_JTAG_TAP_H

#include <stdbool.h>
#include <stdint.h>

#include "tests/jtag/dm.h"

enum tap_kind {
    TAP_XC7,
    TAP_ECP5,
};

struct tap_config {
    enum tap_kind kind;
    uint32_t idcode;
    bool no_dm;
};

enum dr_kind {
    DR_BYPASS,
    DR_CFG_IN,
    DR_IDCODE,
    DR_DTMCS,
    DR_DMI,
    DR_TUNNEL,
};

#define TAP_CFG_MAX (8u << 20) /* the largest 7-series bitstream is ~ 4 MiB (XC7A200T: 9.7) */
#define TUNNEL_MAX_BITS 160u /* 8 header + 127 data + 1 skew + 3 trailer, rounded up */

struct tap {
    struct tap_config cfg;
    struct dm *dm;
    unsigned irlen, state;
    uint32_t ir, ir_sr;
    enum dr_kind dr;
    uint64_t dr_sr;
    unsigned dr_len;
    /* the BSCAN tunnel (TAP_XC7, USER4) */
    uint8_t tun_bits[TUNNEL_MAX_BITS];
    unsigned tun_n, tun_width;
    bool tun_is_dr;
    uint32_t nested_ir;
    uint64_t nested_cap;
    uint32_t scans_ir, scans_dr;
    /* configuration (TAP_XC7) */
    uint8_t *cfg_stream; /* the stream, in the order it was shifted in, MSB of each byte first */
    uint64_t cfg_bits;   /* bits shifted into CFG_IN since the last JPROGRAM */
    uint32_t jprograms;  /* JPROGRAM instructions seen */
    bool done;           /* JSTART after a configuration stream: DONE goes high */
};

/* 0, or -1 when out of memory for the configuration buffer. */
int tap_init(struct tap *tap, const struct tap_config *cfg, struct dm *dm);
void tap_free(struct tap *tap);
/* TRST: the TAP goes to Test-Logic-Reset. */
void tap_reset(struct tap *tap);
/* One rising edge of TCK with these TMS and TDI levels. */
void tap_clock(struct tap *tap, int tms, int tdi);
/* TDO as the adapter samples it, with TCK low before the next rising edge. */
int tap_tdo(const struct tap *tap);

#endif
