/*
 * tests/target/check.h: the check macros of target tests (programs run under QEMU).
 *
 * Each CHECK prints one line, "ok N - ..." or "FAIL N - ... (file:line)"; check_done() prints the
 * closing "N passed, N failed" line that tests/run-tests.sh reads, and returns the failure count
 * for main() to return (semihosting turns it into QEMU's exit code).
 */
#ifndef TESTS_TARGET_CHECK_H
#define TESTS_TARGET_CHECK_H

void check_report(int ok, const char *file, int line, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
int check_done(void);

#define CHECK(cond, ...) check_report(!!(cond), __FILE__, __LINE__, __VA_ARGS__)

#endif /* TESTS_TARGET_CHECK_H */
