/*
 * tests/target/check.c: counters and output of the target test checks (see check.h).
 */
#include "tests/target/check.h"

#include <stdarg.h>
#include <stdio.h>

static int passed, failed;

int
check_report(int ok, const char *file, int line, const char *fmt, ...)
{
    va_list ap;

    if (ok) {
        passed++;
    } else {
        failed++;
    }
    printf("%s %d - ", ok ? "ok" : "FAIL", passed + failed);
    va_start(ap, fmt);
    vprintf(fmt, ap);
    va_end(ap);
    if (ok) {
        printf("\n");
    } else {
        printf(" (%s:%d)\n", file, line);
    }
    return ok;
}

int
check_done(void)
{
    printf("%d passed, %d failed\n", passed, failed);
    return failed > 125 ? 125 : failed;
}
