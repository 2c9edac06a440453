/*
 * hal/rtc.h: the board's real-time clock, read once at boot for the link's boot id
 * (firmware/main.c). Only boards whose board.mk sets BOARD_RTC_BASE have one: qemu-virt's
 * Goldfish RTC (host wall clock in nanoseconds, also under -icount, where the cycle counter
 * at boot is the same on every run). Arty A7 and ULX3S list none; their firmware lets the
 * link pick the boot id at the first HELLO (firmware/link/PROTOCOL.md "Handshake").
 */
#ifndef HAL_RTC_H
#define HAL_RTC_H

#include <stdint.h>

/* Nanoseconds of the RTC into *ns: 0, or -1 when the board has no RTC (*ns untouched). */
int rtc_read_ns(uint64_t *ns);

#endif /* HAL_RTC_H */
