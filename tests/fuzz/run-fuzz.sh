#!/usr/bin/env bash
# tests/fuzz/run-fuzz.sh: runs every libFuzzer harness for a bounded time with a fixed seed,
# starting from the committed corpus tests/fuzz/corpus/<h> (read-only here) and the regression
# inputs tests/fuzz/regress/<h>. One check per harness: it passes when the fuzzer finishes its
# time without a crash, a sanitizer report, a harness invariant failure, a timeout (an input
# taking more than FUZZ_INPUT_TIMEOUT s) or running out of memory.
#
# Environment: HOSTBUILD (where the fuzzers are), O, FUZZ_TEST_SECONDS (per harness; default
# 10), FUZZ_SEED (default 1), FUZZ_HARNESSES (default: every tests/fuzz/fz_*.c),
# FUZZ_KEEP=1 (make fuzz: keep new inputs in $O/fuzz/corpus/<h> for the next run).
# A finding is copied to $O/fuzz/findings/<h>/; turn it into a regression input with
#   cp $O/fuzz/findings/<h>/crash-* tests/fuzz/regress/<h>/   (then fix the bug).
set -u
cd "$(dirname "$0")/../.."
HOSTBUILD=${HOSTBUILD:-build/host}
O=${O:-build}
secs=${FUZZ_TEST_SECONDS:-10}
seed=${FUZZ_SEED:-1}
itimeout=${FUZZ_INPUT_TIMEOUT:-5}
if [ -z "${FUZZ_HARNESSES:-}" ]; then
    FUZZ_HARNESSES=$(ls tests/fuzz/fz_*.c | sed -e 's|.*/fz_||' -e 's|\.c$||')
fi
pass=0
fail=0
for h in $FUZZ_HARNESSES; do
    bin=$HOSTBUILD/fuzz/fz_$h
    corpus=tests/fuzz/corpus/$h
    regress=tests/fuzz/regress/$h
    findings=$O/fuzz/findings/$h
    log=$O/fuzz/logs/$h.log
    if [ "${FUZZ_KEEP:-0}" = 1 ]; then
        work=$O/fuzz/corpus/$h
    else
        work=$(mktemp -d "${TMPDIR:-/tmp}/fuzz-$h.XXXXXX")
    fi
    mkdir -p "$work" "$findings" "$(dirname "$log")"
    if [ ! -x "$bin" ] || [ ! -d "$corpus" ]; then
        echo "FAIL fuzz $h: missing $bin or $corpus"
        fail=$((fail + 1))
        continue
    fi
    dict=()
    if [ -f "tests/fuzz/dict/$h.dict" ]; then
        dict=(-dict="tests/fuzz/dict/$h.dict")
    fi
    dirs=("$work" "$corpus")
    if [ -d "$regress" ]; then
        dirs+=("$regress")
    fi
    # The first directory receives new inputs; the committed ones are only read.
    "$bin" -seed="$seed" -max_total_time="$secs" -timeout="$itimeout" -rss_limit_mb=1536 \
        -max_len=4096 -print_final_stats=1 -close_fd_mask=2 -artifact_prefix="$findings/" \
        "${dict[@]}" "${dirs[@]}" >"$log" 2>&1
    rc=$?
    runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -n 1)
    cov=$(grep -aoE 'cov: [0-9]+ ft: [0-9]+' "$log" | tail -n 1)
    if [ $rc -eq 0 ] && ! grep -aqE 'ERROR: (AddressSanitizer|UndefinedBehaviorSanitizer|libFuzzer)|runtime error|FAIL ' "$log"; then
        echo "ok fuzz $h: ${runs:-?} inputs in ${secs} s, ${cov:-no coverage line}"
        pass=$((pass + 1))
    else
        echo "FAIL fuzz $h: exit $rc; finding in $findings/ (log $log):"
        grep -aE 'ERROR|runtime error|FAIL|SUMMARY|Test unit written' "$log" | head -n 8 | sed 's/^/    /'
        fail=$((fail + 1))
    fi
    if [ "${FUZZ_KEEP:-0}" != 1 ]; then
        rm -rf "$work"
    fi
done
echo "$pass passed, $fail failed"
[ $fail -eq 0 ]
