/*
 * tests/jtag/dm.c: the Debug Module 0.13 model (see dm.h). Register addresses and fields are
 * those of the RISC-V External Debug Support spec 0.13.2, chapter 3 (DM) and 6.1 (DTM).
 */
#include "tests/jtag/dm.h"

#include <stdlib.h>
#include <string.h>

/* DMI register addresses (spec 3.14). */
#define DM_DATA0        0x04u
#define DM_DMCONTROL    0x10u
#define DM_DMSTATUS     0x11u
#define DM_HARTINFO     0x12u
#define DM_ABSTRACTCS   0x16u
#define DM_COMMAND      0x17u
#define DM_ABSTRACTAUTO 0x18u
#define DM_SBCS         0x38u
#define DM_SBADDRESS0   0x39u
#define DM_SBDATA0      0x3cu
#define DM_HALTSUM0     0x40u

/* dmcontrol */
#define DMCONTROL_HALTREQ      (1u << 31)
#define DMCONTROL_RESUMEREQ    (1u << 30)
#define DMCONTROL_ACKHAVERESET (1u << 28)
#define DMCONTROL_NDMRESET     (1u << 1)
#define DMCONTROL_DMACTIVE     (1u << 0)

/* dmstatus */
#define DMSTATUS_ALLHAVERESET  (1u << 19)
#define DMSTATUS_ANYHAVERESET  (1u << 18)
#define DMSTATUS_ALLRESUMEACK  (1u << 17)
#define DMSTATUS_ANYRESUMEACK  (1u << 16)
#define DMSTATUS_ALLUNAVAIL    (1u << 13)
#define DMSTATUS_ANYUNAVAIL    (1u << 12)
#define DMSTATUS_ALLRUNNING    (1u << 11)
#define DMSTATUS_ANYRUNNING    (1u << 10)
#define DMSTATUS_ALLHALTED     (1u << 9)
#define DMSTATUS_ANYHALTED     (1u << 8)
#define DMSTATUS_AUTHENTICATED (1u << 7)
#define DMSTATUS_VERSION_013   2u

/* abstractcs / command */
#define ABSTRACTCS_DATACOUNT_1 1u
#define ABSTRACTCS_CMDERR_SHIFT 8
#define CMDERR_NOT_SUPPORTED 2u
#define CMDERR_EXCEPTION     3u
#define CMDERR_HALT_RESUME   4u
#define CMD_TYPE(c)      ((c) >> 24)
#define CMD_AARSIZE(c)   (((c) >> 20) & 7u)
#define CMD_POSTEXEC     (1u << 18)
#define CMD_TRANSFER     (1u << 17)
#define CMD_WRITE        (1u << 16)
#define CMD_REGNO(c)     ((c) & 0xffffu)
#define AARSIZE_32       2u

/* sbcs (spec 3.12.18) */
#define SBCS_VERSION_1     (1u << 29)
#define SBCS_BUSYERROR     (1u << 22)
#define SBCS_READONADDR    (1u << 20)
#define SBCS_ACCESS_SHIFT  17
#define SBCS_ACCESS_MASK   (7u << SBCS_ACCESS_SHIFT)
#define SBCS_AUTOINCREMENT (1u << 16)
#define SBCS_READONDATA    (1u << 15)
#define SBCS_ERROR_SHIFT   12
#define SBCS_ERROR_MASK    (7u << SBCS_ERROR_SHIFT)
#define SBCS_ASIZE_32      (32u << 5)
#define SBCS_ACCESS8_16_32 0x7u
#define SBCS_WRITABLE      (SBCS_READONADDR | SBCS_ACCESS_MASK | SBCS_AUTOINCREMENT | SBCS_READONDATA)
#define SBERROR_BADADDR    2u
#define SBERROR_ALIGN      3u
#define SBERROR_SIZE       4u

/* Abstract register numbers (spec 3.12.7) and the CSRs a debugger reads from a halted hart. */
#define REGNO_GPR0    0x1000u
#define CSR_MSTATUS   0x300u
#define CSR_MISA      0x301u
#define CSR_DCSR      0x7b0u
#define CSR_DPC       0x7b1u
#define CSR_MHARTID   0xf14u
#define DCSR_XDEBUGVER_4 (4u << 28)
#define DCSR_CAUSE_SHIFT 6
#define DCSR_CAUSE_HALTREQ 3u
#define DCSR_CAUSE_RESETHALT 5u
#define DCSR_PRV_M    3u
#define DCSR_WRITABLE 0x0000be07u /* ebreak*, stepie, stopcount, stoptime, step, prv */

