/*
 * hal/board.h: what each board's own file (boards/<board>/board.c, listed by BOARD_SRC in its
 * board.mk) gives the HAL. hal_init() (hal/init.c) calls board_init() once before main(), after
 * the trap vector is installed and before any driver runs.
 */
#ifndef HAL_BOARD_H
#define HAL_BOARD_H

/*
 * Brings up what the board itself provides: on qemu-virt the emulated devices (the rasterizer
 * model); on the FPGA boards nothing, their peripherals are the SoC's. 0 or -errno.
 */
int board_init(void);

#endif /* HAL_BOARD_H */
