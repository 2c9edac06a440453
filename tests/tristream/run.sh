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

# --- the file's own data: normals, colours -----------------------------------------------------
json_field() { sed -nE "s/.*\"$1\": \"?([^\",}]*)\"?.*/\1/p" "$WORK/out"; }
if [ -f "$MODELS/STL/Spider_binary.stl" ]; then
    expect_rc 0 "Spider_binary.stl (inverted facet normals)" \
        $TS render "$MODELS/STL/Spider_binary.stl" --model --json
    err_has "  says once that the normals are flipped" "point against the counter-clockwise winding"
    check "  only once" test "$(grep -c 'point against' "$WORK/err")" = 1
    expect_rc 0 "  --keep-normals" $TS render "$MODELS/STL/Spider_binary.stl" --model --json \
        --keep-normals --out "$WORK/k.png"
    check "  keeps them silently" test ! -s "$WORK/err"
fi
if [ -f "$MODELS/OBJ/cube_with_vertexcolors.obj" ]; then
    V="$MODELS/OBJ/cube_with_vertexcolors.obj --rotate 30,40,0"
    # The reference renders the same materials: within a level or two, not a colour apart.
    expect_rc 0 "vertex colours reach the device and the reference (--max-err 2)" \
        $TS render $V --model --json --max-err 2
    own=$(json_field fb_crc)
    expect_rc 0 "  --color overrides them" $TS render $V --model --json --color 200,150,90 --max-err 2
    check "  a different frame ($own vs $(json_field fb_crc))" test "$own" != "$(json_field fb_crc)"
fi
if [ -f "$MODELS/OBJ/spider.obj" ]; then
    expect_rc 0 "spider.obj's 6 materials, device vs reference (--max-err 3)" \
        $TS render "$MODELS/OBJ/spider.obj" --model --max-err 3
fi

# --- only the triangles that own a pixel are sent; the frame stays bit-identical ----------------
# Bench meshes and their cameras, real meshes, and other methods; --send-all sends everything.
PRUNE_SCENES=("sphere:12" "sphere:64" "torus:48 --rotate 60,0,0" "sphere:160 --width 160 --height 120"
    "torus:48 --shading phong" "sphere:64 --shading bisection --width 96 --height 72")
for f in "OFF/Wuson.off --rotate 0,-90,0" "Collada/human.zae" "OBJ/spider.obj --shading highlight" \
    "OBJ/regr01.obj" "BLEND/4Cubes4Mats_248.blend --rotate 20,30,0"; do
    [ -f "$MODELS/${f%% *}" ] && PRUNE_SCENES+=("$MODELS/$f")
done
for sc in "${PRUNE_SCENES[@]}"; do
    # shellcheck disable=SC2086
    expect_rc 0 "${sc#"$MODELS/"} --model, hidden triangles dropped" $TS render $sc --model --json
    crc=$(json_field fb_crc); sent=$(json_field triangles); hidden=$(json_field hidden_dropped)
    case $sc in *human.zae) HUMAN_HIDDEN=$hidden ;; esac
    # shellcheck disable=SC2086
    expect_rc 0 "  --send-all" $TS render $sc --model --json --send-all
    check "  same fb crc $crc = $(json_field fb_crc); $sent sent + $hidden dropped = $(json_field triangles)" \
        test "$crc" = "$(json_field fb_crc)" -a $((sent + hidden)) = "$(json_field triangles)" \
        -a "$(json_field hidden_dropped)" = 0
done
if [ -n "${HUMAN_HIDDEN:-}" ]; then
    check "  human.zae: most of its 17,9xx front faces dropped ($HUMAN_HIDDEN > 10000)" \
        test "$HUMAN_HIDDEN" -gt 10000
fi
# A triangle behind another everywhere, and one exactly as deep drawn second (the first keeps
# the pixel on a tie): both dropped, the frame unchanged.
printf 'size 64 48\ntrin 1 1 0.5 0 0 -1 60 1 0.5 0 0 -1 1 46 0.5 0 0 -1\ntrin 5 5 0.7 0 0 -1 20 5 0.7 0 0 -1 5 20 0.7 0 0 -1\ntrin 3 3 0.5 0 0 -1 30 3 0.5 0 0 -1 3 30 0.5 0 0 -1\n' >"$WORK/hid.tri"
expect_rc 0 "hidden and tied triangles of a .tri" $TS render "$WORK/hid.tri" --model --json
crc=$(json_field fb_crc)
check "  2 of 3 dropped ($(json_field hidden_dropped))" test "$(json_field hidden_dropped)" = 2
expect_rc 0 "  --send-all" $TS render "$WORK/hid.tri" --model --json --send-all
check "  same frame" test "$crc" = "$(json_field fb_crc)"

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
