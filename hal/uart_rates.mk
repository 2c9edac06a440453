# hal/uart_rates.mk: the 16550 divisor and rate tables (hal/uart_rates.c) and the board's bridge
# limit BOARD_UART_MAX_BAUD (board.mk; 0 or unset: only the divisor's 2 % decides).
HAL_SRC    += hal/uart_rates.c
BOARD_DEFS += -DBOARD_UART_MAX_BAUD=$(or $(BOARD_UART_MAX_BAUD),0)u