/* The DMI op field: request (0 nop, 1 read, 2 write) and response (0 ok, 3 busy). */
#define DMI_OP_READ  1u
#define DMI_OP_WRITE 2u
#define DTMCS_DMIRESET     (1u << 16)
#define DTMCS_DMIHARDRESET (1u << 17)

int
dm_init(struct dm *dm, const struct dm_config *cfg)
{
    memset(dm, 0, sizeof(*dm));
    dm->cfg = *cfg;
    dm->ram = malloc(cfg->ram_size ? cfg->ram_size : 1u);
    if (!dm->ram) {
        return -1;
    }
    /* A pattern, so a byte that was never loaded cannot pass for a loaded zero. */
    for (uint32_t i = 0; i < cfg->ram_size; i++) {
        dm->ram[i] = (uint8_t)(0xa5u ^ (i >> 2));
    }
    /* Out of reset the hart runs from its reset vector, as after power-up. */
    dm->dpc = cfg->reset_vector;
    dm->dcsr = DCSR_XDEBUGVER_4 | DCSR_PRV_M;
    dm->havereset = true;
    dm->sbcs = SBCS_VERSION_1 | SBCS_ASIZE_32 | SBCS_ACCESS8_16_32 | (2u << SBCS_ACCESS_SHIFT);
    return 0;
}

void
dm_free(struct dm *dm)
{
    free(dm->ram);
    dm->ram = NULL;
}

/* --- the system bus: the RAM image, nothing else (other addresses are bus errors) --------- */

static unsigned
sb_bytes(const struct dm *dm)
{
    return 1u << ((dm->sbcs & SBCS_ACCESS_MASK) >> SBCS_ACCESS_SHIFT);
}

static void
sb_error(struct dm *dm, uint32_t err)
{
    dm->sbcs = (dm->sbcs & ~SBCS_ERROR_MASK) | (err << SBCS_ERROR_SHIFT);
}

/* 0, or an sberror code. */
static uint32_t
sb_check(const struct dm *dm, uint32_t addr, unsigned n)
{
    if (n > 4) {
        return SBERROR_SIZE;
    }
    if (addr % n) {
        return SBERROR_ALIGN;
    }
    if (addr < dm->cfg.ram_base || addr - dm->cfg.ram_base > dm->cfg.ram_size - n) {
        return SBERROR_BADADDR;
    }
    return 0;
}

static void
sb_access(struct dm *dm, bool write)
{
    unsigned n = sb_bytes(dm);
    uint32_t addr = dm->sbaddress0;
    uint32_t err;

    if (dm->sbcs & SBCS_ERROR_MASK) {
        return; /* spec: no new access starts while sberror is set */
    }
    err = sb_check(dm, addr, n);
    if (err) {
        sb_error(dm, err);
        return;
    }
    uint8_t *p = dm->ram + (addr - dm->cfg.ram_base);
    if (write) {
        uint32_t v = dm->sbdata0;
        for (unsigned i = 0; i < n; i++) {
            uint32_t a = addr + i;
            uint8_t b = (uint8_t)(v >> (8 * i));
            /* The stuck bit: bit 8 of the word at corrupt_addr (byte 1) reads back inverted. */
            if (dm->cfg.corrupt && a == dm->cfg.corrupt_addr + 1u) {
                b ^= 1u;
            }
            p[i] = b;
        }
        dm->stats.sb_writes++;
    } else {
        uint32_t v = 0;
        for (unsigned i = 0; i < n; i++) {
            v |= (uint32_t)p[i] << (8 * i);
        }
        dm->sbdata0 = v;
        dm->stats.sb_reads++;
    }
    if (dm->sbcs & SBCS_AUTOINCREMENT) {
        dm->sbaddress0 += n;
    }
}

/* --- the hart ------------------------------------------------------------------------------ */

static void
hart_halt(struct dm *dm, uint32_t cause)
{
    dm->halted = true;
    dm->dcsr = (dm->dcsr & ~(7u << DCSR_CAUSE_SHIFT)) | (cause << DCSR_CAUSE_SHIFT);
}

static void
hart_start(struct dm *dm, uint32_t pc)
{
    dm->halted = false;
    dm->stats.resume_pc = pc;
}

