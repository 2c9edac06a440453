/*
 * tests/foundation/test_hal_host.c: the host side of the MMIO seam (cmocka).
 *
 * With -DHAL_MMIO_MODEL the accessors must reach hal_model_read32/write32 (provided here as a
 * tiny register file), byte accesses must touch only their lane, and mmio_poll32 must end both
 * ways: success when the value appears, -ETIMEDOUT (bounded) when it never does. The bit helpers
 * are checked at their edges.
 */
#include <errno.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>

#include <cmocka.h>

#include "hal/bits.h"
#include "hal/mmio.h"

static uint32_t regs[4];
static unsigned reads_until_ready;
static unsigned reads;

uint32_t
hal_model_read32(uintptr_t addr)
{
    reads++;
    if (addr == 0x100 + 12) {
        return reads >= reads_until_ready ? 1u : 0u;
    }
    return regs[(addr - 0x100) / 4];
}

void
hal_model_write32(uintptr_t addr, uint32_t val)
{
    regs[(addr - 0x100) / 4] = val;
}

static void
test_bits_edges(void **state)
{
    (void)state;
    assert_int_equal(BIT(31), 0x80000000u);
    assert_int_equal(GENMASK(31, 0), 0xffffffffu);
    assert_int_equal(GENMASK(7, 4), 0xf0u);
    assert_int_equal(FIELD_PREP(GENMASK(7, 4), 0x1f), 0xf0u); /* out-of-field bits are cut */
    assert_int_equal(FIELD_GET(GENMASK(15, 8), 0x1234u), 0x12u);
    assert_int_equal(FIELD_MAX(GENMASK(3, 1)), 7u);
}

static void
test_accessors_reach_the_model(void **state)
{
    (void)state;
    mmio_write32(0x100, 0x11223344u);
    assert_int_equal(mmio_read32(0x100), 0x11223344u);
    mmio_write8(0x101, 0xaa);
    assert_int_equal(regs[0], 0x1122aa44u);
    assert_int_equal(mmio_read8(0x103), 0x11u);
    uint32_t src[3] = {1, 2, 3};
    mmio_write32_rep(0x104, src, 3);
    assert_int_equal(regs[1], 3u); /* the FIFO register saw the values in order; the last stays */
}

static void
test_poll_succeeds_and_times_out(void **state)
{
    (void)state;
    reads = 0;
    reads_until_ready = 5;
    assert_int_equal(mmio_poll32(0x100 + 12, 1, 1, 1000), 0);
    reads = 0;
    reads_until_ready = 1000000;
    assert_int_equal(mmio_poll32(0x100 + 12, 1, 1, 100), -ETIMEDOUT);
    assert_true(reads < 200); /* bounded: about one read per counter tick */
}

int
main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bits_edges),
        cmocka_unit_test(test_accessors_reach_the_model),
        cmocka_unit_test(test_poll_succeeds_and_times_out),
    };

    return cmocka_run_group_tests(tests, NULL, NULL);
}
