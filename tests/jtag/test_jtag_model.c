/*
 * tests/jtag/test_jtag_model.c: host test of the JTAG model's pieces, below OpenOCD: the Debug
 * Module's registers as the debug spec 0.13.2 defines them (driven through dmi scans), and the
 * two FPGA TAPs (IDCODE after reset; dtmcs through ER1 and through the BSCAN tunnel).
 * run.sh tests the same model end to end with OpenOCD; this one names the rule that broke.
 */
#include <stdio.h>
#include <string.h>

#include "tests/jtag/dm.h"
#include "tests/jtag/tap.h"
#include "tests/target/check.h"

#define RAM  0x40000000u
#define MISA 0x40001100u

/* One DMI access and the scan that fetches its result (the way OpenOCD reads). */
static uint32_t
dmi(struct dm *dm, unsigned op, uint32_t addr, uint32_t data)
{
    dtm_dmi_update(dm, ((uint64_t)addr << 34) | ((uint64_t)data << 2) | op);
    return (uint32_t)(dtm_dmi_capture(dm) >> 2);
}
#define RD(a)    dmi(&dm, 1, (a), 0)
#define WR(a, v) dmi(&dm, 2, (a), (v))

/* Access Register command: aarsize 2, transfer, optional write. */
#define CMD_READ(regno)  ((2u << 20) | (1u << 17) | (regno))
#define CMD_WRITE(regno) ((2u << 20) | (1u << 17) | (1u << 16) | (regno))
#define CMDERR(dm)       ((RD(0x16) >> 8) & 7u)

