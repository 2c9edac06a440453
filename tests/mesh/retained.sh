#!/usr/bin/env bash
# tests/mesh/retained.sh - retained mode against the real firmware in QEMU (TRILINK v1.1 MESH,
# firmware/link/PROTOCOL.md section 13): `tristream spin` of WusonOBJ (all 3,732 triangles,
# adaptive) gives, frame by frame, the framebuffer CRCs `spin --model` computes on the host
# (the same fixed-point vertex stage and renderer), at most 256 link bytes a frame (the goal of
# issue 15), within 1 level of the double reference; the host killed mid-upload resumes the
# upload where the device stands (it does not send it again); a device reset (QMP
# system_reset) between frames loses nothing: the rebooted device's store is empty, the host
# uploads again and every frame still equals the model's. Prints the device cycles a frame
# (the goal is 5 M; measured, not asserted).
set -u
. "$(dirname "$0")/../tristream/lib.sh"
BUILD=${BUILD:-build/qemu-virt}
FW=$BUILD/firmware.elf
RUN=boards/qemu-virt/run
MESH=$MODELS/OBJ/WusonOBJ.obj
if [ ! -f "$FW" ] || [ ! -f "$MESH" ]; then
    echo "# $FW or $MESH missing: nothing to test"
    finish
fi
crcs() { sed -nE 's/.*"fb_crc": "([0-9a-f]+)".*/\1/p' "$1" | tr '\n' ' '; }
free_port() { python3 -c 'import socket; s=socket.socket(); s.bind(("127.0.0.1",0)); print(s.getsockname()[1])'; }
wait_listen() { local i; for i in $(seq 50); do (exec 3<>/dev/tcp/127.0.0.1/$1) 2>/dev/null && return 0; sleep 0.1; done; return 1; }
wait_for() { # file pattern seconds
    local i; for i in $(seq $(($3 * 10))); do grep -q "$2" "$1" 2>/dev/null && return 0; sleep 0.1; done; return 1
}

# --- QEMU and the model, frame by frame ----------------------------------------------------
NF=4
expect_rc 0 "spin --model, $NF frames" $TS spin "$MESH" --model --frames $NF --step 30 --json
cp "$WORK/out" "$WORK/model.json"
want=$(crcs "$WORK/model.json")
check "  $NF frames" test "$(grep -c '"frame"' "$WORK/model.json")" = $NF
check "  every frame within 1 level of the reference" \
    awk -F'"max_err": ' '{split($2, a, ","); if (a[1] + 0 > 1) bad = 1} END {exit bad}' "$WORK/model.json"
expect_rc 0 "spin --port qemu --fb-crc, $NF frames" timeout 300 $TS spin "$MESH" --port qemu --fb-crc --firmware "$FW" \
    --frames $NF --step 30 --json --timeout 60
cp "$WORK/out" "$WORK/qemu.json"
got=$(crcs "$WORK/qemu.json")
check "  framebuffer CRCs ($got) equal the model's ($want)" test "$got" = "$want"
check "  at most 256 link bytes a frame (issue 15's goal): $(sed -nE 's/.*"link_bytes": ([0-9]+).*/\1/p' "$WORK/qemu.json" | tr '\n' ' ')" \
    awk -F'"link_bytes": ' '{split($2, a, ","); if (a[1] + 0 > 256 || a[1] + 0 == 0) bad = 1} END {exit bad}' "$WORK/qemu.json"
echo "# device cycles a frame (WusonOBJ, 320x240, adaptive, retained; goal 5 M):" \
    "$(sed -nE 's/.*"device_cycles": ([0-9]+).*/\1/p' "$WORK/qemu.json" | tr '\n' ' ')"

# --- the host killed mid-upload, then restarted: the upload resumes ------------------------------
P=$(free_port)
QP=$(free_port)
QEMU_SERIAL="tcp:127.0.0.1:$P,server=on,wait=off" "$RUN" "$FW" -qmp "tcp:127.0.0.1:$QP,server=on,wait=off" \
    >"$WORK/qemu.log" 2>&1 &
QPID=$!
wait_listen "$P"
$TS spin "$MESH" --port tcp:127.0.0.1:$P --frames 1 -v >"$WORK/a.out" 2>"$WORK/a.err" &
TPID=$!
wait_for "$WORK/a.err" "link up" 30
sleep 2
{ kill -9 $TPID; wait $TPID; } 2>/dev/null # a host that dies: no RESET, nothing said
expect_rc 0 "spin again after the host was killed mid-upload" timeout 120 $TS spin "$MESH" --fb-crc \
    --port tcp:127.0.0.1:$P --frames 2 --step 30 --timeout 60
sed -n 's/^spin .*upload \([0-9]*\) bytes (\([0-9]*\) sent, \([0-9]*\) resumed).*/\1 \2 \3/p' "$WORK/out" >"$WORK/up"
read -r total sent resumed <"$WORK/up"
check "  resumed (${resumed:-?} time), not restarted: ${sent:-?} of ${total:-?} bytes sent" \
    test "${resumed:-0}" = 1 -a "${sent:-0}" -gt 0 -a "${sent:-0}" -lt "${total:-0}"
check "  the frames equal the model's" test "$(sed -nE 's/.*fb crc ([0-9a-f]+).*/\1/p' "$WORK/out" | tr '\n' ' ')" \
    = "$(echo "$want" | cut -d' ' -f1-2) "

# --- a device reset between frames: nothing lost -------------------------------------------------
$TS spin "$MESH" --port tcp:127.0.0.1:$P --frames 3 --step 30 --width 160 --height 120 \
    --out-dir "$WORK/png" --timeout 60 >"$WORK/b.out" 2>"$WORK/b.err" &
TPID=$!
expect_rc 0 "spin --model at 160x120 (the reference CRCs)" $TS spin "$MESH" --model --frames 3 \
    --step 30 --width 160 --height 120 --json
want=$(crcs "$WORK/out")
wait_for "$WORK/b.out" "^frame   0" 120
exec 5<>/dev/tcp/127.0.0.1/$QP
printf '{"execute":"qmp_capabilities"}\n{"execute":"system_reset"}\n' >&5
wait $TPID
rc=$?
exec 5>&-
check "spin survives a system_reset after its first frame (exit $rc)" test $rc = 0
got=$(sed -nE 's/.*fb crc ([0-9a-f]+).*/\1/p' "$WORK/b.out" | tr '\n' ' ')
check "  nothing lost: the 3 frames' CRCs ($got) equal the model's ($want)" test "$got" = "$want"
check "  the reset was seen, the rebooted device empty and the whole mesh uploaded again: $(grep '^spin' "$WORK/b.out" | sed 's/.*upload/upload/')" \
    grep -qE "[(]${total:-x} sent, 0 resumed[)].* [1-9][0-9]* device resets" "$WORK/b.out"
check "  a PNG a frame and the contact sheet" test -s "$WORK/png/frame-002.png" -a -s "$WORK/png/contact.png"
kill $QPID 2>/dev/null
wait $QPID 2>/dev/null
finish
