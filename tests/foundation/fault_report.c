/*
 * tests/foundation/fault_report.c: touches an address nothing claims, with no fault hook, so the
 * default report must print mcause/mepc/mtval and end the program with exit code 0x7f.
 * tests/foundation/test-scripts.sh checks both; run alone, this program "fails" on purpose.
 */
#include <stdint.h>
#include <stdio.h>

int
main(void)
{
    volatile uint32_t *hole = (volatile uint32_t *)0x0a200000u;

    printf("touching 0x0a200000\n");
    return (int)*hole; /* never returns: the trap handler reports and exits */
}
