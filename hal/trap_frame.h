/*
 * hal/trap_frame.h: the registers hal/trap_entry.S saves on the trap stack, as the C side of a
 * trap sees them. A header of its own so that trap-and-emulate (hal/trap_emu.c), which reads and
 * writes them, needs nothing from the dispatch above it (hal/trap.c).
 */
#ifndef HAL_TRAP_FRAME_H
#define HAL_TRAP_FRAME_H

#include <stdint.h>

/* x[0] holds minstret at entry (x0 needs no saving), x[2] the interrupted sp. */
struct trap_frame {
    uint32_t x[32];
};

#endif /* HAL_TRAP_FRAME_H */