static void
test_dm(void)
{
    struct dm dm;
    struct dm_config cfg = {.ram_base = RAM, .ram_size = 4096, .reset_vector = 0x100,
                            .misa = MISA, .corrupt = true, .corrupt_addr = RAM + 0x40};

    CHECK(dm_init(&dm, &cfg) == 0, "dm_init");
    uint32_t cs = dtm_dtmcs_capture(&dm);
    CHECK((cs & 0xf) == 1 && ((cs >> 4) & 0x3f) == DM_ABITS, "dtmcs: version 1, abits %u", DM_ABITS);

    WR(0x38, 0x5u << 17); /* sbcs while the DM is inactive: ignored */
    CHECK(((RD(0x38) >> 17) & 7) == 2, "an inactive DM ignores writes other than dmcontrol");
    WR(0x10, 1);
    CHECK(RD(0x10) & 1, "dmcontrol.dmactive reads back 1");
    WR(0x10, 1u | (0x3ffu << 16)); /* hartsel all ones */
    CHECK(((RD(0x10) >> 16) & 0x3ff) == 0, "hartsel reads back 0: one hart (hartsellen 0)");

    uint32_t st = RD(0x11);
    CHECK((st & 0xf) == 2 && (st & (1u << 7)), "dmstatus: version 2 (0.13), authenticated");
    CHECK((st & (1u << 11)) && (st & (1u << 19)), "out of reset: allrunning, allhavereset");
    WR(0x10, 1u | (1u << 28));
    CHECK(!(RD(0x11) & (1u << 19)), "ackhavereset clears havereset");

    WR(0x17, CMD_READ(0x301));
    CHECK(CMDERR(&dm) == 4, "register access on a running hart: cmderr 4 (halt/resume)");
    WR(0x16, 7u << 8);
    CHECK(CMDERR(&dm) == 0, "cmderr is write-1-to-clear");

    WR(0x10, 1u | (1u << 31));
    CHECK(RD(0x11) & (1u << 9), "haltreq: allhalted");
    WR(0x17, CMD_READ(0x7b0));
    CHECK(((RD(0x04) >> 6) & 7) == 3 && (RD(0x04) >> 28) == 4, "dcsr: cause 3 (haltreq), xdebugver 4");
    WR(0x17, CMD_READ(0x301));
    CHECK(RD(0x04) == MISA, "misa reads 0x%08x through abstract Access Register", MISA);
    WR(0x04, 0);
    WR(0x17, CMD_WRITE(0x301));
    WR(0x17, CMD_READ(0x301));
    CHECK(RD(0x04) == MISA, "misa is read-only: a write leaves it");
    WR(0x17, (3u << 20) | (1u << 17) | 0x1008u);
    CHECK(CMDERR(&dm) == 2, "a 64-bit access (aarsize 3) is not supported: cmderr 2");
    WR(0x04, 0x1234);
    WR(0x17, CMD_WRITE(0x1005));
    CHECK(CMDERR(&dm) == 2, "while cmderr is set, commands are ignored");
    WR(0x16, 7u << 8);
    WR(0x17, CMD_WRITE(0x1005));
    WR(0x04, 0);
    WR(0x17, CMD_READ(0x1005));
    CHECK(RD(0x04) == 0x1234, "x5 written and read back");
    WR(0x04, 0x55);
    WR(0x17, CMD_WRITE(0x1000));
    WR(0x17, CMD_READ(0x1000));
    CHECK(RD(0x04) == 0, "x0 stays 0");
    WR(0x17, CMD_READ(0x344));
    CHECK(CMDERR(&dm) == 3, "a CSR the hart does not have: cmderr 3 (exception)");
    WR(0x16, 7u << 8);

    /* System bus: 32-bit autoincrement writes, then reads on address and on data. */
    WR(0x38, (2u << 17) | (1u << 16));
    WR(0x39, RAM + 0x10);
    WR(0x3c, 0x11111111);
    WR(0x3c, 0x22222222);
    WR(0x3c, 0x33333333);
    CHECK(RD(0x39) == RAM + 0x1c, "autoincrement: sbaddress0 advanced by 3 words");
    CHECK(dm.ram[0x14] == 0x22 && dm.ram[0x1b] == 0x33, "words landed in RAM, little endian");
    WR(0x38, (2u << 17) | (1u << 16) | (1u << 20) | (1u << 15));
    WR(0x39, RAM + 0x10);
    uint32_t a = RD(0x3c), b = RD(0x3c), c = RD(0x3c);
    CHECK(a == 0x11111111 && b == 0x22222222 && c == 0x33333333,
          "sbreadonaddr + sbreadondata: sequential reads");
    WR(0x38, (0u << 17) | (1u << 20));
    WR(0x39, RAM + 0x15);
    CHECK(RD(0x3c) == 0x22, "8-bit read at an odd address");
    WR(0x38, (2u << 17));
    WR(0x39, RAM + 0x40);
    WR(0x3c, 0);
    CHECK(dm.ram[0x41] == 1, "the stuck bit: bit 8 of the corrupt word reads back inverted");
    WR(0x39, RAM + 4096);
    WR(0x3c, 1);
    CHECK(((RD(0x38) >> 12) & 7) == 2, "a write past RAM: sberror 2 (bad address)");
    WR(0x39, RAM);
    WR(0x3c, 0xdeadbeef);
    CHECK(dm.ram[0] != 0xef, "no access starts while sberror is set");
    WR(0x38, (2u << 17) | (7u << 12));
    CHECK(((RD(0x38) >> 12) & 7) == 0, "sberror is write-1-to-clear");
    WR(0x38, (2u << 17) | (1u << 20));
    WR(0x39, RAM + 2);
    CHECK(((RD(0x38) >> 12) & 7) == 3, "a misaligned 32-bit read: sberror 3");

    /* resume at dpc, then reset halt through ndmreset. */
    WR(0x04, RAM + 0x80);
    WR(0x17, CMD_WRITE(0x7b1));
    WR(0x10, 1u | (1u << 30));
    st = RD(0x11);
    CHECK((st & (1u << 11)) && (st & (1u << 17)) && dm.stats.resume_pc == RAM + 0x80,
          "resumereq: running from dpc 0x%08x, allresumeack", dm.stats.resume_pc);
    WR(0x10, 1u | (1u << 31) | (1u << 1));
    CHECK(RD(0x11) & (1u << 13), "ndmreset: the hart is unavailable");
    WR(0x10, 1u | (1u << 31));
    WR(0x17, CMD_READ(0x7b1));
    st = RD(0x11);
    CHECK((st & (1u << 9)) && (st & (1u << 19)) && RD(0x04) == 0x100,
          "leaving ndmreset with haltreq: halted at the reset vector, havereset");
    dm_free(&dm);
}

