#!/usr/bin/env bash
# tests/tristream/readback.sh - READBACK_RLE through the real firmware in QEMU (TRILINK v1.1):
# the make demo frame (WusonOBJ, 320x240, adaptive) read back as its drawn rectangle, coded,
# must equal the host model's framebuffer (the device's CRC asked with --fb-crc, and the PNG
# byte for byte) and take at most a tenth of the 307,200 framebuffer bytes (the goal of issue
# 15; measured 29,445). Without --fb-crc the device skips the CRC, which cpu_instr then no
# longer counts: at least 2 M instructions fewer (10 per byte: 3.1 M measured). --readback none
# reads nothing back; with --out it is a usage error.
set -u
. "$(dirname "$0")/lib.sh"
BUILD=${BUILD:-build/qemu-virt}
FW=$BUILD/firmware.elf
MESH=$MODELS/OBJ/WusonOBJ.obj
if [ ! -f "$FW" ] || [ ! -f "$MESH" ]; then
    echo "# $FW or $MESH missing: nothing to test"
    finish
fi
field() { sed -nE "s/.*\"$1\": \"?([^\",}]*)\"?.*/\1/p" "$2"; }
VIEW="--rotate 0,150,0 --shading adaptive"
Q="--port qemu --firmware $FW --timeout 60"

# shellcheck disable=SC2086
expect_rc 0 "the demo frame in --model" "$TS" render "$MESH" $VIEW --model --json \
    --out "$WORK/model.png"
cp "$WORK/out" "$WORK/model.json"
# shellcheck disable=SC2086
expect_rc 0 "the demo frame in QEMU with --fb-crc" "$TS" render "$MESH" $VIEW $Q --fb-crc \
    --json --out "$WORK/crc.png"
cp "$WORK/out" "$WORK/crc.json"
check "  read back by READBACK_RLE, checked against the device's CRC" \
    grep -q '"readback": "rle".*"fb_crc_checked": true' "$WORK/crc.json"
mcrc=$(field fb_crc "$WORK/model.json")
qcrc=$(field fb_crc "$WORK/crc.json")
check "  its framebuffer CRC $qcrc equals the model's $mcrc" test -n "$qcrc" -a "$qcrc" = "$mcrc"
check "  the PNG equals the model's byte for byte" cmp -s "$WORK/crc.png" "$WORK/model.png"
bytes=$(field readback_bytes "$WORK/crc.json")
check "  $bytes readback bytes, at least 10x fewer than 307200" \
    test -n "$bytes" -a "$((bytes * 10))" -le 307200
mbytes=$(field readback_bytes "$WORK/model.json")
check "  the same bytes as --model's readback ($mbytes)" test "$bytes" = "$mbytes"

# shellcheck disable=SC2086
expect_rc 0 "the demo frame in QEMU without --fb-crc" "$TS" render "$MESH" $VIEW $Q --json \
    --out "$WORK/nocrc.png"
cp "$WORK/out" "$WORK/nocrc.json"
check "  not checked against a device CRC, the same PNG" \
    sh -c "grep -q '\"fb_crc_checked\": false' '$WORK/nocrc.json' && cmp -s '$WORK/nocrc.png' '$WORK/model.png'"
with=$(field cpu_instr "$WORK/crc.json")
without=$(field cpu_instr "$WORK/nocrc.json")
check "  cpu_instr $without without the CRC, $with with it: >= 2000000 fewer" \
    test -n "$with" -a -n "$without" -a "$((with - without))" -ge 2000000

expect_rc 0 "--readback none: only the result" "$TS" render sphere:12 --width 64 --height 48 \
    $Q --readback none --json
check "  says so and has no metrics" grep -q '"readback": "none".*"metrics": null' "$WORK/out"
expect_rc 2 "--readback none with --out is a usage error" "$TS" render sphere:12 --model \
    --readback none --out "$WORK/x.png"
expect_rc 2 "--readback sometimes is a usage error" "$TS" render sphere:12 --model \
    --readback sometimes
finish