/* 0 and *val, or a cmderr code. Read-only registers (x0, misa, mhartid) ignore writes. */
static uint32_t
reg_access(struct dm *dm, uint32_t regno, bool write, uint32_t *val)
{
    uint32_t zero = 0, misa = dm->cfg.misa;
    uint32_t writable = 0xffffffffu; /* the bits a write changes */
    uint32_t *r;

    if (regno == REGNO_GPR0 || regno == CSR_MHARTID) {
        r = &zero;
        writable = 0;
    } else if (regno > REGNO_GPR0 && regno < REGNO_GPR0 + 32) {
        r = &dm->gpr[regno - REGNO_GPR0];
    } else if (regno == CSR_DPC) {
        r = &dm->dpc;
    } else if (regno == CSR_MSTATUS) {
        r = &dm->mstatus;
    } else if (regno == CSR_DCSR) {
        r = &dm->dcsr;
        writable = DCSR_WRITABLE;
    } else if (regno == CSR_MISA) {
        r = &misa;
        writable = 0;
    } else {
        return CMDERR_EXCEPTION; /* a register the hart does not have */
    }
    if (write) {
        *r = (*r & ~writable) | (*val & writable);
    } else {
        *val = *r;
    }
    return 0;
}

static void
abstract_command(struct dm *dm, uint32_t cmd)
{
    uint32_t err = 0;

    if (dm->cmderr) {
        return; /* spec: commands are ignored until cmderr is cleared */
    }
    dm->stats.abstract_cmds++;
    if (CMD_TYPE(cmd) != 0 || (cmd & CMD_POSTEXEC)) {
        err = CMDERR_NOT_SUPPORTED; /* only Access Register; there is no program buffer */
    } else if (!(cmd & CMD_TRANSFER)) {
        err = 0;
    } else if (CMD_AARSIZE(cmd) != AARSIZE_32) {
        err = CMDERR_NOT_SUPPORTED; /* XLEN is 32: OpenOCD probes 64 bits and learns this */
    } else if (!dm->halted) {
        err = CMDERR_HALT_RESUME;
    } else {
        uint32_t v = dm->data0;
        err = reg_access(dm, CMD_REGNO(cmd), (cmd & CMD_WRITE) != 0, &v);
        if (!err && !(cmd & CMD_WRITE)) {
            dm->data0 = v;
        }
    }
    if (err) {
        dm->cmderr = err;
        dm->stats.abstract_errors++;
    }
}

static void
dmcontrol_write(struct dm *dm, uint32_t v)
{
    bool was_reset = dm->ndmreset;

    if (!(v & DMCONTROL_DMACTIVE)) {
        /* Deactivating the DM resets the DM (not the hart). */
        dm->dmactive = false;
        dm->ndmreset = false;
        dm->cmderr = 0;
        dm->data0 = 0;
        dm->sbcs = SBCS_VERSION_1 | SBCS_ASIZE_32 | SBCS_ACCESS8_16_32 | (2u << SBCS_ACCESS_SHIFT);
        return;
    }
    dm->dmactive = true;
    dm->ndmreset = (v & DMCONTROL_NDMRESET) != 0;
    dm->haltreq_latched = (v & DMCONTROL_HALTREQ) != 0;
    if (v & DMCONTROL_ACKHAVERESET) {
        dm->havereset = false;
    }
    if (dm->ndmreset) {
        if (!was_reset) {
            dm->stats.ndmresets++;
        }
        return; /* the hart is held in reset: unavailable */
    }
    if (was_reset) {
        /* Leaving reset: the hart starts at its reset vector, or halts there (reset halt). */
        dm->havereset = true;
        dm->dpc = dm->cfg.reset_vector;
        dm->dcsr = DCSR_XDEBUGVER_4 | DCSR_PRV_M;
        if (v & DMCONTROL_HALTREQ) {
            hart_halt(dm, DCSR_CAUSE_RESETHALT);
        } else {
            hart_start(dm, dm->cfg.reset_vector);
        }
        return;
    }
    if ((v & DMCONTROL_HALTREQ) && !dm->halted) {
        hart_halt(dm, DCSR_CAUSE_HALTREQ);
    } else if ((v & DMCONTROL_RESUMEREQ) && !(v & DMCONTROL_HALTREQ)) {
        dm->resumeack = false;
        if (dm->halted) {
            hart_start(dm, dm->dpc);
            dm->stats.resumes++;
        }
        dm->resumeack = true;
    }
}

static uint32_t
dmstatus_read(const struct dm *dm)
{
    uint32_t s = DMSTATUS_VERSION_013 | DMSTATUS_AUTHENTICATED;

    if (dm->ndmreset) {
        s |= DMSTATUS_ALLUNAVAIL | DMSTATUS_ANYUNAVAIL;
    } else if (dm->halted) {
        s |= DMSTATUS_ALLHALTED | DMSTATUS_ANYHALTED;
    } else {
        s |= DMSTATUS_ALLRUNNING | DMSTATUS_ANYRUNNING;
    }
    if (dm->havereset) {
        s |= DMSTATUS_ALLHAVERESET | DMSTATUS_ANYHAVERESET;
    }
    if (dm->resumeack) {
        s |= DMSTATUS_ALLRESUMEACK | DMSTATUS_ANYRESUMEACK;
    }
    return s;
}

