/*
 * tests/model/rast_emu.c: qemu-virt backend: attaches one model to the trap-and-emulate handler
 * at BOARD_RAST_BASE (hal/trap_emu.h). Only aligned 32-bit accesses reach the registers; other
 * widths read 0 and are ignored, as on the bus of the real peripheral. rast_probe() calls
 * rast_model_backend_attach() when CONFIG_RAST_BACKEND_MODEL=1.
 */
#include <errno.h>
#include <stdint.h>

#include "hal/trap_emu.h"
#include "tests/model/rast_model.h"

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
rast_model_backend_attach(void)
{
    static int attached;
    int err;

    if (attached) {
        return 0;
    }
    rast_model_init(&emu_model);
    err = emu_attach(&emu_dev);
    if (err == 0) {
        attached = 1;
    }
    return err;
}
