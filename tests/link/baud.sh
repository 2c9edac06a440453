#!/usr/bin/env bash
# tests/link/baud.sh - the baud switch end to end (firmware/link/baud.h): tristream against the
# real firmware in QEMU over a pty (-serial pty), which ignores the rate but must carry the whole
# exchange (HELLO at 115200, CONFIG, CONFIG_ACK, both switch, HELLO at the new rate); the frame
# must be bit-identical to `render --model`. Then: a second run shakes hands at 115200 and
# switches again (the first one's RESET returned the firmware to its boot rate; a pty cannot
# show the rate, the simulator does), a rate the firmware does not list is a
# clear error (exit 2), and a device without the feature (fakedev, a v1.0 device) goes on at
# 115200 with a one-line notice. The simulated line's cells (rates, throughput, lost frames,
# fallback) are tests/link/sim.c's B0-B5.
set -u
. "$(dirname "$0")/../tristream/lib.sh"
BUILD=${BUILD:-build/qemu-virt}
FW=$BUILD/firmware.elf
RUN=boards/qemu-virt/run
json_field() { sed -nE "s/.*\"$1\": \"?([^\",}]*)\"?.*/\1/p" "$2"; }

SCENE=sphere:12
SIZE="--width 96 --height 64"
expect_rc 0 "render $SCENE --model (the reference frame)" $TS render $SCENE $SIZE --model --json
want=$(json_field fb_crc "$WORK/out")

QEMU_SERIAL=pty "$RUN" "$FW" >"$WORK/qemu.log" 2>&1 &
QPID=$!
for i in $(seq 50); do
    PTY=$(sed -nE 's/.*char device redirected to (\/dev\/pts\/[0-9]+).*/\1/p' "$WORK/qemu.log")
    [ -n "$PTY" ] && break; sleep 0.1
done
check "QEMU -serial pty printed its pty ($PTY)" test -n "$PTY"

expect_rc 0 "render over serial:$PTY@230400 (start at 115200, switch)" $TS render $SCENE \
    $SIZE --port "serial:$PTY@230400" --json -v --timeout 30
check "  the switch happened: 115200 -> 230400" grep -q "line rate 115200 -> 230400 baud" "$WORK/err"
check "  and the session came up at the new rate" grep -q "switched to 230400 baud" "$WORK/err"
crc=$(json_field fb_crc "$WORK/out")
check "  framebuffer CRC $crc equals the model's $want" test "$crc" = "$want"
expect_rc 0 "a second session over serial:$PTY@230400 (starts at 115200 again) " $TS info \
    --port "serial:$PTY@230400" -v --timeout 30
check "  it lists its rates (115200, 230400)" grep -q "rates 115200, 230400" "$WORK/out"
check "  and switched again" grep -q "switched to 230400 baud" "$WORK/err"
expect_rc 2 "a rate the firmware does not offer (serial:$PTY@921600)" $TS info \
    --port "serial:$PTY@921600" --timeout 30
err_has "  says which rates it offers" "does not offer 921600 baud \(it offers 115200, 230400\)"
expect_rc 0 "after the refusal the firmware still answers at 115200" $TS info \
    --port "serial:$PTY" --timeout 30
kill "$QPID" 2>/dev/null; wait "$QPID" 2>/dev/null

coproc FAKE { FAKEDEV_SECONDS=30 exec "$FAKEDEV" pty device 2>/dev/null; }
FPID=$FAKE_PID
read -r -t 5 FPTY <&"${FAKE[0]}"
expect_rc 0 "a device without the feature, serial:$FPTY@921600" $TS info \
    --port "serial:$FPTY@921600" --timeout 10
err_has "  one-line notice, stays at 115200" "has no baud switch .*staying at 115200 baud"
check "  only one line on stderr" test "$(wc -l <"$WORK/err")" = 1
kill "$FPID" 2>/dev/null; wait "$FPID" 2>/dev/null
finish
