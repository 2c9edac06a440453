/*
 * tests/jtag/jtag_boot.c: the small image the JTAG tests (tests/jtag/run.sh) load through the
 * debug-module model, dump, and boot in QEMU. It checks that what the debugger loaded is the
 * image the linker made: a 4 KiB read-only table whose entries follow a formula, an initialized
 * .data word (copied by crt0 from its load address), and .bss (which the model leaves filled
 * with a pattern, so crt0 must clear it). One flipped bit in the load fails a check.
 * It also runs on its own under QEMU, like every target test.
 */
#include <stdint.h>
#include <stdio.h>

#include "tests/target/check.h"

/* Entry i of the table: a multiplicative hash, so no two neighbours are equal. */
#define F(i)     ((uint32_t)((i) * 2654435761u) ^ 0x5a5a5a5au)
#define R4(i)    F(i), F((i) + 1), F((i) + 2), F((i) + 3)
#define R16(i)   R4(i), R4((i) + 4), R4((i) + 8), R4((i) + 12)
#define R64(i)   R16(i), R16((i) + 16), R16((i) + 32), R16((i) + 48)
#define R256(i)  R64(i), R64((i) + 64), R64((i) + 128), R64((i) + 192)
#define R1024(i) R256(i), R256((i) + 256), R256((i) + 512), R256((i) + 768)

#define TABLE_WORDS 1024u

static const uint32_t table[TABLE_WORDS] = {R1024(0u)};
static uint32_t data_word = 0x13572468u;
static uint32_t bss_words[64];

int
main(void)
{
    /* Read through volatile pointers so the compiler cannot fold the checks into constants. */
    const volatile uint32_t *t = table;
    const volatile uint32_t *d = &data_word;
    const volatile uint32_t *b = bss_words;
    uint32_t bad = 0, nonzero = 0;

    printf("jtag_boot: running from %p\n", (void *)main);
    for (uint32_t i = 0; i < TABLE_WORDS; i++) {
        bad += t[i] != F(i);
    }
    CHECK(bad == 0, "read-only table intact (%u of %u words differ)", (unsigned)bad,
          (unsigned)TABLE_WORDS);
    CHECK(*d == 0x13572468u, ".data initialized from its load image (0x%08x)", (unsigned)*d);
    for (uint32_t i = 0; i < 64; i++) {
        nonzero += b[i] != 0;
    }
    CHECK(nonzero == 0, ".bss cleared (%u of 64 words non-zero)", (unsigned)nonzero);
    return check_done();
}
