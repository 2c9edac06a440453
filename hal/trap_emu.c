/*
 * hal/trap_emu.c: decoding and emulating the load or store that faulted on an attached device.
 *
 * Handles the RV32I loads/stores (LB LH LW LBU LHU SB SH SW) and the RV32C forms (C.LW C.SW
 * C.LWSP C.SWSP). The address comes from mtval (QEMU sets it to the faulting address on access
 * faults), so the base register is not needed. rd = x0 discards the value. Depends on nothing
 * above it: hal/trap.c calls emu_handle() and reports what it declines as a fault.
 */
#include "hal/trap_emu.h"

#include <errno.h>
#include <stddef.h>

#define MCAUSE_LOAD_ACCESS  5u
#define MCAUSE_STORE_ACCESS 7u

/*
 * Instructions of a trap that the two minstret reads in hal/trap_entry.S do not cover: 3 before the
 * first read, the second read, sub and call (3), emu_account itself and the 33 restore
 * instructions up to mret, less the one instruction the access itself is worth. Checked exactly
 * by tests/foundation/test_trap_emu.c (an emulated load must cost what a RAM load costs).
 */
#define EMU_FIXED_INSTR 50u

static const struct emu_device *devices[EMU_MAX_DEVICES];
static uint64_t overhead_instret;

int
emu_attach(const struct emu_device *dev)
{
    if (!dev || dev->size == 0 || !dev->read || !dev->write) {
        return -EINVAL;
    }
    for (unsigned i = 0; i < EMU_MAX_DEVICES; i++) {
        const struct emu_device *d = devices[i];

        if (d && dev->base < d->base + d->size && d->base < dev->base + dev->size) {
            return -EINVAL;
        }
    }
    for (unsigned i = 0; i < EMU_MAX_DEVICES; i++) {
        if (!devices[i]) {
            devices[i] = dev;
            return 0;
        }
    }
    return -ENOMEM;
}

void
emu_detach_all(void)
{
    for (unsigned i = 0; i < EMU_MAX_DEVICES; i++) {
        devices[i] = NULL;
    }
}

uint64_t
emu_overhead_instret(void)
{
    return overhead_instret;
}

void
emu_account(uint32_t instret)
{
    overhead_instret += instret + EMU_FIXED_INSTR;
}

/* One decoded access: width in bytes, sign extension, the register read or written, length. */
struct access {
    unsigned bytes;
    int is_signed;
    int is_store;
    unsigned reg;
    unsigned len;
};

static int
decode(uint32_t mepc, struct access *a)
{
    uint32_t lo = *(const volatile uint16_t *)mepc;

    if ((lo & 3u) != 3u) {
        uint32_t op = ((lo >> 13) << 2) | (lo & 3u); /* funct3 and quadrant */

        a->len = 2;
        a->bytes = 4;
        a->is_signed = 0;
        switch (op) {
        case (2u << 2) | 0u: /* C.LW rd', off(rs1') */
            a->is_store = 0;
            a->reg = 8u + ((lo >> 2) & 7u);
            return 0;
        case (6u << 2) | 0u: /* C.SW rs2', off(rs1') */
            a->is_store = 1;
            a->reg = 8u + ((lo >> 2) & 7u);
            return 0;
        case (2u << 2) | 2u: /* C.LWSP rd, off(sp) */
            a->is_store = 0;
            a->reg = (lo >> 7) & 31u;
            return a->reg == 0 ? -1 : 0;
        case (6u << 2) | 2u: /* C.SWSP rs2, off(sp) */
            a->is_store = 1;
            a->reg = (lo >> 2) & 31u;
            return 0;
        default:
            return -1;
        }
    }

    uint32_t insn = lo | ((uint32_t)*(const volatile uint16_t *)(mepc + 2) << 16);
    uint32_t funct3 = (insn >> 12) & 7u;

    a->len = 4;
    switch (insn & 0x7fu) {
    case 0x03: /* LOAD */
        if (funct3 == 3u || funct3 > 5u) {
            return -1;
        }
        a->is_store = 0;
        a->reg = (insn >> 7) & 31u;
        a->bytes = 1u << (funct3 & 3u);
        a->is_signed = funct3 < 4u;
        return 0;
    case 0x23: /* STORE */
        if (funct3 > 2u) {
            return -1;
        }
        a->is_store = 1;
        a->reg = (insn >> 20) & 31u;
        a->bytes = 1u << funct3;
        a->is_signed = 0;
        return 0;
    default:
        return -1;
    }
}

static const struct emu_device *
find_device(uint32_t addr, unsigned bytes)
{
    for (unsigned i = 0; i < EMU_MAX_DEVICES; i++) {
        const struct emu_device *d = devices[i];

        if (d && addr >= d->base && addr - d->base + bytes <= d->size) {
            return d;
        }
    }
    return NULL;
}

int
emu_handle(struct trap_frame *frame, uint32_t mcause)
{
    uint32_t mepc, mtval;
    struct access a;
    const struct emu_device *dev;

    if (!CONFIG_TRAP_EMU || (mcause != MCAUSE_LOAD_ACCESS && mcause != MCAUSE_STORE_ACCESS)) {
        return 0;
    }
    __asm__ volatile("csrr %0, mepc" : "=r"(mepc));
    __asm__ volatile("csrr %0, mtval" : "=r"(mtval));
    if (decode(mepc, &a) != 0 || a.is_store != (mcause == MCAUSE_STORE_ACCESS)) {
        return 0;
    }
    dev = find_device(mtval, a.bytes);
    if (!dev) {
        return 0;
    }
    if (a.is_store) {
        uint32_t val = a.reg ? frame->x[a.reg] : 0;

        if (a.bytes < 4) {
            val &= (1u << (8u * a.bytes)) - 1u;
        }
        dev->write(dev->ctx, mtval - dev->base, a.bytes, val);
    } else {
        uint32_t val = dev->read(dev->ctx, mtval - dev->base, a.bytes);

        if (a.bytes < 4) {
            unsigned shift = 32u - 8u * a.bytes;

            val <<= shift;
            val = a.is_signed ? (uint32_t)((int32_t)val >> shift) : val >> shift;
        }
        if (a.reg != 0) {
            frame->x[a.reg] = val;
        }
    }
    mepc += a.len;
    __asm__ volatile("csrw mepc, %0" ::"r"(mepc));
    return 1;
}
