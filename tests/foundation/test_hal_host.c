/*
 * tests/foundation/test_hal_host.c: the host side of the MMIO seam.
 *
 * With -DHAL_MMIO_MODEL the accessors must reach hal_model_read32/write32 (provided here as a
 * tiny register file), byte accesses must touch only their lane, and mmio_poll32 must end both
 * ways: success when the value appears, -ETIMEDOUT (bounded) when it never does. The bit helpers
 * are checked at their edges.
 */
#include <errno.h>
#include <stdint.h>

#include "hal/bits.h"
#include "hal/mmio.h"
#include "tests/target/check.h"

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
test_bits_edges(void)
{
    CHECK(BIT(31) == 0x80000000u, "bits_edges: BIT(31) == 0x80000000u");
    CHECK(GENMASK(31, 0) == 0xffffffffu, "bits_edges: GENMASK(31, 0) == 0xffffffffu");
    CHECK(GENMASK(7, 4) == 0xf0u, "bits_edges: GENMASK(7, 4) == 0xf0u");
    /* out-of-field bits are cut */
    CHECK(FIELD_PREP(GENMASK(7, 4), 0x1f) == 0xf0u,
          "bits_edges: FIELD_PREP(GENMASK(7, 4), 0x1f) == 0xf0u");
    CHECK(FIELD_GET(GENMASK(15, 8), 0x1234u) == 0x12u,
          "bits_edges: FIELD_GET(GENMASK(15, 8), 0x1234u) == 0x12u");
    CHECK(FIELD_MAX(GENMASK(3, 1)) == 7u, "bits_edges: FIELD_MAX(GENMASK(3, 1)) == 7u");
}

static void
test_accessors_reach_the_model(void)
{
    mmio_write32(0x100, 0x11223344u);
    CHECK(mmio_read32(0x100) == 0x11223344u,
          "accessors_reach_the_model: mmio_read32(0x100) == 0x11223344u");
    mmio_write8(0x101, 0xaa);
    CHECK(regs[0] == 0x1122aa44u, "accessors_reach_the_model: regs[0] == 0x1122aa44u");
    CHECK(mmio_read8(0x103) == 0x11u, "accessors_reach_the_model: mmio_read8(0x103) == 0x11u");
    uint32_t src[3] = {1, 2, 3};
    mmio_write32_rep(0x104, src, 3);
    /* the FIFO register saw the values in order; the last stays */
    CHECK(regs[1] == 3u, "accessors_reach_the_model: regs[1] == 3u");
}

static void
test_poll_succeeds_and_times_out(void)
{
    reads = 0;
    reads_until_ready = 5;
    CHECK(mmio_poll32(0x100 + 12, 1, 1, 1000) == 0,
          "poll_succeeds_and_times_out: mmio_poll32(0x100 + 12, 1, 1, 1000) == 0");
    reads = 0;
    reads_until_ready = 1000000;
    CHECK(mmio_poll32(0x100 + 12, 1, 1, 100) == -ETIMEDOUT,
          "poll_succeeds_and_times_out: mmio_poll32(0x100 + 12, 1, 1, 100) == -ETIMEDOUT");
    /* bounded: about one read per counter tick */
    CHECK(reads < 200, "poll_succeeds_and_times_out: reads < 200");
}

int
main(void)
{
    test_bits_edges();
    test_accessors_reach_the_model();
    test_poll_succeeds_and_times_out();
    return check_done();
}
