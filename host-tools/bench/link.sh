#!/bin/sh
# host-tools/bench/link.sh OUTDIR - what a frame costs on the link, immediate mode (called by
# `make bench`; environment: TRISTREAM, the host tool).
#
# For each mesh: `tristream render --model --json` twice, with the triangles that own no pixel
# of the frame dropped (the default) and with --send-all. Both frames must have the same fb CRC
# (the drop is exact); the bytes are the frame's host-to-device messages on the wire, each once
# (stream_wire_bytes), and the seconds are bytes x 10 / baud (8N1, no retransmissions). Writes
# link.csv and link.md in OUTDIR.
set -eu
[ $# -eq 1 ] || { echo "usage: $0 OUTDIR" >&2; exit 2; }
out=$1
: "${TRISTREAM:?}"
M=/usr/share/assimp/models
csv=$out/link.csv
md=$out/link.md

. "$(dirname "$0")/json.sh" # field

echo "mesh,options,triangles_all,triangles_sent,bytes_all,bytes_sent,s_115200,s_921600,s_3000000,fb_crc" >"$csv"
{
    echo "| mesh | triangles sent / all | bytes sent / all | 115200 baud | 921600 baud | 3 Mbaud |"
    echo "|---|---|---|---|---|---|"
} >"$md"
while read -r mesh opts; do
    [ -n "$mesh" ] || continue
    case $mesh in /*) [ -f "$mesh" ] || { echo "bench: link: $mesh missing" >&2; exit 1; } ;; esac
    # shellcheck disable=SC2086 # opts is a word list
    "$TRISTREAM" render "$mesh" $opts --model --immediate --json >"$out/link-sent.json"
    # shellcheck disable=SC2086
    "$TRISTREAM" render "$mesh" $opts --model --immediate --json --send-all >"$out/link-all.json"
    crc=$(field "$out/link-sent.json" fb_crc)
    if [ "$crc" != "$(field "$out/link-all.json" fb_crc)" ]; then
        echo "bench: link: $mesh: dropping the triangles that own no pixel changed the frame" >&2
        exit 1
    fi
    ts=$(field "$out/link-sent.json" triangles)
    ta=$(field "$out/link-all.json" triangles)
    bs=$(field "$out/link-sent.json" stream_wire_bytes)
    ba=$(field "$out/link-all.json" stream_wire_bytes)
    name=${mesh#"$M"/}
    awk -v n="$name" -v o="$opts" -v ts="$ts" -v ta="$ta" -v bs="$bs" -v ba="$ba" -v c="$crc" \
        -v csv="$csv" -v md="$md" 'BEGIN {
        printf "%s,\"%s\",%d,%d,%d,%d,%.2f,%.3f,%.3f,%s\n", n, o, ta, ts, ba, bs,
            bs * 10 / 115200, bs * 10 / 921600, bs * 10 / 3000000, c >> csv
        printf "| %s %s | %d / %d | %d / %d | %.2f s (all %.2f) | %.3f s | %.3f s |\n", n, o, ts,
            ta, bs, ba, bs * 10 / 115200, ba * 10 / 115200, bs * 10 / 921600,
            bs * 10 / 3000000 >> md
    }'
done <<EOF
$M/OBJ/WusonOBJ.obj --rotate 0,150,0
$M/OFF/Wuson.off
$M/Collada/human.zae
$M/BLEND/SuzanneSubdiv_252.blend
$M/glTF2/2CylinderEngine-glTF-Binary/2CylinderEngine.glb
sphere:64
torus:48
EOF
rm -f "$out/link-sent.json" "$out/link-all.json"
echo "  BENCH   link ($csv)"
