#!/usr/bin/env bash
# tests/fuzz/coverage.sh: line and branch coverage of the fuzzed code over the corpus.
# Runs each coverage build ($HOSTBUILD/fuzz/cov_<h>, clang -fprofile-instr-generate
# -fcoverage-mapping with the plain replay driver) on tests/fuzz/corpus/<h>,
# tests/fuzz/regress/<h> and, when present, the inputs `make fuzz` kept in $O/fuzz/corpus/<h>;
# merges the profiles and prints llvm-cov's report per harness and for the framing and link
# code (firmware/link) over all harnesses together. Output also in $O/fuzz/coverage.txt.
. "$(dirname "$0")/../fuzz/cov_env.sh"
if [ -z "${FUZZ_HARNESSES:-}" ]; then
    FUZZ_HARNESSES=$(ls tests/fuzz/fz_*.c | sed -e 's|.*/fz_||' -e 's|\.c$||')
fi
out=$O/fuzz/coverage
rm -rf "$out"
mkdir -p "$out"
objs=()
for h in $FUZZ_HARNESSES; do
    dirs=(tests/fuzz/corpus/$h)
    [ -d tests/fuzz/regress/$h ] && dirs+=(tests/fuzz/regress/$h)
    [ -d "$O/fuzz/corpus/$h" ] && dirs+=("$O/fuzz/corpus/$h")
    LLVM_PROFILE_FILE="$out/$h.profraw" "$HOSTBUILD/fuzz/cov_$h" "${dirs[@]}" >"$out/$h.log" 2>&1
    "$PROFDATA" merge -sparse "$out/$h.profraw" -o "$out/$h.profdata"
    objs+=("$HOSTBUILD/fuzz/cov_$h")
done
# The code each harness is there to test (the rest it links is reported by its own harness).
target_of() {
    case $1 in
        link_rx|host_replies) echo firmware/link/ ;;
        dev_cmds) echo firmware/app/ firmware/link/ ;;
        model_ring) echo model/ ;;
        trifile) echo host-tools/tristream/trifile.c ;;
        mesh) echo host-tools/tristream/mesh.c ;;
        *) echo . ;;
    esac
}
{
    link=()
    for h in $FUZZ_HARNESSES; do
        echo "== $h ($(grep -c '^ok ' "$out/$h.log") inputs)"
        "$COV" report "$HOSTBUILD/fuzz/cov_$h" -instr-profile="$out/$h.profdata" \
            $(target_of "$h") | grep -vE '^-|^Files which|^$|\.h ' || true
        case " $(target_of "$h") " in *" firmware/link/ "*) link+=("$h") ;; esac
    done
    # The framing and link code over every harness that targets it: one merged profile, one
    # binary per harness as an object of the same report.
    if [ ${#link[@]} -gt 0 ]; then
        "$PROFDATA" merge -sparse $(printf "$out/%s.profdata " "${link[@]}") -o "$out/link.profdata"
        args=("$HOSTBUILD/fuzz/cov_${link[0]}")
        for h in "${link[@]:1}"; do
            args+=(-object "$HOSTBUILD/fuzz/cov_$h")
        done
        echo "== firmware/link over ${link[*]}"
        "$COV" report "${args[@]}" -instr-profile="$out/link.profdata" firmware/link/ | \
            grep -vE '^-|^Files which|^$|\.h '
    fi
} | tee "$O/fuzz/coverage.txt"
