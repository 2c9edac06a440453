/*
 * model/rast_host.c: the host side of the MMIO seam (-DHAL_MMIO_MODEL): one rasterizer
 * model at RAST_MODEL_HOST_BASE behind hal_model_read32/write32. Any other address reads 0 and
 * ignores writes. rast_host_model is initialized on first access (or by rast_model_init()).
 */
#include <stdint.h>

#include "hal/mmio.h"
#include "model/rast_model.h"

struct rast_model rast_host_model;
static int ready;

static struct rast_model *
model(void)
{
    if (!ready) {
        rast_model_init(&rast_host_model);
        ready = 1;
    }
    return &rast_host_model;
}

uint32_t
hal_model_read32(uintptr_t addr)
{
    if (addr - RAST_MODEL_HOST_BASE < RAST_MODEL_SIZE) {
        return rast_model_read(model(), (uint32_t)(addr - RAST_MODEL_HOST_BASE));
    }
    return 0;
}

void
hal_model_write32(uintptr_t addr, uint32_t val)
{
    if (addr - RAST_MODEL_HOST_BASE < RAST_MODEL_SIZE) {
        rast_model_write(model(), (uint32_t)(addr - RAST_MODEL_HOST_BASE), val);
    }
}
