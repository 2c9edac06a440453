# boards/ulx3s/board.mk: Radiona ULX3S (Lattice ECP5 12F/25F/45F/85F) running the rast SoC
# described in boards/ulx3s/README.md: an rv32im soft core at 50 MHz, SDRAM main RAM at
# 0x40000000, the rasterizer at 0xf0000000, an NS16550A UART at 0xf0001000 on PLIC source 1.
BOARD_MARCH         := rv32im
BOARD_MABI          := ilp32
BOARD_CLOCK_HZ      := 50000000
BOARD_OSLIB         := dummyhost
BOARD_RAST_BASE     := 0xf0000000
BOARD_UART_BASE     := 0xf0001000
# The UART's own clock (the 16550's XIN), from a second PLL: 25 MHz x 23 / 3; at it
# the FT231X's rates up to 3 Mbaud are within 0.2 % (boards/ulx3s/README.md "UART").
BOARD_UART_CLK      := 191666667
BOARD_UART_MAX_BAUD := 3000000
BOARD_UART_IRQ      := 1
BOARD_PLIC_BASE     := 0x0c000000
BOARD_FINISHER_BASE := 0
CONFIG_TRAP_EMU     := 0
# The board's own runtime: board_init (nothing to bring up) and _exit (dummyhost has none).
BOARD_SRC           := boards/fpga-common/board.c boards/fpga-common/exit.c
OPENOCD_CFG         := boards/ulx3s/openocd.cfg
RUNNER              := tests/jtag/openocd-load boards/ulx3s
# Bitstreams and SPI flash go through openFPGALoader (`make bitstream`, `make flash-spi`).
OPENFPGALOADER_BOARD ?= ulx3s
# Persistent firmware: firmware.bin at this SPI flash offset; the SoC boot ROM copies up to
# BOARD_FW_FLASH_MAX bytes of it to 0x40000000 and jumps there.
BOARD_FW_FLASH_OFFSET := 0x00300000
BOARD_FW_FLASH_MAX    := 0x00100000
