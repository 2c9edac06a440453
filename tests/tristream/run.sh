#!/usr/bin/env bash
# tests/tristream/run.sh - tristream's command line on bad input, without a device: missing,
# unsupported, malformed and empty scenes, NaN and huge coordinates, malformed .tri lines,
# bad options, wrong ports, nothing listening, and fake devices that stay silent, talk
# garbage or hang up (TCP and pty). Each must give a clear message, the documented exit code
# (host-tools/tristream/README.md) and finish within its bound.
set -u
. "$(dirname "$0")/lib.sh"

# --- scenes --------------------------------------------------------------------------------
expect_rc 3 "missing mesh file" $TS ref "$WORK/none.obj" --out "$WORK/x.png"
err_has "  says which file and why" "none.obj: No such file"
echo "solid x" >"$WORK/x.unknownext"
expect_rc 3 "unsupported mesh format" $TS ref "$WORK/x.unknownext" --out "$WORK/x.png"
err_has "  says unsupported" "unsupported file type"
if [ -d "$MODELS/invalid" ]; then
    expect_rc 3 "malformed OBJ (assimp-testmodels invalid/malformed.obj)" \
        $TS ref "$MODELS/invalid/malformed.obj" --out "$WORK/x.png"
    expect_rc 3 "empty PLY (invalid/empty.ply)" $TS ref "$MODELS/invalid/empty.ply" --out "$WORK/x.png"
    expect_rc 3 "absurd face count (invalid/OutOfMemory.off)" \
        $TS ref "$MODELS/invalid/OutOfMemory.off" --out "$WORK/x.png"
    expect_rc 3 "infinite coordinates (glTF2 BoxWithInfinites)" \
        $TS ref "$MODELS/glTF2/BoxWithInfinites-glTF-Binary/BoxWithInfinites.glb" --out "$WORK/x.png"
    err_has "  says non-finite" "non-finite"
fi
printf 'v 0 0 0\nv 1e300 0 0\nv 0 1 0\nf 1 2 3\n' >"$WORK/huge.obj"
expect_rc 3 "huge coordinates" $TS ref "$WORK/huge.obj" --out "$WORK/x.png"
printf 'v 0 0 0\nv 1 0 0\nv 2 0 0\nl 1 2 3\n' >"$WORK/lines.obj"
expect_rc 3 "mesh without triangles" $TS ref "$WORK/lines.obj" --out "$WORK/x.png"
printf '# ok\nsize 64 48\ntri 1 1 0 255 0 0 30 1 0 0 255 0 1 30 0 0 0 255\ntrin 1 1 0 0 0 -1 30 1 0 0 0 -1 1 x 0 0 0 -1\n' >"$WORK/bad.tri"
expect_rc 3 "malformed .tri line" $TS ref "$WORK/bad.tri" --out "$WORK/x.png"
err_has "  names file and line 4" "bad.tri:4: number 14 of 'trin' is not a number"
printf 'size 64 48\ntri 1 1 0 255 0 0 3000 1 0 0 255 0 1 30 0 0 0 255\n' >"$WORK/far.tri"
expect_rc 3 ".tri vertex beyond the guard band" $TS ref "$WORK/far.tri" --out "$WORK/x.png"
err_has "  names line 2" "far.tri:2: the second vertex"
: >"$WORK/empty.tri"
expect_rc 3 "empty .tri" $TS ref "$WORK/empty.tri" --out "$WORK/x.png"

# --- the reference and PNG output ------------------------------------------------------------
expect_rc 0 "ref of a generated torus" $TS ref torus:24 --out "$WORK/t.png" --rotate 60,0,0
check "  writes a PNG" test "$(head -c 8 "$WORK/t.png" | od -An -tx1 | tr -d ' ')" = 89504e470d0a1a0a
expect_rc 4 "unwritable output" $TS ref sphere --out /nonexistent-dir/x.png
err_has "  says cannot write" "cannot write"

