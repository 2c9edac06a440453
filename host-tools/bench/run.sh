#!/bin/sh
# host-tools/bench/run.sh full|quick OUTDIR - run the bench (called by `make bench`,
# `make bench-quick` and tests/bench/quick.sh; environment: BENCH, FW, RUNNER, QEMU, and for
# the full set TRISTREAM, FIRMWARE and VERTEX_FW).
#
# For each scene of the set: `bench gen` writes its blob, QEMU boots the bench firmware with
# the blob loaded into guest RAM (-device loader) and the firmware writes SCENE.res through
# semihosting (QEMU runs in OUTDIR, so relative paths land there); then `bench eval` writes
# results.csv, report.md, stability.md/.csv and the plot input, and gnuplot draws pareto.png;
# the full set also measures the link's cost of a frame (link.sh: link.csv, link.md) and
# immediate against retained mode on a simulated line (retained.sh: retained.csv, and a table,
# $out/retained.md, appended to report.md).
# One QEMU at a time (the machine is shared); -icount shift=0 makes every count deterministic.
set -eu
[ $# -eq 2 ] || { echo "usage: $0 full|quick OUTDIR" >&2; exit 2; }
set=$1
out=$2
case $set in
    full) list_opt= ; eval_opt= ; cmd="make bench" ;;
    quick) list_opt=--quick ; eval_opt=--quick ; cmd="make bench-quick" ;;
    *) echo "$0: unknown set '$set'" >&2; exit 2 ;;
esac
: "${BENCH:?}" "${FW:?}" "${RUNNER:?}"
abs() { case $1 in /*) echo "$1" ;; *) echo "$PWD/$1" ;; esac; }
bench=$(abs "$BENCH")
fw=$(abs "$FW")
runner=$(abs "$RUNNER")
mkdir -p "$out"
addr=$("$bench" addr)
scenes=$("$bench" list $list_opt)
for s in $scenes; do
    "$bench" gen "$s" "$out/$s.blob" "$s.res"
    rm -f "$out/$s.res"
    if ! (cd "$out" && QEMU_SERIAL=stdio "$runner" "$fw" \
            -device "loader,file=$s.blob,addr=$addr,force-raw=on") \
            </dev/null >"$out/$s.log" 2>&1; then
        echo "bench: $s: the firmware failed; its output:" >&2
        tail -n 20 "$out/$s.log" >&2
        exit 1
    fi
    echo "  BENCH   $s"
done
qemu_version=$("${QEMU:-qemu-system-riscv32}" --version | head -n 1)
"$bench" eval "$out" $eval_opt --cpi 1 --qemu "$qemu_version" --command "$cmd"
if command -v gnuplot >/dev/null 2>&1; then
    (cd "$out" && gnuplot pareto.gp)
else
    echo "bench: gnuplot not found (make deps installs gnuplot-nox): no pareto.png" >&2
fi
extra=
if [ "$set" = full ]; then
    TRISTREAM=$(abs "${TRISTREAM:?}") "$(dirname "$0")/link.sh" "$out"
    TRISTREAM=$(abs "$TRISTREAM") BENCH=$bench FIRMWARE=$(abs "${FIRMWARE:?}") RUNNER=$runner \
        VERTEX_FW=$(abs "${VERTEX_FW:-}") "$(dirname "$0")/retained.sh" full "$out"
    { echo; echo "## Immediate and retained mode (retained.csv)"; echo; cat "$out/retained.md"; } \
        >>"$out/report.md"
    extra=" $out/link.md $out/retained.csv"
fi
echo "bench: $out/results.csv $out/report.md $out/stability.md $out/pareto.png$extra"
