# boards/arty-a7/board.mk: Digilent Arty A7-35T/100T (Xilinx Artix-7) running the rast SoC
# described in boards/arty-a7/README.md: an rv32im soft core at 100 MHz, DDR3L main RAM at
# 0x40000000, the rasterizer at 0xf0000000, an NS16550A UART at 0xf0001000 on PLIC source 1.
BOARD_MARCH         := rv32im
BOARD_MABI          := ilp32
BOARD_CLOCK_HZ      := 100000000
BOARD_OSLIB         := dummyhost
BOARD_RAST_BASE     := 0xf0000000
BOARD_UART_BASE     := 0xf0001000
# The UART's own clock (the 16550's XIN), an MMCM output: 100 MHz x 48 / 5 / 5; at it the
# FT2232H's rates up to 12 Mbaud are within 0.2 %; 3 Mbaud at most with the 16-byte FIFO
# (the receive interrupt's load, boards/arty-a7/README.md "UART").
BOARD_UART_CLK      := 192000000
BOARD_UART_MAX_BAUD := 3000000
BOARD_UART_IRQ      := 1
BOARD_PLIC_BASE     := 0x0c000000
BOARD_FINISHER_BASE := 0
CONFIG_TRAP_EMU     := 0
# The board's own runtime: board_init (nothing to bring up) and _exit (dummyhost has none).
BOARD_SRC           := boards/fpga-common/board.c boards/fpga-common/exit.c
OPENOCD_CFG         := boards/arty-a7/openocd.cfg
RUNNER              := tests/jtag/openocd-load boards/arty-a7
# Bitstreams and SPI flash go through openFPGALoader (`make bitstream`, `make flash-spi`).
OPENFPGALOADER_BOARD ?= arty_a7_35t
# Persistent firmware: firmware.bin at this SPI flash offset; the SoC boot ROM copies up to
# BOARD_FW_FLASH_MAX bytes of it to 0x40000000 and jumps there.
BOARD_FW_FLASH_OFFSET := 0x00400000
BOARD_FW_FLASH_MAX    := 0x00200000
