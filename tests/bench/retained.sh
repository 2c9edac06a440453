#!/bin/sh
# tests/bench/retained.sh - host-tools/bench/retained.sh (make bench's retained.csv) in its quick
# set: sphere:12 through the real firmware in QEMU, torus:48 with --model.
#
# Checks: the documented header; six rows (3 bauds x 2 clocks) per mesh and mode; sane counts
# (at least a 44-byte record a triangle on the wire, device cycles for the QEMU mesh only);
# fps_line and fps_device follow the README's formula, grow with the baud and the clock;
# adaptive's error within 1 level; retained rows exactly when `tristream spin` exists. With a
# stand-in tristream (a shell wrapper, no QEMU): spin's frames 2..N averaged and the worst error
# kept (a number or an object like render's); a QEMU frame (render or spin) whose fb CRC differs
# from --model's refused; bad usage exit 2.
# Environment from the test runner: O BUILD HOSTBUILD QEMU.
set -u
: "${O:=build}" "${BUILD:=$O/qemu-virt}" "${HOSTBUILD:=$O/host}"
. "$(dirname "$0")/check.sh"

out=$O/bench-retained-test
rm -rf "$out"
mkdir -p "$out"
export TRISTREAM="$PWD/$HOSTBUILD/tristream" BENCH="$PWD/$HOSTBUILD/bench"
export FIRMWARE="$PWD/$BUILD/firmware.elf" RUNNER="$PWD/boards/qemu-virt/run" VERTEX_FW=
export QEMU="${QEMU:-qemu-system-riscv32}"
h=host-tools/bench/retained.sh

check "quick set completes" $h quick "$out/a"
csv=$out/a/retained.csv
[ -f "$csv" ] || { echo "FAIL no retained.csv"; fail=$((fail + 1)); done_; }
header="mesh,triangles,vertices,mode,baud,clock_hz,device_cycles_per_frame,link_bytes_per_frame,vertex_instr_per_vertex,fps_line,fps_device,max_err"
check "CSV header is the documented one" test "$(head -n 1 "$csv")" = "$header"
if "$TRISTREAM" spin --help >/dev/null 2>&1; then retained=6; else retained=0; fi
for m in sphere:12 torus:48; do
    check "$m: 6 immediate rows" test "$(grep -c "^$m,.*,immediate," "$csv")" -eq 6
    check "$m: $retained retained rows (6 once tristream has spin)" \
        test "$(grep -c "^$m,.*,retained," "$csv")" -eq "$retained"
done
check "every row: 12 columns, triangles, vertices > 0, link bytes >= 44 a triangle (immediate)" \
    awk -F, 'NR > 1 && (NF != 12 || $2 <= 0 || $3 <= 0 || $8 <= 0 ||
             ($4 == "immediate" && $8 < 44 * $2)) { bad = 1 } END { exit bad }' "$csv"
check "sphere:12 (QEMU): device cycles measured on every row, > 1000 a triangle" \
    awk -F, '$1 == "sphere:12" && !($7 > 1000 * $2) { bad = 1 } END { exit bad }' "$csv"
check "torus:48 (--model): no device cycles, no fps" \
    awk -F, '$1 == "torus:48" && ($7 != "" || $10 != "" || $11 != "") { bad = 1 }
             END { exit bad }' "$csv"
check "fps_line = 1 / (bytes x 10 / baud + cycles / clock), fps_device = clock / cycles (0.1 %)" \
    awk -F, 'NR > 1 && $7 != "" { l = 1 / ($8 * 10 / $5 + $7 / $6); d = $6 / $7
             if ($10 < l * 0.999 || $10 > l * 1.001 || $11 < d * 0.999 || $11 > d * 1.001)
                 bad = 1 } END { exit bad }' "$csv"
check "fps_line grows with the baud, fps_device doubles from 50 to 100 MHz" \
    awk -F, 'NR > 1 && $7 != "" { k = $1 "," $4 "," $6
             if (k in last && $10 <= last[k]) bad = 1; last[k] = $10
             if ($6 == 50000000) d50[$1 "," $4] = $11
             else if (d50[$1 "," $4] && ($11 < 1.99 * d50[$1 "," $4])) bad = 1 }
             END { exit bad }' "$csv"
