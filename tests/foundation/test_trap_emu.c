/*
 * tests/foundation/test_trap_emu.c: trap-and-emulate on qemu-virt, instruction by instruction.
 *
 * A small test device at 0x0a000000 (a 16-byte register file plus counters of the accesses it
 * saw) is attached in place of the board's rasterizer model; every load and store width, sign, the 32-bit and compressed encodings
 * (including the sp-relative ones, with sp pointing at the device), rd = x0, the fault report of
 * an unclaimed address, and the exact instruction accounting are checked.
 */
#include <stdint.h>
#include <stdio.h>
#include <string.h>

#include "hal/timer.h"
#include "hal/trap.h"
#include "hal/trap_emu.h"
#include "tests/target/check.h"

#define DEV_BASE 0x0a000000u
#define DEV_SIZE 0x100u

struct testdev {
    uint8_t regs[DEV_SIZE];
    unsigned reads, writes;
    uint32_t last_off;
    unsigned last_bytes;
};

static struct testdev dev;

static uint32_t
dev_read(void *ctx, uint32_t off, unsigned bytes)
{
    struct testdev *d = ctx;
    uint32_t v = 0;

    d->reads++;
    d->last_off = off;
    d->last_bytes = bytes;
    for (unsigned i = 0; i < bytes; i++) {
        v |= (uint32_t)d->regs[off + i] << (8 * i);
    }
    return v;
}

static void
dev_write(void *ctx, uint32_t off, unsigned bytes, uint32_t val)
{
    struct testdev *d = ctx;

    d->writes++;
    d->last_off = off;
    d->last_bytes = bytes;
    for (unsigned i = 0; i < bytes; i++) {
        d->regs[off + i] = (uint8_t)(val >> (8 * i));
    }
}

static const struct emu_device testdev_desc = {
    .base = DEV_BASE, .size = DEV_SIZE, .ctx = &dev, .read = dev_read, .write = dev_write,
};

static struct trap_fault last_fault;
static volatile unsigned faults;

static int
record_fault(const struct trap_fault *f)
{
    last_fault = *f;
    faults++;
    return 1; /* skip the instruction and go on */
}

static void
set_word(uint32_t off, uint32_t v)
{
    memcpy(&dev.regs[off], &v, 4);
}

static uint32_t
get_word(uint32_t off)
{
    uint32_t v;

    memcpy(&v, &dev.regs[off], 4);
    return v;
}

#define LOAD32(insn, addr)                                                                        \
    ({                                                                                            \
        uint32_t v_;                                                                              \
        __asm__ volatile(".option push\n.option norvc\n" insn " %0, 0(%1)\n.option pop"           \
                         : "=r"(v_)                                                               \
                         : "r"(addr)                                                              \
                         : "memory");                                                             \
        v_;                                                                                       \
    })
#define STORE32(insn, val, addr)                                                                  \
    __asm__ volatile(".option push\n.option norvc\n" insn " %0, 0(%1)\n.option pop"               \
                     :                                                                            \
                     : "r"(val), "r"(addr)                                                        \
                     : "memory")

static void
test_widths_and_signs(void)
{
    uintptr_t a = DEV_BASE + 0x10;

    set_word(0x10, 0x8081f2f3u);
    CHECK(LOAD32("lw", a) == 0x8081f2f3u, "lw loads the whole word");
    CHECK(LOAD32("lb", a) == 0xfffffff3u, "lb sign-extends 0xf3");
    CHECK(LOAD32("lbu", a) == 0xf3u, "lbu zero-extends 0xf3");
    CHECK(LOAD32("lh", a) == 0xfffff2f3u, "lh sign-extends 0xf2f3");
    CHECK(LOAD32("lhu", a) == 0xf2f3u, "lhu zero-extends 0xf2f3");
    CHECK(LOAD32("lb", a + 3) == 0xffffff80u && dev.last_off == 0x13 && dev.last_bytes == 1,
          "lb at offset 3 reads one byte there");
    CHECK(LOAD32("lh", a + 2) == 0xffff8081u && dev.last_bytes == 2, "lh at offset 2");
    set_word(0x14, 0x00007f7fu);
    CHECK(LOAD32("lb", a + 4) == 0x7fu && LOAD32("lh", a + 4) == 0x7f7fu,
          "positive byte and half stay positive");

    set_word(0x20, 0);
    STORE32("sw", 0xcafef00du, DEV_BASE + 0x20);
    CHECK(get_word(0x20) == 0xcafef00du && dev.last_bytes == 4, "sw stores the word");
    STORE32("sb", 0x11223344u, DEV_BASE + 0x21);
    CHECK(get_word(0x20) == 0xcafe440du && dev.last_bytes == 1, "sb stores only the low byte");
    STORE32("sh", 0xaabbccddu, DEV_BASE + 0x22);
    CHECK(get_word(0x20) == 0xccdd440du && dev.last_bytes == 2, "sh stores only the low half");
}

/* c.lw/c.sw need registers x8..x15; local register variables are set right before each asm
 * because a function call in between may clobber them (GCC documents no guarantee otherwise). */
static uint32_t
c_lw(uint32_t addr)
{
    register uint32_t base __asm__("a1") = addr;
    register uint32_t val __asm__("a0");

    __asm__ volatile(".option push\n.option rvc\nc.lw a0, 4(a1)\n.option pop"
                     : "=r"(val)
                     : "r"(base)
                     : "memory");
    return val;
}

