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

#include <stdint.h>

#include "hal/trap_emu.h"
#include "model/rast_model.h"

static struct rast_model emu_model;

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
    return emu_attach(&emu_dev);
}
