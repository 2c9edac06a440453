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

struct emu_device {
    uintptr_t base;
    uint32_t size;
    void *ctx;
    /* off is relative to base; bytes is 1, 2 or 4; the result is zero-extended. */
    uint32_t (*read)(void *ctx, uint32_t off, unsigned bytes);
    void (*write)(void *ctx, uint32_t off, unsigned bytes, uint32_t val);
};

/* What the handler saw when nothing claimed an access (or the instruction was not a load/store). */
struct emu_fault {
    uint32_t mcause;
    uint32_t mepc;
    uint32_t mtval;
};

#define EMU_MAX_DEVICES 4

/* Claims [base, base + size) for dev (kept by pointer). 0, -EINVAL (overlap, empty) or -ENOMEM. */
int emu_attach(const struct emu_device *dev);

/* Removes every attached device (tests). */
void emu_detach_all(void);

/* Instructions spent in emulation so far (subtracted by hal/timer.c). */
uint64_t emu_overhead_instret(void);

/*
 * Called on an unclaimed access or any other synchronous exception. Return nonzero to skip the
 * faulting instruction and resume (tests); by default the handler prints the fault and ends the
 * program with exit code 0x7f (qemu-virt) or halts (boards).
 */
typedef int (*emu_fault_hook)(const struct emu_fault *fault);
void emu_set_fault_hook(emu_fault_hook hook);

#endif /* HAL_TRAP_EMU_H */
