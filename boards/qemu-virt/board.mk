# boards/qemu-virt/board.mk: QEMU `virt` (qemu-system-riscv32 7.2), the board CI and the demo use.
# The rasterizer is the C model in model/, reached by trap-and-emulate at 0x0a000000 (an
# unmapped hole that faults precisely; the PCIe windows read 0xffffffff and must not be used).
BOARD_MARCH         := rv32imac
BOARD_MABI          := ilp32
# Under -icount shift=0 one retired instruction is 1 ns of virtual time: a 1 GHz, CPI 1 core.
BOARD_CLOCK_HZ      := 1000000000
BOARD_OSLIB         := semihost
BOARD_RAST_BASE     := 0x0a000000
BOARD_UART_BASE     := 0x10000000
BOARD_UART_CLK      := 3686400
BOARD_UART_IRQ      := 10
BOARD_PLIC_BASE     := 0x0c000000
BOARD_FINISHER_BASE := 0x00100000
CONFIG_TRAP_EMU     := 1
# The board's own runtime: board_init attaches the rasterizer model (model/, MODEL_SRC, set by
# model/model.mk: hence `=`) at BOARD_RAST_BASE.
BOARD_SRC            = boards/qemu-virt/board.c $(MODEL_SRC)
RUNNER              := boards/qemu-virt/run
