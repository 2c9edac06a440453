/*
 * hal/rtc.c: the Goldfish RTC read (hal/rtc.h). Register layout (QEMU hw/rtc/goldfish_rtc.c,
 * Android's goldfish RTC): TIME_LOW at +0x00, TIME_HIGH at +0x04, nanoseconds since the epoch;
 * reading TIME_LOW latches TIME_HIGH, so low is read first.
 */
#include "hal/rtc.h"

#include "hal/mmio.h"

#define GOLDFISH_TIME_LOW  0x00u
#define GOLDFISH_TIME_HIGH 0x04u

int
rtc_read_ns(uint64_t *ns)
{
#ifdef BOARD_RTC_BASE
    uint32_t lo = mmio_read32(BOARD_RTC_BASE + GOLDFISH_TIME_LOW);
    uint32_t hi = mmio_read32(BOARD_RTC_BASE + GOLDFISH_TIME_HIGH);

    *ns = (uint64_t)hi << 32 | lo;
    return 0;
#else
    (void)ns;
    return -1;
#endif
}
