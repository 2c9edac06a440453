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
# Goldfish RTC (QEMU hw/riscv/virt.c memmap VIRT_RTC): the host's wall clock in ns, read for the
# link's boot id (hal/rtc.c).
BOARD_RTC_BASE      := 0x00101000
# CLINT (VIRT_CLINT): the machine timer that bounds the firmware's idle wfi (hal/idle.c); mtime
# ticks at the virt machine's timebase-frequency, 10 MHz.
BOARD_CLINT_BASE    := 0x02000000
BOARD_MTIME_HZ      := 10000000
CONFIG_TRAP_EMU     := 1
# The board's own runtime: board_init attaches the rasterizer model (model/, MODEL_SRC, set by
# model/model.mk: hence `=`) at BOARD_RAST_BASE.
BOARD_SRC            = boards/qemu-virt/board.c $(MODEL_SRC)
RUNNER              := boards/qemu-virt/run
