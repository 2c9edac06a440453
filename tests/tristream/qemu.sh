#!/usr/bin/env bash
# tests/tristream/qemu.sh - tristream against the real firmware in QEMU: `--port qemu`, a
# firmware started separately with its UART on TCP (the command `make run
# QEMU_SERIAL=tcp:127.0.0.1:PORT` runs), the serial path over a pty (QEMU -serial pty), a line
# with garbage bursts injected (fakedev proxy), and a device reset in the middle of a frame
# (QMP system_reset: the host must replay and lose nothing). Every frame's framebuffer CRC must
# equal the one `render --model` computes on the host for the same scene. Frames larger than
# the device's framebuffer are refused right after the handshake.
set -u
. "$(dirname "$0")/lib.sh"
BUILD=${BUILD:-build/qemu-virt}
FW=$BUILD/firmware.elf
RUN=boards/qemu-virt/run
if [ ! -f "$FW" ]; then
    echo "# $FW does not exist (the firmware app has no sources yet): nothing to test"
    finish
fi
json_field() { sed -nE "s/.*\"$1\": \"?([^\",}]*)\"?.*/\1/p" "$2"; }

# A scene with both record kinds, and a mesh.
cat >"$WORK/s.tri" <<'TRI'
size 96 64
tri  2 2 0.5 255 0 0   90 4 0.5 0 255 0   10 60 0.5 0 0 255
trin 20 10 0.25 -0.3 -0.2 -1   80 20 0.25 0.4 0 -1   40 62 0.25 0 0.5 -1
TRI
# 20 quads of 20 materials: 16 device materials (palette.h), more state than one SET_STATE holds.
: >"$WORK/m20.mtl"
{
    echo "mtllib m20.mtl"
    for i in $(seq 0 19); do
        x=$((i % 5)); y=$((i / 5)); b=$((i * 4 + 1))
        echo "newmtl c$i" >>"$WORK/m20.mtl"
        echo "Kd 0.$((10 + i * 4)) 0.$(((i * 3) % 10))0 0.$((90 - i * 3))" >>"$WORK/m20.mtl"
        echo "v $x $y 0"; echo "v $((x + 1)) $y 0"; echo "v $((x + 1)) $((y + 1)) 0"; echo "v $x $((y + 1)) 0"
        echo "usemtl c$i"; echo "f $b $((b + 1)) $((b + 2)) $((b + 3))"
    done
} >"$WORK/m20.obj"
SCENES=("$WORK/s.tri" "sphere:24" "$WORK/m20.obj")
# A small framebuffer keeps the readback (about 55 KB/s through QEMU's UART) short.
SIZE="--width 160 --height 120"
declare -A MODEL_CRC
for s in "${SCENES[@]}"; do
    expect_rc 0 "render $s --model" $TS render "$s" $SIZE --model --json --out "$WORK/m.png"
    MODEL_CRC[$s]=$(json_field fb_crc "$WORK/out")
done

for s in "${SCENES[@]}"; do
    expect_rc 0 "render $s --port qemu" $TS render "$s" $SIZE --port qemu --firmware "$FW" --json \
        --out "$WORK/q.png" --timeout 30
    crc=$(json_field fb_crc "$WORK/out")
    check "  framebuffer CRC $crc equals the host model's ${MODEL_CRC[$s]}" test "$crc" = "${MODEL_CRC[$s]}"
done
check "  frame.png written" test -s "$WORK/q.png"
expect_rc 0 "the 20-material scene's state takes two SET_STATE messages" $TS render "$WORK/m20.obj" \
    $SIZE --port qemu --firmware "$FW" --json -v -v --timeout 30
check "  two sent ($(grep -c 'tx SET_STATE seq' "$WORK/err"))" test "$(grep -c 'tx SET_STATE seq' "$WORK/err")" -ge 2
check "  framebuffer CRC equals the host model's" test "$(json_field fb_crc "$WORK/out")" = "${MODEL_CRC[$WORK/m20.obj]}"

free_port() { # a free local TCP port (bound by fakedev's listener for a moment)
    local p pid; coproc FP { FAKEDEV_SECONDS=1 exec "$FAKEDEV" tcp close; }; pid=$FP_PID
    read -r -t 5 p <&"${FP[0]}"; kill "$pid" 2>/dev/null; wait "$pid" 2>/dev/null; echo "$p"
}
start_qemu() { # serial [extra QEMU args]: boots the firmware like `make run`; sets QPID
    QEMU_SERIAL=$1 "$RUN" "$FW" "${@:2}" >"$WORK/qemu.log" 2>&1 &
    QPID=$!
}
stop_qemu() { kill "$QPID" 2>/dev/null; wait "$QPID" 2>/dev/null; }
wait_listen() { # port: until QEMU listens (bounded)
    local i; for i in $(seq 50); do (exec 3<>/dev/tcp/127.0.0.1/$1) 2>/dev/null && return 0; sleep 0.1; done; return 1
}

