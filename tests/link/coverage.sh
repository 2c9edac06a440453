#!/usr/bin/env bash
# tests/link/coverage.sh: line and branch coverage of the framing and link code
# (firmware/link/*.c) over everything that tests it: the unit tests (test_link_framing,
# test_link_endpoint), the channel simulator (a 2x10^4-frame matrix and the seeded regression
# replays' fault mix at a small size) and the corpora of the link fuzz harnesses
# (tests/fuzz/corpus and tests/fuzz/regress: link_rx, dev_cmds, host_replies). Every program is
# a clang -fprofile-instr-generate -fcoverage-mapping build (`make link-cov` builds them);
# the profiles are merged into one llvm-cov report. Output: $O/link-cov/report.txt (the
# table), $O/link-cov/uncovered.txt (the lines and branches no test reaches).
. "$(dirname "$0")/../fuzz/cov_env.sh"
out=$O/link-cov
rm -rf "$out"
mkdir -p "$out"
objs=()
run() { # name, binary, args...
    local name=$1 bin=$2
    shift 2
    LLVM_PROFILE_FILE="$out/$name.profraw" "$bin" "$@" >"$out/$name.log" 2>&1 || {
        echo "link-cov: $name failed (see $out/$name.log)" >&2
        exit 1
    }
    objs+=(-object "$bin")
}
run framing "$HOSTBUILD/cov/test_link_framing"
run endpoint "$HOSTBUILD/cov/test_link_endpoint"
run sim_matrix "$HOSTBUILD/cov/sim" --matrix --frames 20000
for h in ${LINK_COV_FUZZ:-link_rx dev_cmds host_replies}; do
    dirs=(tests/fuzz/corpus/$h)
    [ -d tests/fuzz/regress/$h ] && dirs+=(tests/fuzz/regress/$h)
    run "fuzz_$h" "$HOSTBUILD/fuzz/cov_$h" "${dirs[@]}"
done
"$PROFDATA" merge -sparse "$out"/*.profraw -o "$out/link.profdata"
srcs=(firmware/link/*.c)
"$COV" report "${objs[@]:1}" -instr-profile="$out/link.profdata" "${srcs[@]}" |
    grep -vE '^-|^Files which|^$' | tee "$out/report.txt"
"$COV" show "${objs[@]:1}" -instr-profile="$out/link.profdata" -show-branches=count \
    -show-line-counts-or-regions "${srcs[@]}" | grep -E '^ +[0-9]+\| +0\||Branch \(.*: \[True: 0|False: 0' \
    >"$out/uncovered.txt" || true
tot=$(grep '^TOTAL' "$out/report.txt")
echo "link-cov: firmware/link/*.c lines $(echo "$tot" | awk '{print $10}'), branches $(echo "$tot" | awk '{print $13}') ($out/report.txt)"
