# tests/tristream/lib.sh - shared helpers of the tristream script tests (sourced).
#
# check DESC CMD...   runs CMD, prints "ok N - DESC" or "FAIL N - DESC"; finish prints the
# closing "N passed, N failed" line and exits with the failure count. expect_rc RC DESC CMD...
# checks an exit code and keeps stderr in $ERR for further checks.
HOSTBUILD=${HOSTBUILD:-build/host}
TS=$HOSTBUILD/tristream
FAKEDEV=$HOSTBUILD/fakedev
MODELS=/usr/share/assimp/models
WORK=$(mktemp -d /tmp/tristream-test.XXXXXX)
PASS=0
FAIL=0
N=0
trap '[ -n "${KEEP_WORK:-}" ] || rm -rf "$WORK"; for p in $(jobs -p); do kill "$p" 2>/dev/null; done' EXIT

report() { # ok? desc
    N=$((N + 1))
    if [ "$1" = 0 ]; then PASS=$((PASS + 1)); echo "ok $N - $2"; else FAIL=$((FAIL + 1)); echo "FAIL $N - $2"; fi
}
check() {
    local desc=$1; shift
    if "$@"; then report 0 "$desc"; else report 1 "$desc"; fi
}
expect_rc() { # rc desc cmd...
    local want=$1 desc=$2 rc; shift 2
    "$@" >"$WORK/out" 2>"$WORK/err"; rc=$?
    ERR=$(cat "$WORK/err")
    if [ "$rc" = "$want" ]; then report 0 "$desc (exit $rc)"; else report 1 "$desc (exit $rc, want $want): $ERR"; fi
}
err_has() { # desc pattern: the last expect_rc's stderr matches
    if grep -qE -- "$2" "$WORK/err"; then report 0 "$1"; else report 1 "$1: stderr was: $ERR"; fi
}
finish() {
    echo "$PASS passed, $FAIL failed"
    exit $((FAIL > 125 ? 125 : FAIL))
}
