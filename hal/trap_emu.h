/*
 * hal/trap_emu.h: devices emulated by trap-and-emulate (qemu-virt).
 *
 * On qemu-virt the rasterizer's registers sit in an unmapped hole (0x0a000000) where every load
 * and store raises a precise access fault. The M-mode trap handler decodes the faulting
 * instruction (32-bit and compressed forms, every width and sign), finds the attached device
 * that claims the address, calls it, writes the loaded value to rd and advances mepc. Drivers
 * keep using plain volatile MMIO. The instructions spent from trap entry to mret (less one, for
 * the access itself) are added to an overhead counter that hal/timer.c subtracts.
 */
#ifndef HAL_TRAP_EMU_H
#define HAL_TRAP_EMU_H

#include <stdint.h>

#include "hal/trap_frame.h"

struct emu_device {
    uintptr_t base;
    uint32_t size;
    void *ctx;
    /* off is relative to base; bytes is 1, 2 or 4; the result is zero-extended. */
    uint32_t (*read)(void *ctx, uint32_t off, unsigned bytes);
    void (*write)(void *ctx, uint32_t off, unsigned bytes, uint32_t val);
};

#define EMU_MAX_DEVICES 4

/* Claims [base, base + size) for dev (kept by pointer). 0, -EINVAL (overlap, empty) or -ENOMEM. */
int emu_attach(const struct emu_device *dev);

/* Removes every attached device (tests). */
void emu_detach_all(void);

/* Instructions spent in emulation so far (subtracted by hal/timer.c). */
uint64_t emu_overhead_instret(void);

/*
 * Called by hal/trap.c with the trap's mcause: emulates a load or store (mcause 5 or 7) that an
 * attached device claims, advances mepc and returns 1; returns 0 for anything else (always 0
 * on boards without CONFIG_TRAP_EMU), which the caller then reports as a fault.
 */
int emu_handle(struct trap_frame *frame, uint32_t mcause);

/* Called by hal/trap_entry.S after an emulated access: adds the trap's instructions. */
void emu_account(uint32_t instret);

#endif /* HAL_TRAP_EMU_H */