static void
c_sw(uint32_t addr, uint32_t v)
{
    register uint32_t base __asm__("a1") = addr;
    register uint32_t val __asm__("a0") = v;

    __asm__ volatile(".option push\n.option rvc\nc.sw a0, 8(a1)\n.option pop" ::"r"(val), "r"(base)
                     : "memory");
}

static void
test_compressed(void)
{
    set_word(0x34, 0x12345678u);
    CHECK(c_lw(DEV_BASE + 0x30) == 0x12345678u, "c.lw (rd' = a0, rs1' = a1)");
    c_sw(DEV_BASE + 0x30, 0x0badc0deu);
    CHECK(get_word(0x38) == 0x0badc0deu, "c.sw (rs2' = a0)");

    /* sp-relative forms: sp points at the device for two instructions. The trap handler runs
     * on its own stack (mscratch), so this is safe; interrupts are masked meanwhile. */
    uint32_t loaded = 0, stored = 0x5eed1234u;

    set_word(0x40, 0x600dcafeu);
    __asm__ volatile("csrci mstatus, 8\n"
                     "mv t1, sp\n"
                     "mv sp, %1\n"
                     ".option push\n.option rvc\n"
                     "c.lwsp t2, 0(sp)\n"
                     "c.swsp %2, 4(sp)\n"
                     ".option pop\n"
                     "mv sp, t1\n"
                     "mv %0, t2\n"
                     "csrsi mstatus, 8\n"
                     : "=r"(loaded)
                     : "r"(DEV_BASE + 0x40), "r"(stored)
                     : "t1", "t2", "memory");
    CHECK(loaded == 0x600dcafeu, "c.lwsp with sp on the device");
    CHECK(get_word(0x44) == 0x5eed1234u, "c.swsp with sp on the device");
}

static void
test_rd_zero(void)
{
    unsigned before = dev.reads;

    __asm__ volatile(".option push\n.option norvc\nlw x0, 0(%0)\n.option pop" ::"r"(DEV_BASE)
                     : "memory");
    CHECK(dev.reads == before + 1, "lw x0 still performs the device read");
}

static void
test_unclaimed_fault(void)
{
    volatile uint32_t *hole = (volatile uint32_t *)(DEV_BASE + 0x10000u);
    uint32_t v;

    trap_set_fault_hook(record_fault);
    faults = 0;
    v = *hole;
    (void)v;
    __asm__ volatile("" ::: "memory"); /* the hook ran inside the trap: reload what it wrote */
    CHECK(faults == 1 && last_fault.mcause == 5 && last_fault.mtval == DEV_BASE + 0x10000u,
          "unclaimed load reports mcause 5 and mtval (got %u, 0x%08lx)", (unsigned)last_fault.mcause,
          (unsigned long)last_fault.mtval);
    *hole = 1;
    __asm__ volatile("" ::: "memory");
    CHECK(faults == 2 && last_fault.mcause == 7 && last_fault.mepc != 0,
          "unclaimed store reports mcause 7 (got %u)", (unsigned)last_fault.mcause);
    /* The first word past the device's end is not the device's. */
    v = LOAD32("lw", DEV_BASE + DEV_SIZE);
    __asm__ volatile("" ::: "memory");
    CHECK(faults == 3 && last_fault.mtval == DEV_BASE + DEV_SIZE,
          "the word just past the device's end faults (faults %u)", faults);
    trap_set_fault_hook(NULL);
}

static void
test_attach_rules(void)
{
    static const struct emu_device overlap = {
        .base = DEV_BASE + 0x80, .size = 0x10, .read = dev_read, .write = dev_write,
    };

    CHECK(emu_attach(&overlap) != 0, "an overlapping device is refused");
    CHECK(emu_attach(NULL) != 0, "a NULL device is refused");
}

/* 100 loads in a fixed asm loop: from RAM, then from the device. The emulation overhead must be
 * subtracted exactly, so both cost the same number of counted instructions. */
static uint64_t
count_loads(uintptr_t addr)
{
    uint64_t t0 = timer_instret64();

    __asm__ volatile("li t0, 100\n"
                     "1: lw t1, 0(%0)\n"
                     "addi t0, t0, -1\n"
                     "bnez t0, 1b\n" ::"r"(addr)
                     : "t0", "t1", "memory");
    return timer_instret64() - t0;
}

static void
test_accounting(void)
{
    static volatile uint32_t ram_word;
    uint64_t ram = count_loads((uintptr_t)&ram_word);
    uint64_t before = emu_overhead_instret();
    uint64_t emu = count_loads(DEV_BASE);

    printf("trap-and-emulate round trip: %lu instructions per access (excluded from counts)\n",
           (unsigned long)((emu_overhead_instret() - before) / 100u));

    CHECK(ram == emu, "emulated loads cost what RAM loads cost (%lu vs %lu instructions)",
          (unsigned long)emu, (unsigned long)ram);
    CHECK(emu_overhead_instret() > 100u * 100u, "the overhead counter grew (%lu)",
          (unsigned long)emu_overhead_instret());
}

int
main(void)
{
    /* The board's init (boards/qemu-virt/board.c) attached the rasterizer model here. */
    CHECK(emu_attach(&testdev_desc) != 0, "0x0a000000 is already the board's rasterizer model");
    emu_detach_all();
    CHECK(emu_attach(&testdev_desc) == 0, "attach the test device");
    test_widths_and_signs();
    test_compressed();
    test_rd_zero();
    test_unclaimed_fault();
    test_attach_rules();
    test_accounting();
    return check_done();
}
