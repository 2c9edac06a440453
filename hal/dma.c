/*
 * hal/dma.c: the DMA pool of hal/dma.h (bump allocator; bus address = pointer on the target,
 * pointer - pool + DMA_HOST_BUS_BASE on the host).
 */
#include "hal/dma.h"

#include <string.h>

#ifndef CONFIG_DMA_POOL_BYTES
#ifdef HAL_MMIO_MODEL
#define CONFIG_DMA_POOL_BYTES (32u << 20)
#else
#define CONFIG_DMA_POOL_BYTES (4u << 20)
#endif
#endif

static uint8_t pool[CONFIG_DMA_POOL_BYTES] __attribute__((aligned(4096)));
static size_t used;

void *
dma_alloc(size_t size, size_t align)
{
    size_t start;

    if (align == 0 || (align & (align - 1)) != 0 || align > 4096) {
        return NULL;
    }
    start = (used + align - 1) & ~(align - 1);
    if (start > sizeof(pool) || size > sizeof(pool) - start) {
        return NULL;
    }
    used = start + size;
    memset(pool + start, 0, size);
    return pool + start;
}

void
dma_reset(void)
{
    used = 0;
}

uint32_t
dma_addr(const void *p)
{
#ifdef HAL_MMIO_MODEL
    return DMA_HOST_BUS_BASE + (uint32_t)((const uint8_t *)p - pool);
#else
    return (uint32_t)(uintptr_t)p;
#endif
}

void *
dma_ptr(uint32_t bus, uint32_t len)
{
    uint32_t base = dma_addr(pool);

    if (bus < base || bus - base > sizeof(pool) || len > sizeof(pool) - (bus - base)) {
        return NULL;
    }
    return pool + (bus - base);
}
