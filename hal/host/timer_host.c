/*
 * hal/host/timer_host.c: the host stand-in for hal/timer.h. Deterministic: each call advances the
 * counter by one, so bounded polls terminate and tests do not depend on the host's speed.
 */
#include "hal/timer.h"

static uint64_t host_ticks;

uint64_t
timer_instret64(void)
{
    return ++host_ticks;
}

uint32_t
timer_instret32(void)
{
    return (uint32_t)++host_ticks;
}

uint64_t
timer_cycles64(void)
{
    return ++host_ticks;
}
