/*
 * tests/target/check.h: the check convention of every test program, host and target (the one
 * check header; docs/TEAM.md "Tests"). Link tests/target/check.c (target tests get it from the
 * Makefile; host tests list it in their _SRC).
 *
 * Each CHECK prints one line, "ok N - ..." or "FAIL N - ... (file:line)", and returns its
 * condition (0 or 1), so a test can stop where later checks depend on this one:
 *     if (!CHECK(ref_render(&sc, &img) == 0, "the scene renders")) return;
 * check_done() prints the closing "N passed, N failed" line that tests/run-tests.sh reads and
 * returns the exit code for main() to return: the failure count, capped at 125 (on the target,
 * semihosting turns it into QEMU's exit code). Random inputs come from tests/target/rng.h.
 */
#ifndef TESTS_TARGET_CHECK_H
#define TESTS_TARGET_CHECK_H

int check_report(int ok, const char *file, int line, const char *fmt, ...)
    __attribute__((format(printf, 4, 5)));
int check_done(void);

#define CHECK(cond, ...) check_report(!!(cond), __FILE__, __LINE__, __VA_ARGS__)

#endif /* TESTS_TARGET_CHECK_H */
