/*
 * boards/fpga-common/board.c: board_init() of the FPGA boards (arty-a7, ulx3s). There is nothing
 * to bring up: the rasterizer, UART and PLIC are the SoC's own, at the addresses in board.mk.
 */
#include "hal/board.h"

int
board_init(void)
{
    return 0;
}
