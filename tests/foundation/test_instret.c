/*
 * tests/foundation/test_instret.c: the instruction counter is exact and deterministic.
 *
 * A fixed asm loop of 1000 iterations (2 instructions each) must count exactly 2000 more than an
 * empty measurement. The program also prints "workload instret=N" for a fixed C workload;
 * tests/foundation/test-scripts.sh runs it twice and requires the same N.
 */
#include <stdint.h>
#include <stdio.h>

#include "hal/timer.h"
#include "tests/target/check.h"

static uint64_t
measure_loop(uint32_t iterations)
{
    uint64_t t0 = timer_instret64();

    __asm__ volatile("mv t0, %0\n"
                     "beqz t0, 2f\n"
                     "1: addi t0, t0, -1\n"
                     "bnez t0, 1b\n"
                     "2:\n" ::"r"(iterations)
                     : "t0");
    return timer_instret64() - t0;
}

static uint32_t
workload(void)
{
    uint32_t h = 2166136261u;

    for (uint32_t i = 0; i < 20000; i++) {
        h = (h ^ i) * 16777619u;
    }
    return h;
}

int
main(void)
{
    uint64_t base = measure_loop(0);
    uint64_t loop = measure_loop(1000);
    uint64_t t0, t1, c0, c1;
    uint32_t h;

    CHECK(loop - base == 2000, "1000 iterations of a 2-instruction loop count 2000 (got %lu)",
          (unsigned long)(loop - base));
    c0 = timer_cycles64();
    t0 = timer_instret64();
    h = workload();
    t1 = timer_instret64();
    c1 = timer_cycles64();
    CHECK(c1 - c0 >= t1 - t0, "mcycle advances at least as fast as minstret under icount");
    printf("workload instret=%lu hash=%08lx\n", (unsigned long)(t1 - t0), (unsigned long)h);
    return check_done();
}
