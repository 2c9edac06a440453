#!/bin/sh
# tests/bench/quick.sh - `make bench-quick` inside `make test`: keeps the bench from rotting.
#
# Runs the reduced bench set (a small sphere, 5 methods, n = 100 and 1000, and hard case H4)
# twice through host-tools/bench/run.sh and checks: the CSV header is docs/DESIGN.md 10's, every
# expected row is there with sane counts, the two runs are identical (determinism), the
# reference and the firmware agree where they must (phong within 2 levels; Gouraud loses more
# of the n = 1000 highlight than Phong; H4 passes), every output file was written, and broken
# results files are refused.
# Environment from the test runner: O BUILD HOSTBUILD QEMU.
set -u
: "${O:=build}" "${BUILD:=$O/qemu-virt}" "${HOSTBUILD:=$O/host}"
. "$(dirname "$0")/check.sh"

out=$O/bench-quick-test
rm -rf "$out"
export BENCH="$HOSTBUILD/bench" FW="$BUILD/tests/bench_fw.elf" RUNNER=boards/qemu-virt/run
export QEMU="${QEMU:-qemu-system-riscv32}"
check "bench-quick run 1 completes" host-tools/bench/run.sh quick "$out/a"
check "bench-quick run 2 completes" host-tools/bench/run.sh quick "$out/b"
csv=$out/a/results.csv
[ -f "$csv" ] || { echo "FAIL no results.csv"; fail=$((fail + 1)); done_; }

header="scene,method,n,width,height,triangles,pixels,cpu_instr,cpu_instr_per_px,setup_instr_per_tri,raster_cycles,frame_cycles,max_err,rmse,psnr,pct_over_1,peak_loss,seam_err"
check "CSV header is the documented one" test "$(head -n 1 "$csv")" = "$header"
check "results.csv identical in two runs (instruction counts and errors)" \
    cmp -s "$out/a/results.csv" "$out/b/results.csv"
check "stability.csv identical in two runs" cmp -s "$out/a/stability.csv" "$out/b/stability.csv"

for n in 100 1000; do
    for m in gouraud highlight phong slerp adaptive; do
        check "row quick-sphere $m n=$n present once" \
            test "$(grep -c "^quick-sphere,$m,$n," "$csv")" -eq 1
    done
done
check "every row has pixels > 0, cpu_instr > 0, frame_cycles >= cpu_instr, 18 columns" \
    awk -F, 'NR > 1 && (NF != 18 || $7 <= 0 || $8 <= 0 || $12 < $8) { bad = 1 }
             END { exit bad }' "$csv"
check "every error column is a number (no nan)" \
    awk -F, 'NR > 1 { for (i = 13; i <= 18; i++) if ($i == "nan" || $i == "") bad = 1 }
             END { exit bad }' "$csv"

# Column 13 is max_err, 17 peak_loss. The Phong baseline is a per-pixel evaluation of the same
# model: within 2 levels of the double reference unless the bench's plumbing (coordinates,
# light, material, readback) is broken.
field() { awk -F, -v m="$1" -v n="$2" -v c="$3" '$2 == m && $3 == n { print $c }' "$csv"; }
check "phong max error <= 2 levels at n = 100 and 1000" \
    awk -v a="$(field phong 100 13)" -v b="$(field phong 1000 13)" \
    'BEGIN { exit !(a != "" && b != "" && a <= 2 && b <= 2) }'
check "gouraud loses more of the n = 1000 highlight than phong" \
    awk -v g="$(field gouraud 1000 17)" -v p="$(field phong 1000 17)" \
    'BEGIN { exit !(g != "" && p != "" && g > p + 10) }'
check "hard case H4 (shared edge, 36 + 28 px, no overlap) passes" \
    grep -q '^| H4 .*| PASS |$' "$out/a/stability.md"
check "report.md has the cheapest-method table" grep -q 'Cheapest method' "$out/a/report.md"
# The firmware's results are untrusted input: a truncated or foreign file is refused with exit
# code 3 (bad input) and a message, never read past its end.
bad=$out/bad
mkdir -p "$bad"
cp "$out/a"/*.blob "$out/a"/*.res "$bad/"
res=$(ls "$bad"/*.res | head -n 1)
head -c 1000 "$out/a/$(basename "$res")" >"$res"
"$BENCH" eval "$bad" --quick >"$bad/eval.log" 2>&1
check "truncated results file: bench eval exits 3" test $? -eq 3
check "truncated results file: the message names the file" grep -q "$(basename "$res")" "$bad/eval.log"
cp "$out/a/$(basename "$res")" "$res"
printf 'XXXX' | dd of="$res" conv=notrunc 2>/dev/null
"$BENCH" eval "$bad" --quick >"$bad/eval.log" 2>&1
check "results file with a wrong magic: bench eval exits 3" test $? -eq 3
if command -v gnuplot >/dev/null 2>&1; then
    check "pareto.png written" test -s "$out/a/pareto.png"
fi
done_