check "immediate: vertex instructions 0 (the host transforms)" \
    awk -F, '$4 == "immediate" && $9 != "0" { bad = 1 } END { exit bad }' "$csv"
check "adaptive within 1 level of the double reference on every row" \
    awk -F, 'NR > 1 && !($12 != "" && $12 <= 1) { bad = 1 } END { exit bad }' "$csv"
check "the table has one line per mesh and mode" \
    test "$(grep -c '^| \(sphere:12\|torus:48\) |' "$out/a/retained.md")" -eq $((2 + retained / 3))
if [ "$retained" = 0 ]; then
    check "the table says there are no retained rows" grep -q 'Retained mode: no rows' \
        "$out/a/retained.md"
fi

# A stand-in tristream: --port runs --model (no QEMU), fb CRCs optionally corrupted, and a spin
# command printing three frames.
fake=$out/tristream
cat >"$fake" <<EOF
#!/bin/sh
real=$TRISTREAM
if [ "\$1" = spin ]; then
    [ "\$2" = --help ] && { echo "usage: tristream spin MESH [--frames N] [--step DEG] (--port PORT | --model) [--json]"; exit 0; }
    crc=01234567
    case " \$* " in *" --port "*) [ -z "\${FAKE_SPIN_CRC:-}" ] || crc=deadbeef ;; esac
    printf '{"frame": 0, "device_cycles": 9000000, "cpu_instr": 1, "rast_cycles": 1, "link_bytes": 60000, "fb_crc": "%s", "max_err": 0.9}\n' "\$crc"
    printf '{"frame": 1, "device_cycles": 2000000, "cpu_instr": 1, "rast_cycles": 1, "link_bytes": 200, "fb_crc": "%s", "max_err": 0.5}\n' "\$crc"
    printf '{"frame": 2, "device_cycles": 4000000, "cpu_instr": 1, "rast_cycles": 1, "link_bytes": 300, "fb_crc": "%s", "max_err": {"r": 0.95, "all": 0.95}}\n' "\$crc"
    exit 0
fi
case " \$* " in
    *" --port "*)
        args=
        while [ \$# -gt 0 ]; do
            case \$1 in --port | --firmware | --runner | --window) shift 2 ;; *) args="\$args \$1"; shift ;; esac
        done
        if [ -n "\${FAKE_CRC:-}" ]; then
            \$real \$args --model | sed 's/"fb_crc": "[0-9a-f]*"/"fb_crc": "deadbeef"/'
        else
            \$real \$args --model
        fi ;;
    *) exec \$real "\$@" ;;
esac
EOF
chmod +x "$fake"
TRISTREAM=$fake $h quick "$out/b" >"$out/b.log" 2>&1
check "stand-in spin: the harness completes" test $? -eq 0
csv=$out/b/retained.csv
check "stand-in spin: 6 retained rows a mesh" test "$(grep -c ',retained,' "$csv")" -eq 12
check "stand-in spin: frames 2..N averaged (cycles 3000000, bytes 250), worst error 0.95 (a number or render's object), no vertex count without VERTEX_FW" \
    test "$(awk -F, '$1 == "sphere:12" && $4 == "retained" { print $7, $8, "[" $9 "]", $12 }' \
        "$csv" | sort -u)" = "3000000 250 [] 0.95"
check "stand-in spin: --model mesh (torus:48) without device cycles" \
    test "$(awk -F, '$1 == "torus:48" && $4 == "retained" { print $7 "|" $10 "|" $8 }' "$csv" |
        sort -u)" = "||250"
FAKE_CRC=1 TRISTREAM=$fake $h quick "$out/c" >"$out/c.log" 2>&1
check "a QEMU frame unlike --model's: exit 1" test $? -eq 1
check "a QEMU frame unlike --model's: the message says so" grep -q 'differs from --model' "$out/c.log"
FAKE_SPIN_CRC=1 TRISTREAM=$fake $h quick "$out/e" >"$out/e.log" 2>&1
check "spin's QEMU frames unlike --model's: exit 1" test $? -eq 1
check "spin's QEMU frames unlike --model's: the message says so" \
    grep -q "spin's QEMU frames differ" "$out/e.log"
$h >/dev/null 2>&1
check "no arguments: exit 2" test $? -eq 2
$h medium "$out/d" >/dev/null 2>&1
check "unknown set: exit 2" test $? -eq 2
done_