static uint32_t
dm_read(struct dm *dm, uint32_t addr)
{
    uint32_t v;

    switch (addr) {
    case DM_DATA0:
        return dm->data0;
    case DM_DMCONTROL:
        /* hartsel reads back 0 (hartsellen 0: one hart), hasel 0 */
        return (dm->dmactive ? DMCONTROL_DMACTIVE : 0) | (dm->ndmreset ? DMCONTROL_NDMRESET : 0) |
               (dm->haltreq_latched ? DMCONTROL_HALTREQ : 0);
    case DM_DMSTATUS:
        return dmstatus_read(dm);
    case DM_HARTINFO:
        return 0; /* no data registers mapped into hart memory, no dscratch */
    case DM_ABSTRACTCS:
        return (dm->cmderr << ABSTRACTCS_CMDERR_SHIFT) | ABSTRACTCS_DATACOUNT_1;
    case DM_ABSTRACTAUTO:
        return 0;
    case DM_SBCS:
        return dm->sbcs;
    case DM_SBADDRESS0:
        return dm->sbaddress0;
    case DM_SBDATA0:
        v = dm->sbdata0;
        if ((dm->sbcs & SBCS_READONDATA) && !(dm->sbcs & SBCS_ERROR_MASK)) {
            sb_access(dm, false);
        }
        return v;
    case DM_HALTSUM0:
        return dm->halted ? 1u : 0u;
    default:
        return 0; /* unimplemented registers read 0 (spec 3.14) */
    }
}

static void
dm_write(struct dm *dm, uint32_t addr, uint32_t v)
{
    if (addr != DM_DMCONTROL && !dm->dmactive) {
        return; /* spec: a DM that is not active ignores everything but dmcontrol */
    }
    switch (addr) {
    case DM_DATA0:
        dm->data0 = v;
        break;
    case DM_DMCONTROL:
        dmcontrol_write(dm, v);
        break;
    case DM_ABSTRACTCS:
        dm->cmderr &= ~((v >> ABSTRACTCS_CMDERR_SHIFT) & 7u); /* W1C */
        break;
    case DM_COMMAND:
        abstract_command(dm, v);
        break;
    case DM_SBCS: {
        uint32_t keep = dm->sbcs & ~(SBCS_WRITABLE | SBCS_ERROR_MASK | SBCS_BUSYERROR);
        uint32_t err = (dm->sbcs & SBCS_ERROR_MASK) & ~(v & SBCS_ERROR_MASK); /* W1C */
        dm->sbcs = keep | (v & SBCS_WRITABLE) | err;
        break;
    }
    case DM_SBADDRESS0:
        dm->sbaddress0 = v;
        if (dm->sbcs & SBCS_READONADDR) {
            sb_access(dm, false);
        }
        break;
    case DM_SBDATA0:
        dm->sbdata0 = v;
        sb_access(dm, true);
        break;
    default:
        break;
    }
}

/* --- DTM registers (spec 6.1.4, 6.1.5) ----------------------------------------------------- */

uint32_t
dtm_dtmcs_capture(const struct dm *dm)
{
    (void)dm;
    /* idle 1, dmistat 0, abits, version 1 (0.13) */
    return (1u << 12) | (DM_ABITS << 4) | 1u;
}

void
dtm_dtmcs_update(struct dm *dm, uint32_t val)
{
    /* dmireset and dmihardreset clear a sticky busy error; the model never reports busy. */
    (void)dm;
    (void)val;
}

unsigned
dtm_dmi_width(void)
{
    return DM_ABITS + 34u;
}

uint64_t
dtm_dmi_capture(const struct dm *dm)
{
    return dm->dmi_result;
}

void
dtm_dmi_update(struct dm *dm, uint64_t val)
{
    uint32_t op = (uint32_t)(val & 3u);
    uint32_t data = (uint32_t)(val >> 2);
    uint32_t addr = (uint32_t)(val >> 34) & ((1u << DM_ABITS) - 1u);

    /* The model answers every access at once, so the response op is always 0 (success). */
    if (op == DMI_OP_READ) {
        data = dm_read(dm, addr);
    } else if (op == DMI_OP_WRITE) {
        dm_write(dm, addr, data);
    } else {
        data = (uint32_t)(dm->dmi_result >> 2);
    }
    dm->dmi_result = ((uint64_t)addr << 34) | ((uint64_t)data << 2);
}
