/*
 * hal/dma.h: memory the rasterizer can reach by DMA (its command ring, framebuffer, z buffer).
 *
 * The device sees 32-bit bus addresses. On a board (and on qemu-virt) the bus address is the
 * CPU pointer. On the host (-DHAL_MMIO_MODEL) the pool is an ordinary array that the model sees
 * at the fake bus address DMA_HOST_BUS_BASE, so the same driver and model code runs with 32-bit
 * addresses on a 64-bit host. Either way the device may only touch memory inside the pool:
 * dma_ptr() is the device's translation (an IOMMU-like window) and refuses anything else.
 *
 * The allocator is a bump allocator over one static pool (CONFIG_DMA_POOL_BYTES, default
 * 4 MiB on the target, 32 MiB on the host): the firmware allocates its buffers once at start;
 * dma_reset() frees everything (tests).
 */
#ifndef HAL_DMA_H
#define HAL_DMA_H

#include <stddef.h>
#include <stdint.h>

#include "hal/bits.h"

#define DMA_HOST_BUS_BASE 0x40000000u

/* size bytes aligned to align (a power of two <= 4096), zero-filled; NULL when the pool is full. */
void *dma_alloc(size_t size, size_t align) HAL_MUST_CHECK;

/* Frees every allocation. */
void dma_reset(void);

/* The bus address of p (p must come from dma_alloc). */
uint32_t dma_addr(const void *p);

/* The CPU pointer for bus address [bus, bus + len), or NULL if any of it is outside the pool. */
void *dma_ptr(uint32_t bus, uint32_t len);

#endif /* HAL_DMA_H */
