# hal/hal.mk: the target HAL, linked into the firmware and every target test.
HAL_SRC += hal/trap_entry.S hal/trap.c hal/irq.c hal/trap_emu.c hal/timer.c hal/mmio.c hal/uart.c \
           hal/uart_stdio.c hal/init.c