# --- render --model: the firmware's code on the host ---------------------------------------------
printf 'size 96 64\ntri 2 2 0.5 255 0 0 90 4 0.5 0 255 0 10 60 0.5 0 0 255\ntrin 20 10 0.25 -0.3 -0.2 -1 80 20 0.25 0.4 0 -1 40 62 0.25 0 0.5 -1\n' >"$WORK/s.tri"
expect_rc 0 "render .tri --model" $TS render "$WORK/s.tri" --model --json --out "$WORK/m.png"
check "  JSON has the framebuffer CRC" grep -qE '"fb_crc": "[0-9a-f]{8}"' "$WORK/out"
check "  frame PNG written" test -s "$WORK/m.png"
expect_rc 0 "the model's error is within 1 level here (--max-err 1)" \
    $TS render "$WORK/s.tri" --model --max-err 1
expect_rc 7 "an error above --max-err is a mismatch" $TS render "$WORK/s.tri" --model --max-err 0.01
err_has "  says by how much" "max error .* exceeds --max-err"
if command -v valgrind >/dev/null; then
    expect_rc 0 "render --model under valgrind (no invalid access, no leak)" \
        valgrind -q --error-exitcode=9 --leak-check=full $TS render sphere:12 --model \
        --width 64 --height 48 --out "$WORK/v.png" --ref "$WORK/vr.png" --diff "$WORK/vd.png"
fi

# --- the command line ------------------------------------------------------------------------
expect_rc 0 "--help" $TS --help
expect_rc 0 "render --help" $TS render --help
expect_rc 0 "info --help" $TS info --help
expect_rc 0 "ports --help" $TS ports --help
expect_rc 2 "unknown command" $TS frobnicate
expect_rc 2 "unknown option" $TS render sphere --model --bogus
expect_rc 2 "unknown shading method" $TS render sphere --model --shading bogus
expect_rc 2 "zero light vector" $TS render sphere --model --light 0,0,0
expect_rc 2 "material out of range" $TS render sphere --model --material 0.1,0.5,0.5,5000
expect_rc 2 "render without a scene" $TS render --model
expect_rc 2 "render with both --port and --model" $TS render sphere --model --port qemu
expect_rc 2 "bad port syntax" $TS render sphere --port bogus:1
expect_rc 2 "bad baud rate" $TS info --port serial:/dev/null@123
expect_rc 0 "ports lists serial ports" $TS ports
expect_rc 0 "ports --json" $TS ports --json
check "  JSON is an array" grep -q '^\[' "$WORK/out"

# --- ports and devices that misbehave -----------------------------------------------------------
expect_rc 5 "nothing listening" $TS render sphere --port tcp:127.0.0.1:1 --out "$WORK/x.png"
err_has "  says connection refused" "Connection refused"
expect_rc 5 "serial device that does not exist" $TS info --port serial:/dev/tristream-none
expect_rc 5 "serial path that is not a tty" $TS info --port serial:/etc/hostname
expect_rc 5 "qemu with a missing firmware" $TS info --port qemu --firmware "$WORK/none.elf"
err_has "  says firmware not found" "firmware .* not found"

fake() { # kind mode: starts fakedev, sets FAKE (its port or pty) and FAKE_PID
    coproc FAKEDEV_PROC { FAKEDEV_SECONDS=30 exec "$FAKEDEV" "$1" "$2"; }
    FAKE_PID=$FAKEDEV_PROC_PID
    read -r -t 5 FAKE <&"${FAKEDEV_PROC[0]}"
}
bounded() { # seconds cmd...: runs cmd, sets ELAPSED, fails the bound check if too slow
    local t0=$SECONDS; "$@"; ELAPSED=$((SECONDS - t0))
}
for mode in silent garbage close; do
    fake tcp $mode
    bounded expect_rc 5 "device over TCP that is $mode" \
        $TS render sphere:8 --port tcp:127.0.0.1:$FAKE --out "$WORK/x.png" --timeout 3
    check "  gives up within the bound ($ELAPSED s <= 8 s)" test $ELAPSED -le 8
    kill $FAKE_PID 2>/dev/null; wait $FAKE_PID 2>/dev/null
done
err_has "  hang-up is reported" "closed the connection"
for mode in silent garbage; do
    fake pty $mode
    bounded expect_rc 5 "device on a pty ($FAKE) that is $mode" \
        $TS info --port serial:$FAKE --timeout 3
    check "  gives up within the bound ($ELAPSED s <= 8 s)" test $ELAPSED -le 8
    err_has "  says no answer" "no answer from the device"
    kill $FAKE_PID 2>/dev/null; wait $FAKE_PID 2>/dev/null
done
finish
