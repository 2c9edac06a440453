# tests/bench/check.sh - the bench's script tests' checks (sourced by quick.sh, retained.sh).
#
# check DESCRIPTION COMMAND...: runs COMMAND, prints "ok DESCRIPTION" or "FAIL DESCRIPTION" and
# counts it; done_ prints the closing "N passed, N failed" line (tests/run-tests.sh reads it)
# and exits non-zero on any failure.
pass=0
fail=0
check() {
    d=$1
    shift
    if "$@"; then
        echo "ok $d"
        pass=$((pass + 1))
    else
        echo "FAIL $d"
        fail=$((fail + 1))
    fi
}
done_() {
    echo "$pass passed, $fail failed"
    [ "$fail" -eq 0 ]
    exit $?
}
