/*
 * tests/jtag/dm.h: a model of a RISC-V Debug Module 0.13 and its Debug Transport Module
 * registers (dtmcs, dmi), over one RAM image, for the JTAG flash tests.
 *
 * The hart is not simulated: it has registers, a run/halt state and a reset vector, which is
 * all a debugger can see of it without executing code. Memory is reached by system bus access
 * (sbcs/sbaddress0/sbdata0, 8/16/32-bit, autoincrement, read-on-address/data). The model has no
 * program buffer (progbufsize 0), so OpenOCD uses abstract register access for registers and
 * the system bus for memory, the two paths the SoC contract in boards/<board>/README.md asks for.
 * Register numbers and bit positions are those of the RISC-V External Debug Support spec 0.13.2.
 */
#ifndef TESTS_JTAG_DM_H
#define TESTS_JTAG_DM_H

#include <stdbool.h>
#include <stdint.h>

#define DM_ABITS 7u /* DMI address width: the DM's registers span 0x00..0x7f */

struct dm_config {
    uint32_t ram_base;
    uint32_t ram_size;     /* bytes, a multiple of 4 */
    uint32_t reset_vector; /* where the hart starts after ndmreset */
    uint32_t misa;
    bool corrupt;          /* a stuck RAM bit: every bus write to corrupt_addr flips bit 8 */
    uint32_t corrupt_addr; /* word address */
};

struct dm_stats {
    uint32_t sb_writes, sb_reads; /* system bus accesses */
    uint32_t resumes;             /* resume requests that started the hart */
    uint32_t resume_pc;           /* the pc the hart last started at (resume or reset) */
    uint32_t ndmresets;
    uint32_t abstract_cmds, abstract_errors;
};

struct dm {
    struct dm_config cfg;
    uint8_t *ram;

    /* DTM */
    uint64_t dmi_result; /* what the next dmi capture shifts out: address, data, op */

    /* DM */
    bool dmactive, ndmreset, haltreq_latched;
    bool halted, havereset, resumeack;
    uint32_t data0, cmderr;
    uint32_t gpr[32], dpc, dcsr, mstatus;
    uint32_t sbcs, sbaddress0, sbdata0;

    struct dm_stats stats;
};

/* Allocates the RAM (filled with a pattern, not zeros, so unloaded bytes are visible). 0 or -1. */
int dm_init(struct dm *dm, const struct dm_config *cfg);
void dm_free(struct dm *dm);

/* DTM registers, as the TAP captures and updates them. */
uint32_t dtm_dtmcs_capture(const struct dm *dm);
void dtm_dtmcs_update(struct dm *dm, uint32_t val);
uint64_t dtm_dmi_capture(const struct dm *dm);
void dtm_dmi_update(struct dm *dm, uint64_t val);
unsigned dtm_dmi_width(void); /* abits + 34 */

#endif
