/*
 * boards/qemu-virt/board.c: what the qemu-virt board adds to the HAL at start-up. QEMU's virt
 * machine has no rasterizer, so this board's rasterizer is the C model (model/), attached to the
 * trap-and-emulate handler (hal/trap_emu.h) at BOARD_RAST_BASE before main(); the driver
 * (hal/rast.c) then finds it there as it would find the hardware on an FPGA board.
 *
 * Only aligned 32-bit accesses reach the registers; other widths read 0 and are ignored, as on
 * the bus of the real peripheral.
 */
#include "hal/board.h"

#include <stddef.h>
#include <stdint.h>

#include "hal/idle.h"
#include "hal/timer.h"
#include "hal/trap_emu.h"
#include "model/rast_model.h"

static struct rast_model emu_model;

/* The model's time: instructions retired plus the cycles the core slept in wfi (hal/idle.h), so
 * the rasterizer works on while the firmware sleeps, as the hardware would, rather than stall
 * until the core runs again (which made a frame's rendering count the wait). */
static uint64_t
model_clock(void *ctx)
{
    (void)ctx;
    return timer_instret64() + idle_slept_cycles();
}

static uint32_t
emu_read(void *ctx, uint32_t off, unsigned bytes)
{
    if (bytes != 4) {
        return 0;
    }
    return rast_model_read(ctx, off);
}

static void
emu_write(void *ctx, uint32_t off, unsigned bytes, uint32_t val)
{
    if (bytes == 4) {
        rast_model_write(ctx, off, val);
    }
}

static const struct emu_device emu_dev = {
    .base = BOARD_RAST_BASE,
    .size = RAST_MODEL_SIZE,
    .ctx = &emu_model,
    .read = emu_read,
    .write = emu_write,
};

int
board_init(void)
{
    rast_model_init(&emu_model);
    rast_model_set_clock(&emu_model, model_clock, NULL);
    return emu_attach(&emu_dev);
}
