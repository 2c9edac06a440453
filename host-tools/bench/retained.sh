#!/bin/sh
# host-tools/bench/retained.sh full|quick OUTDIR - what a frame costs in immediate and in retained
# mode, on a simulated line (issue 15 item 6; called by run.sh in `make bench` and by
# tests/bench/retained.sh). Writes $out/retained.csv and its table, $out/retained.md (out =
# OUTDIR); the method and the formula are in host-tools/bench/README.md ("Immediate and
# retained mode").
#
# Immediate rows: `tristream render MESH --send-all --no-cull --json` (every triangle, both
# sides, streamed), through the real firmware in QEMU (--port qemu, -icount shift=0) where the
# set says so, else --model; the QEMU frame must have the --model frame's fb CRC. Once
# `render` knows --immediate it is passed.
# Retained rows: `tristream spin MESH --frames N --json` (--model, and --port qemu for the QEMU
# meshes), only when `tristream spin --help` succeeds (the command arrives with issue 15's
# retained mode); until then there are none and the table says so.
#
# Environment: TRISTREAM, BENCH (host tools), FIRMWARE (the firmware image for --port qemu),
# RUNNER (boards/qemu-virt/run), VERTEX_FW (tests/vertex's rv32 image: instructions a vertex
# for the retained rows; optional), QEMU (the emulator),
# RETAINED_QEMU (all: every mesh through QEMU, below).
set -eu
[ $# -eq 2 ] || { echo "usage: $0 full|quick OUTDIR" >&2; exit 2; }
set=$1
out=$2
: "${TRISTREAM:?}" "${BENCH:?}" "${FIRMWARE:?}" "${RUNNER:?}"
. "$(dirname "$0")/json.sh"
M=/usr/share/assimp/models
BAUDS="115200 921600 3000000"
CLOCKS="50000000 100000000"
SPIN_FRAMES=4 # the figures: the means of frames 2..N (retained(), below)
SPIN_STEP=15
QEMU_WINDOW=16 # the device's credit: over QEMU's TCP chardev twice as fast as the default 3,
               # no retransmissions; the same frame (cpu_instr moves ~0.5 % with the timing)

# The meshes: WHERE NAME [view options]. WHERE is qemu (device cycles measured) or model (link
# bytes and errors only, the device columns empty): QEMU's UART moves about 120-350 triangles
# a second (the machine's load), so a frame takes 6-35 s here and about 6 minutes for the
# 110 k triangles of the engine; the QEMU set is what keeps `make bench` under 3 minutes
# (Wuson.off is WusonOBJ's mesh, another view). RETAINED_QEMU=all runs every mesh through
# QEMU (about 10 minutes: the README's figures for the rest). NAME: a generated shape or a
# path under $M.
case $set in
    full) meshes="qemu OBJ/WusonOBJ.obj --rotate 0,150,0
qemu sphere:12
qemu torus:48
model OFF/Wuson.off
model sphere:64
model sphere:160 --width 160 --height 120
model glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb" ;;
    quick) meshes="qemu sphere:12
model torus:48"
        SPIN_FRAMES=2 ;;
    *) echo "$0: unknown set '$set'" >&2; exit 2 ;;
esac
case $out in /*) ;; *) out=$PWD/$out ;; esac
mkdir -p "$out"
csv=$out/retained.csv
md=$out/retained.md
work=$out/retained # tristream's JSON of every frame measured
rm -rf "$work"
mkdir -p "$work"

has_spin=0
"$TRISTREAM" spin --help >/dev/null 2>&1 && has_spin=1
imm_opt=
"$TRISTREAM" render --help 2>&1 | grep -q -- '--immediate' && imm_opt=--immediate

# vertex_fw: sets vertex_fw_instr to the instructions a vertex of the device's vertex stage,
# from tests/vertex's rv32 image under QEMU ("instr vertex: N per vertex"); "" without the
# image. The image runs once (it measures the stage on its own sphere, not on each mesh).
vertex_fw_instr=
vertex_fw_done=0
vertex_fw() {
    if [ "$vertex_fw_done" = 0 ] && [ -f "${VERTEX_FW:-}" ]; then
        vertex_fw_instr=$("$RUNNER" "$VERTEX_FW" </dev/null 2>/dev/null |
            sed -n 's/^instr vertex: \([0-9]*\) per vertex.*/\1/p' | head -n 1)
    fi
    vertex_fw_done=1
}

