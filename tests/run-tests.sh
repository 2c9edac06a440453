#!/usr/bin/env bash
# tests/run-tests.sh KIND:PATH...: runs every test program and sums their checks.
#
# KIND is host (run directly), target (tests/run-qemu) or script (bash). A program's checks are
# read from its closing line "N passed, N failed" (tests/target/check.h prints it; scripts print
# their own); a program that prints none counts as one check, passed when its exit code is 0. A
# program whose exit code is non-zero but reports no failure counts one failure more. Prints one
# line per program, the output of failing programs, and closes with the total "N passed, N
# failed"; exits 1 on any failure. TEST_FILTER=regex runs only matching paths.
set -u
total_pass=0
total_fail=0
log_dir=${O:-build}/test-logs
mkdir -p "$log_dir"
for entry in "$@"; do
    kind=${entry%%:*}
    path=${entry#*:}
    if [ -n "${TEST_FILTER:-}" ] && ! [[ $path =~ $TEST_FILTER ]]; then
        continue
    fi
    log="$log_dir/$(echo "$path" | tr '/' '_').log"
    case $kind in
        host)   timeout "${TEST_TIMEOUT:-600}" "$path" >"$log" 2>&1 </dev/null ;;
        target) "$(dirname "$0")/run-qemu" "$path" >"$log" 2>&1 ;;
        script) timeout "${TEST_TIMEOUT:-600}" bash "$path" >"$log" 2>&1 </dev/null ;;
        *) echo "run-tests: unknown kind in $entry" >&2; exit 2 ;;
    esac
    rc=$?
    line=$(grep -aE '^([A-Za-z-]+: )?[0-9]+ passed, [0-9]+ failed' "$log" | tail -n 1)
    if [ -n "$line" ]; then
        p=$(echo "$line" | sed -E 's/^([A-Za-z-]+: )?([0-9]+) passed, ([0-9]+) failed.*/\2/')
        f=$(echo "$line" | sed -E 's/^([A-Za-z-]+: )?([0-9]+) passed, ([0-9]+) failed.*/\3/')
    else
        if [ $rc -eq 0 ]; then p=1; f=0; else p=0; f=1; fi
    fi
    if [ $rc -ne 0 ] && [ "$f" -eq 0 ]; then
        f=1
    fi
    total_pass=$((total_pass + p))
    total_fail=$((total_fail + f))
    if [ "$f" -eq 0 ]; then
        printf 'PASS  %-60s %d\n' "$path" "$p"
    else
        printf 'FAIL  %-60s %d passed, %d failed (exit %d)\n' "$path" "$p" "$f" "$rc"
        grep -a -E 'FAIL|rror|Assert|FAULT' "$log" | head -n 20 | sed 's/^/      /'
        echo "      (full log: $log)"
    fi
done
echo "$total_pass passed, $total_fail failed"
[ "$total_fail" -eq 0 ]
