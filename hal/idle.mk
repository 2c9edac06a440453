# hal/idle.mk: wfi until an interrupt or a machine-timer deadline (hal/idle.c), where board.mk
# sets BOARD_CLINT_BASE and BOARD_MTIME_HZ (elsewhere idle_wait_us returns at once).
HAL_SRC    += hal/idle.c
BOARD_DEFS += -DBOARD_CLINT_BASE=$(or $(BOARD_CLINT_BASE),0)u \
              $(if $(BOARD_MTIME_HZ),-DBOARD_MTIME_HZ=$(BOARD_MTIME_HZ)u)
