# hal/rtc.mk: the board's RTC (hal/rtc.c), present where board.mk sets BOARD_RTC_BASE.
HAL_SRC   += hal/rtc.c
BOARD_DEFS += $(if $(BOARD_RTC_BASE),-DBOARD_RTC_BASE=$(BOARD_RTC_BASE)u)