/* Shifts n bits of v through DR (from Run-Test/Idle, back to Run-Test/Idle); returns TDO. */
static uint64_t
scan(struct tap *t, int ir, uint64_t v, unsigned n)
{
    uint64_t out = 0;

    tap_clock(t, 1, 0); /* Select-DR */
    if (ir) {
        tap_clock(t, 1, 0); /* Select-IR */
    }
    tap_clock(t, 0, 0); /* Capture */
    tap_clock(t, 0, 0); /* Shift */
    for (unsigned i = 0; i < n; i++) {
        out |= (uint64_t)tap_tdo(t) << i;
        tap_clock(t, i == n - 1, (int)((v >> i) & 1));
    }
    tap_clock(t, 1, 0); /* Update */
    tap_clock(t, 0, 0); /* Run-Test/Idle */
    return out;
}

static void
to_idle(struct tap *t)
{
    for (int i = 0; i < 5; i++) {
        tap_clock(t, 1, 0);
    }
    tap_clock(t, 0, 0);
}

static void
test_taps(void)
{
    struct dm dm;
    struct dm_config cfg = {.ram_base = RAM, .ram_size = 64, .misa = MISA};
    struct tap t;
    struct tap_config ecp5 = {.kind = TAP_ECP5, .idcode = 0x41113043u};
    struct tap_config xc7 = {.kind = TAP_XC7, .idcode = 0x0362d093u};

    CHECK(dm_init(&dm, &cfg) == 0, "dm_init");
    uint32_t want = dtm_dtmcs_capture(&dm);

    CHECK(tap_init(&t, &ecp5, &dm) == 0, "tap_init ECP5");
    to_idle(&t);
    CHECK(scan(&t, 0, 0, 32) == 0x41113043u, "ECP5: IDCODE selected by Test-Logic-Reset");
    CHECK((scan(&t, 1, 0x32, 8) & 3) == 1, "ECP5: IR captures ...01");
    CHECK(scan(&t, 0, 0, 32) == want, "ECP5: ER1 is dtmcs (0x%08x)", want);
    scan(&t, 1, 0x38, 8);
    scan(&t, 0, ((uint64_t)0x11 << 34) | 1u, 41); /* dmi read dmstatus */
    CHECK(((scan(&t, 0, 0, 41) >> 2) & 0xf) == 2, "ECP5: ER2 is dmi (dmstatus.version 2)");

    CHECK(tap_init(&t, &xc7, &dm) == 0, "tap_init XC7");
    to_idle(&t);
    CHECK(scan(&t, 0, 0, 32) == 0x0362d093u, "XC7: IDCODE selected by Test-Logic-Reset");
    scan(&t, 1, 0x23, 6);
    /* tunnel IR scan selecting dtmcs: [0][width 5][0x10][000] */
    scan(&t, 0, 0u | (5u << 1) | (0x10u << 8), 1 + 7 + 5 + 3);
    /* tunnel DR scan of 32 bits: [1][width 32][32+1 data bits][000]; data back one TCK late */
    uint64_t tdo = scan(&t, 0, 1u | (32u << 1), 1 + 7 + 33 + 3);
    CHECK((uint32_t)(tdo >> 9) == want, "XC7: USER4 BSCAN tunnel reads dtmcs (0x%08x)",
          (unsigned)(uint32_t)(tdo >> 9));
    struct tap_config nodm = xc7;
    nodm.no_dm = true;
    tap_free(&t);
    CHECK(tap_init(&t, &nodm, &dm) == 0, "tap_init XC7 without a soft core");
    to_idle(&t);
    scan(&t, 1, 0x23, 6);
    scan(&t, 0, 0u | (5u << 1) | (0x10u << 8), 16);
    tdo = scan(&t, 0, 1u | (32u << 1), 44);
    CHECK((uint32_t)(tdo >> 9) == 0, "XC7 without the soft core: USER4 is a bypass bit");
    tap_free(&t);
    dm_free(&dm);
}

int
main(void)
{
    test_dm();
    test_taps();
    return check_done();
}