# --- TCP to a firmware started separately ------------------------------------------------------
P=$(free_port)
start_qemu "tcp:127.0.0.1:$P,server=on,wait=off"
wait_listen "$P"
expect_rc 0 "render over tcp:127.0.0.1:$P (make run QEMU_SERIAL=tcp:...)" \
    $TS render sphere:24 $SIZE --port tcp:127.0.0.1:$P --json --out "$WORK/t.png" --timeout 30
crc=$(json_field fb_crc "$WORK/out")
check "  framebuffer CRC equals the model's" test "$crc" = "${MODEL_CRC[sphere:24]}"
expect_rc 0 "info over the same firmware (second session)" $TS info --port tcp:127.0.0.1:$P --json
check "  info reports the protocol" grep -q '"proto": "TRILINK 1\.' "$WORK/out"
check "  and the firmware's counters by name (one handshake at least, frames sent)" \
    grep -qE '"frames_tx": [1-9][0-9]*, .*"handshakes": [1-9]' "$WORK/out"
check "  and the framebuffer it holds (640x480)" grep -q 'framebuffer 640x480' "$WORK/out"
# Larger frames are refused after the handshake, before any triangle is streamed (they used
# to stream the whole frame and then fail with "the device rendered 320x240").
for size in "641 480" "1000 100"; do
    set -- $size
    t0=$SECONDS
    expect_rc 2 "render --width $1 --height $2 over tcp" $TS render sphere:24 --width $1 \
        --height $2 --port tcp:127.0.0.1:$P --out "$WORK/big.png" --timeout 30
    check "  refused at once ($((SECONDS - t0)) s <= 3 s)" test $((SECONDS - t0)) -le 3
    err_has "  says the device's limit" "frame is $1x$2, but the device's framebuffer holds at most 640x480"
done
check "  no frame file was written" test ! -e "$WORK/big.png"
stop_qemu

# --- serial over a pty -----------------------------------------------------------------------------
start_qemu pty
for i in $(seq 50); do
    PTY=$(sed -nE 's/.*char device redirected to (\/dev\/pts\/[0-9]+).*/\1/p' "$WORK/qemu.log")
    [ -n "$PTY" ] && break; sleep 0.1
done
check "QEMU -serial pty printed its pty ($PTY)" test -n "$PTY"
expect_rc 0 "render over serial:$PTY" $TS render "$WORK/s.tri" $SIZE --port serial:$PTY --json \
    --out "$WORK/p.png" --timeout 30
crc=$(json_field fb_crc "$WORK/out")
check "  framebuffer CRC equals the model's" test "$crc" = "${MODEL_CRC[$WORK/s.tri]}"
stop_qemu

# --- garbage on the line ------------------------------------------------------------------------
P=$(free_port)
start_qemu "tcp:127.0.0.1:$P,server=on,wait=off"
wait_listen "$P"
coproc PROXY { FAKEDEV_SECONDS=60 exec "$FAKEDEV" proxy "$P" 700; }
PROXY_PID_SAVED=$PROXY_PID
read -r -t 5 PP <&"${PROXY[0]}"
expect_rc 0 "render through a line with a garbage burst every 700 bytes" \
    $TS render sphere:24 $SIZE --port tcp:127.0.0.1:$PP --json --out "$WORK/g.png" --timeout 30
crc=$(json_field fb_crc "$WORK/out")
check "  framebuffer CRC still equals the model's" test "$crc" = "${MODEL_CRC[sphere:24]}"
retx=$(json_field retransmissions "$WORK/out")
check "  the damage was repaired by retransmission ($retx)" test "${retx:-0}" -gt 0
kill "$PROXY_PID_SAVED" 2>/dev/null; wait "$PROXY_PID_SAVED" 2>/dev/null
stop_qemu

# --- the device resets in the middle of a frame ----------------------------------------------------
P=$(free_port)
QP=$(free_port)
start_qemu "tcp:127.0.0.1:$P,server=on,wait=off" -qmp "tcp:127.0.0.1:$QP,server=on,wait=off"
wait_listen "$P"
expect_rc 0 "reference render of sphere:64 --model" $TS render sphere:64 $SIZE --model --immediate --json
want=$(json_field fb_crc "$WORK/out")
# --send-all: every triangle crosses the link, so the frame is still streaming at the reset;
# --immediate: streamed (a retained mesh across resets is tests/mesh/retained.sh's).
$TS render sphere:64 $SIZE --send-all --immediate --port tcp:127.0.0.1:$P --json -v --timeout 30 >"$WORK/r.json" 2>"$WORK/r.err" &
TPID=$!
for i in $(seq 100); do grep -q "link up" "$WORK/r.err" && break; sleep 0.1; done
sleep 0.5
exec 5<>/dev/tcp/127.0.0.1/$QP
printf '{"execute":"qmp_capabilities"}\n{"execute":"system_reset"}\n' >&5
wait $TPID
rc=$?
exec 5>&-
check "render survives a system_reset mid-frame (exit $rc)" test $rc = 0
resets=$(json_field device_resets "$WORK/r.json")
check "  the reset was seen ($resets) and the frame replayed" test "${resets:-0}" -ge 1
crc=$(json_field fb_crc "$WORK/r.json")
check "  nothing lost: framebuffer CRC $crc equals the model's $want" test "$crc" = "$want"
stop_qemu
finish