# rows MESH MODE TRIANGLES VERTICES CYCLES BYTES VINSTR MAXERR: one CSV row per baud and clock.
# A frame on the line takes bytes x 10 / baud (8N1) plus cycles / clock: serial, see README.
rows() {
    for baud in $BAUDS; do
        for clk in $CLOCKS; do
            awk -v m="$1" -v mode="$2" -v t="$3" -v v="$4" -v c="$5" -v b="$6" -v vi="$7" \
                -v e="$8" -v baud="$baud" -v clk="$clk" 'BEGIN {
                fl = ""; fd = ""
                if (c != "" && c > 0) {
                    fl = sprintf("%.4g", 1 / (b * 10 / baud + c / clk))
                    fd = sprintf("%.4g", clk / c)
                }
                printf "%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,%s,%s\n", m, t, v, mode, baud, clk, c, b,
                    vi, fl, fd, e
            }' >>"$csv"
        done
    done
}

# immediate WHERE NAME SPEC OPTS...
immediate() {
    where=$1 name=$2 spec=$3
    shift 3
    j=$work/$(echo "$name" | tr -c 'A-Za-z0-9.\n' '_').immediate
    # shellcheck disable=SC2086 # imm_opt is empty or one word
    "$TRISTREAM" render "$spec" "$@" --send-all --no-cull $imm_opt --model --json >"$j.model.json"
    cycles=
    src=$j.model.json
    if [ "$where" = qemu ]; then
        # shellcheck disable=SC2086
        "$TRISTREAM" render "$spec" "$@" --send-all --no-cull $imm_opt --port qemu \
            --firmware "$FIRMWARE" --runner "$RUNNER" --window "$QEMU_WINDOW" --json >"$j.qemu.json"
        src=$j.qemu.json
        if [ "$(field "$j.qemu.json" fb_crc)" != "$(field "$j.model.json" fb_crc)" ]; then
            echo "bench: retained: $name: the QEMU frame differs from --model's (fb CRC)" >&2
            exit 1
        fi
        cycles=$(field "$src" cpu_instr)
    fi
    bytes=$(field "$src" stream_wire_bytes)
    rows "$name" immediate "$tris" "$verts" "$cycles" "$bytes" 0 "$(field_max_err "$src")"
}

