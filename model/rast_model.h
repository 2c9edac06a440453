/*
 * model/rast_model.h: the bit-exact C model of the rasterizer peripheral, with its cycle
 * model. Integer only: on qemu-virt it is linked into every image, attached by the board's init
 * (boards/qemu-virt/board.c) and reached by trap-and-emulate; on the host it sits behind
 * hal_model_read32/write32 (rast_host.c). No driver calls it.
 *
 * The model is register-level: rast_model_read/write take a register offset. It fetches
 * commands from the ring and writes the framebuffer through a bus-address translation
 * (default dma_ptr() from hal/dma.h), so the same code works with real pointers (target) and
 * with a host arena at a fake 32-bit bus address.
 *
 * Timing (see README.md "Timing"): commands are executed when the doorbell (RING_TAIL) is
 * written, but each gets a modelled completion time = max(doorbell time, previous completion)
 * + its cycle cost, the doorbell time being the model's clock (timer_instret64 by default:
 * CPU instructions, the trap-and-emulate overhead excluded, i.e. CPI = 1). STATUS.BUSY,
 * RING_HEAD, FENCE and IRQ_STATUS.IDLE/FENCE follow those times; errors, framebuffer contents
 * and PERF counters are visible at once.
 */
#ifndef MODEL_RAST_MODEL_H
#define MODEL_RAST_MODEL_H

#include <stdint.h>

#include "hal/rast_cmd.h"

#define RAST_MODEL_REGS   32   /* 32 words of register space: 0x00 .. 0x7c */
#define RAST_MODEL_SIZE   0x100u /* bytes claimed on the bus */
#define RAST_MODEL_STAMPS 64

/* Cycle model constants (README.md "Cycle model"). */
#define RAST_CYC_CMD_BASE   2u /* decode and dispatch, every command */
#define RAST_CYC_FETCH_WPC  4u /* command words fetched per cycle (128-bit burst) */
#define RAST_CYC_CLEAR_PPC  4u /* CLEAR writes 4 px per cycle */
#define RAST_CYC_SETUP      64u /* the setup unit, per TRI_V, not overlapped (README.md) */

struct rast_model_stamp {
    uint64_t t;        /* modelled completion time */
    uint32_t head;     /* RING_HEAD once done */
    uint32_t fence;    /* FENCE value, when has_fence */
    uint32_t has_fence;
};

/* What the last TRI did (tests and the bench read it). */
struct rast_model_tri_stats {
    uint32_t mode;
    uint32_t replay;              /* Sierpinski replay path used */
    uint32_t unit_cycles[4];      /* traversal cycles per unit (unit 0 only unless Sierpinski) */
    uint32_t unit_pixels[4];      /* covered pixels per unit */
    uint32_t cycles;              /* the command's total cost */
};

struct rast_model {
    uint32_t regs[RAST_MODEL_REGS];
    uint64_t (*clock)(void *ctx);          /* current time in cycles */
    void *clock_ctx;
    void *(*map)(uint32_t bus, uint32_t len); /* bus address -> pointer, NULL if not allowed */
    uint64_t free_at;        /* modelled time the last accepted command completes */
    uint32_t consumed;       /* ring offset up to which commands were taken */
    uint32_t cmd_index;      /* commands taken since reset */
    struct rast_model_stamp stamp[RAST_MODEL_STAMPS];
    uint32_t nstamps;
    struct rast_model_tri_stats last_tri;
};

/*
 * The setup unit's derivation alone (rast_setup.c): the TRI words for the TRI_V at w. 0, 1 when
 * it draws nothing (D == 0; tri untouched) or -error code (GUARD_BAND, BAD_CONFIG). Tests compare
 * it with firmware/setup's TRI word for word.
 */
int rast_setup_derive(const uint32_t *w, uint32_t tri[RAST_TRI_WORDS]);

/* Resets m (power-on state), with the default clock (timer_instret64) and map (dma_ptr). */
void rast_model_init(struct rast_model *m);

/* Overrides the clock (e.g. a test's own time). */
void rast_model_set_clock(struct rast_model *m, uint64_t (*clock)(void *ctx), void *ctx);

/* Register access by byte offset (word aligned; others read 0 / are ignored). */
uint32_t rast_model_read(struct rast_model *m, uint32_t off);
void rast_model_write(struct rast_model *m, uint32_t off, uint32_t val);

/* Host: the model behind hal_model_read32/write32 at RAST_MODEL_HOST_BASE (rast_host.c). */
#define RAST_MODEL_HOST_BASE 0x0a000000u
extern struct rast_model rast_host_model;

#endif /* MODEL_RAST_MODEL_H */