# spin_frames FILE: one line a frame of spin's --json output, "CYCLES BYTES CRC ERR" ("-" for a
# key absent or null; ERR a number, or an object's "all" as in render's metrics).
spin_frames() {
    awk 'function val(k,   s) {
            if (!match($0, "\"" k "\": *(\"[0-9a-f]*\"|[-0-9.eE+]+)")) return "-"
            s = substr($0, RSTART, RLENGTH); sub(/^[^:]*: */, "", s); gsub(/"/, "", s); return s
        }
        function err(   s) {
            if (!match($0, "\"max_err\": *{[^}]*\"all\": *[0-9.eE+]+")) return val("max_err")
            s = substr($0, RSTART, RLENGTH); sub(/.*: */, "", s); return s
        }
        /^ *{/ { print val("device_cycles"), val("link_bytes"), val("fb_crc"), err() }' "$1"
}

# retained WHERE NAME SPEC OPTS...: `spin --model` (the errors, as a frame is read back there,
# and the link bytes: each message once, like render's stream_wire_bytes; QEMU's frames also
# count retransmissions, 264 bytes for one WusonOBJ frame of 166 under a load average of 14) and,
# for a QEMU mesh, `spin --port qemu` (the cycles, without the device's fb CRC).
# The figures: the mean of frames 2..N (1 when N = 1; the first frame can pay one-time costs) of
# device cycles and link bytes, the largest error of all frames. The vertex instructions from
# tests/vertex's image (spin has no count).
retained() {
    where=$1 name=$2 spec=$3
    shift 3
    j=$work/$(echo "$name" | tr -c 'A-Za-z0-9.\n' '_').retained
    "$TRISTREAM" spin "$spec" "$@" --frames "$SPIN_FRAMES" --step "$SPIN_STEP" --model --json \
        >"$j.model.json"
    spin_frames "$j.model.json" >"$j.model"
    src=$j.model
    if [ "$where" = qemu ]; then
        "$TRISTREAM" spin "$spec" "$@" --frames "$SPIN_FRAMES" --step "$SPIN_STEP" --port qemu \
            --firmware "$FIRMWARE" --runner "$RUNNER" --json >"$j.qemu.json"
        spin_frames "$j.qemu.json" >"$j.qemu"
        # without --fb-crc (it would add its 3 M cycles a frame) QEMU's fb_crc is null ("-"):
        # compared where known; tests/mesh/retained.sh compares every frame with --fb-crc
        if [ "$(cut -d' ' -f3 "$j.qemu" | grep -v '^-$')" != "" ] &&
            [ "$(cut -d' ' -f3 "$j.qemu")" != "$(cut -d' ' -f3 "$j.model")" ]; then
            echo "bench: retained: $name: spin's QEMU frames differ from --model's (fb CRC)" >&2
            exit 1
        fi
        src=$j.qemu
    fi
    # the model's frame and then the QEMU one (the model's again without QEMU) on each line
    summary=$(paste -d' ' "$j.model" "$src" | awk -v q="$where" '
        { n++; c[n] = $5; b[n] = $2; if ($4 != "-" && (emax == "" || $4 + 0 > emax + 0)) emax = $4 }
        END {
            if (n == 0) exit 1
            first = n > 1 ? 2 : 1
            for (i = first; i <= n; i++) { sc += c[i]; sb += b[i] }
            k = n - first + 1
            printf "%s %.0f %s\n", q == "qemu" && c[first] != "-" ? sprintf("%.0f", sc / k) : "-",
                sb / k, emax == "" ? "-" : emax
        }') || {
        echo "bench: retained: $name: spin printed no frames ($j.*.json)" >&2
        exit 1
    }
    # shellcheck disable=SC2086 # three words
    set -- $summary
    cycles=$1 bytes=$2 err=$3
    [ "$cycles" != - ] || cycles=
    [ "$err" != - ] || err=
    vertex_fw
    rows "$name" retained "$tris" "$verts" "$cycles" "$bytes" "$vertex_fw_instr" "$err"
}

echo "mesh,triangles,vertices,mode,baud,clock_hz,device_cycles_per_frame,link_bytes_per_frame,vertex_instr_per_vertex,fps_line,fps_device,max_err" >"$csv"
echo "$meshes" | while read -r where name opts; do
    t0=$(date +%s)
    [ "${RETAINED_QEMU:-}" != all ] || where=qemu
    case $name in sphere:* | torus:*) spec=$name ;; *) spec=$M/$name ;; esac
    case $spec in /*) [ -f "$spec" ] || { echo "bench: retained: $spec missing" >&2; exit 1; } ;; esac
    # shellcheck disable=SC2086 # opts is a word list
    set -- $opts
    counts=$("$BENCH" mesh "$spec")
    tris=${counts% *}
    verts=${counts#* }
    # The view options in the name, commas as ';' (a CSV field)
    [ -z "$opts" ] || name="$name $(echo "$opts" | tr , ';')"
    immediate "$where" "$name" "$spec" "$@"
    [ "$has_spin" = 0 ] || retained "$where" "$name" "$spec" "$@"
    echo "  BENCH   retained: $name ($where, $(($(date +%s) - t0)) s)"
done

# The table ($md): one line per mesh and mode, the line at 100 MHz (the CSV has 50 MHz too).
{
    echo "| mesh | mode | triangles | vertices | device cycles / frame | link bytes / frame | fps 115200 | fps 921600 | fps 3 M | fps device 50 / 100 MHz | max err |"
    echo "|---|---|---|---|---|---|---|---|---|---|---|"
    awk -F, 'NR > 1 { k = $1 SUBSEP $4
        if (!(k in seen)) { seen[k] = 1; order[++n] = k; row[k] = $1 " | " $4 " | " $2 " | " $3 \
            " | " ($7 == "" ? "-" : $7) " | " $8; err[k] = $12 }
        if ($6 == 100000000) fl[k, $5] = ($10 == "" ? "-" : $10)
        if ($5 == 115200) fd[k, $6] = ($11 == "" ? "-" : $11) }
        END { for (i = 1; i <= n; i++) { k = order[i]
            printf "| %s | %s | %s | %s | %s / %s | %s |\n", row[k], fl[k, 115200], fl[k, 921600],
                fl[k, 3000000], fd[k, 50000000], fd[k, 100000000], err[k] } }' "$csv"
    echo
    echo "Immediate: \`tristream render MESH --send-all --no-cull\` (every triangle, both sides);"
    echo "device cycles = FRAME_RESULT.cpu_instr of the real firmware in QEMU (-icount shift=0),"
    echo "\"-\" where the mesh was rendered with --model only. fps on a simulated 8N1 line at 100 MHz:"
    echo "1 / (bytes x 10 / baud + cycles / clock). Method and limits: host-tools/bench/README.md."
    if [ "$has_spin" = 1 ]; then
        echo "Retained: \`tristream spin MESH --frames $SPIN_FRAMES --step $SPIN_STEP\`, the mean of frames"
        echo "2..$SPIN_FRAMES (the first pays one-time costs), device cycles from QEMU; the largest error"
        echo "of all frames, from --model (the frames are read back there; QEMU's are checked by tests/mesh/retained.sh with --fb-crc)."
    else
        echo
        echo "Retained mode: no rows. This tristream has no \`spin\` command yet (issue 15); the rows"
        echo "appear here once it has."
    fi
} >"$md"
echo "  BENCH   retained ($csv)"
