#!/usr/bin/env bash
# tests/tristream/run.sh - tristream's command line on bad input, without a device: missing,
# unsupported, malformed and empty scenes, NaN and huge coordinates, malformed .tri lines,
# .tri names on devices and FIFOs, escape sequences in scene files, bad options and options a
# command does not use, lights behind the scene, frames larger than the framebuffer,
# unwritable outputs (found before any work; a failed write never removes what it did not
# create; stdout too), wrong ports and host names, nothing listening, fake devices that stay
# silent, talk garbage or hang up (TCP and pty), and a well-behaved fake device with a hostile
# firmware id (JSON and terminal hygiene, progress bars). Each must give a clear message, the
# documented exit code (host-tools/tristream/README.md) and finish within its bound.
set -u
. "$(dirname "$0")/lib.sh"

json_ok() { python3 -c 'import json,sys; json.load(open(sys.argv[1], encoding="utf-8"))' "$1" 2>/dev/null; }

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
# A .tri name on something that is not a regular file: refused at once, as a mesh path is
# (/dev/zero used to read 2 GB before "no triangles"; a FIFO blocked forever).
ln -s /dev/zero "$WORK/zero.tri"
bounded() { # seconds cmd...: runs cmd, sets ELAPSED
    local t0=$SECONDS; "$@"; ELAPSED=$((SECONDS - t0))
}
bounded expect_rc 3 ".tri that is /dev/zero" timeout 20 $TS ref "$WORK/zero.tri" --out "$WORK/x.png"
err_has "  says not a regular file" "zero.tri: not a regular file"
check "  at once ($ELAPSED s <= 2 s)" test $ELAPSED -le 2
mkfifo "$WORK/fifo.tri"
bounded expect_rc 3 ".tri that is a FIFO" timeout 20 $TS ref "$WORK/fifo.tri" --out "$WORK/x.png"
check "  at once, not blocked ($ELAPSED s <= 2 s)" test $ELAPSED -le 2
# Bytes of the file are escaped in messages: no escape sequence reaches the terminal.
printf 'size 8 8\n\033[2J\033]0;pwned\007\x7f\xff\n' >"$WORK/esc.tri"
expect_rc 3 ".tri with escape sequences in a record word" $TS ref "$WORK/esc.tri" --out "$WORK/x.png"
err_has "  the word is shown escaped" "esc.tri:2: unknown record '\\\\x1b\\[2J\\\\x1b\\]0;pwned"
check "  no control byte or byte >= 0x7F on stderr" \
    test "$(LC_ALL=C tr -d '\n -~' <"$WORK/err" | wc -c)" -eq 0

# --- the reference and PNG output ------------------------------------------------------------
expect_rc 0 "ref of a generated torus" $TS ref torus:24 --out "$WORK/t.png" --rotate 60,0,0
check "  writes a PNG" test "$(head -c 8 "$WORK/t.png" | od -An -tx1 | tr -d ' ')" = 89504e470d0a1a0a
expect_rc 4 "unwritable output" $TS ref sphere --out /nonexistent-dir/x.png
err_has "  says cannot write" "cannot write"
expect_rc 0 "ref --json" $TS ref sphere:8 --out "$WORK/t.png" --json
check "  prints one JSON object with the scene and the size" \
    grep -qE '^\{"scene": "sphere:8", .*"width": 320, "height": 240, .*"out": ' "$WORK/out"
if command -v python3 >/dev/null; then
    check "  which parses as JSON" json_ok "$WORK/out"
fi
expect_rc 2 "ref --port: a render option is refused, not ignored" $TS ref sphere --out "$WORK/t.png" --port qemu
err_has "  names the option" "ref: --port does not apply"
expect_rc 2 "ref --model is refused" $TS ref sphere --out "$WORK/t.png" --model
expect_rc 2 "info --width is refused" $TS info --port tcp:127.0.0.1:1 --width 64
# Outputs are checked before any work: with nothing listening, an unwritable --out, --ref or
# --diff is exit 4, not the link's 5 after loading and streaming.
for o in out ref diff; do
    expect_rc 4 "unwritable --$o found before connecting" $TS render sphere \
        --port tcp:127.0.0.1:1 --$o /nonexistent-dir/x.png
done
expect_rc 4 "--out a directory, found before connecting" $TS render sphere --port tcp:127.0.0.1:1 --out "$WORK"
check "  the probe leaves nothing behind" test ! -e "$WORK/probe.png"
expect_rc 5 "  (a writable --out then fails on the link)" $TS render sphere --port tcp:127.0.0.1:1 \
    --out "$WORK/probe.png"
check "  and the probe did not leave the file" test ! -e "$WORK/probe.png"
# A failed PNG write removes only a file the tool created: never a device node or a symlink.
ln -s /proc/self/fd/1 "$WORK/stdout.png"
expect_rc 4 "--out a symlink to stdout, stdout /dev/full" sh -c "$TS ref sphere:8 --out $WORK/stdout.png >/dev/full"
err_has "  says why" "No space left on device"
check "  the symlink is still there" test -L "$WORK/stdout.png"
if mknod "$WORK/full.png" c 1 7 2>/dev/null; then
    expect_rc 4 "--out a device node (a copy of /dev/full)" $TS ref sphere:8 --out "$WORK/full.png"
    check "  the node is still there" test -c "$WORK/full.png"
fi
# A file the tool created itself is removed when the write fails (here: past RLIMIT_FSIZE,
# SIGXFSZ ignored so the write returns EFBIG), so no truncated PNG is left behind.
expect_rc 4 "a PNG write that fails half-way (ulimit -f 2)" \
    sh -c "trap '' XFSZ; ulimit -f 2; exec $TS ref sphere --out $WORK/partial.png"
err_has "  says why" "File too large"
check "  the partial file it created is gone" test ! -e "$WORK/partial.png"
echo "the previous frame" >"$WORK/old.png"
expect_rc 4 "the same failure over an existing PNG" \
    sh -c "trap '' XFSZ; ulimit -f 2; exec $TS ref sphere --out $WORK/old.png"
check "  keeps the old file's bytes" test "$(cat "$WORK/old.png")" = "the previous frame"
check "  and leaves no temporary file" test "$(ls "$WORK" | grep -c '^old\.png')" = 1
expect_rc 4 "a summary that cannot be written is a failure (--json > /dev/full)" \
    sh -c "$TS render sphere:8 --model --json >/dev/full"
err_has "  says so" "cannot write the standard output"

# --- render --model: the firmware's code on the host ---------------------------------------------
printf 'size 96 64\ntri 2 2 0.5 255 0 0 90 4 0.5 0 255 0 10 60 0.5 0 0 255\ntrin 20 10 0.25 -0.3 -0.2 -1 80 20 0.25 0.4 0 -1 40 62 0.25 0 0.5 -1\n' >"$WORK/s.tri"
expect_rc 0 "render .tri --model" $TS render "$WORK/s.tri" --model --json --out "$WORK/m.png"
check "  JSON has the framebuffer CRC" grep -qE '"fb_crc": "[0-9a-f]{8}"' "$WORK/out"
check "  frame PNG written" test -s "$WORK/m.png"
expect_rc 0 "the model's error is within 1 level here (--max-err 1)" \
    $TS render "$WORK/s.tri" --model --max-err 1
expect_rc 7 "an error above --max-err is a mismatch" $TS render "$WORK/s.tri" --model --max-err 0.01
err_has "  says by how much" "max error .* exceeds --max-err"
printf 'size 32 32\ntri 0 0 0.5 255 0 0 32 0 0.5 255 0 0 0 32 0.5 255 0 0\n' >"$WORK/flat.tri"
expect_rc 0 "a perfect match (infinite PSNR) in JSON" $TS render "$WORK/flat.tri" --model --json
check "  PSNR is null, not the string \"inf\"" grep -q '"psnr":{"r":null,"g":null,"b":null,"all":null}' "$WORK/out"
if command -v python3 >/dev/null; then
    check "  the summary parses as JSON" json_ok "$WORK/out"
fi
# Frame sizes: the model holds 640x480 like every board; larger is refused before rendering.
expect_rc 0 "render --model 640x480 (the framebuffer every board holds)" $TS render sphere:16 \
    --model --width 640 --height 480
for size in "641 480" "1000 100" "640 481"; do
    set -- $size
    expect_rc 2 "render --model --width $1 --height $2 is refused" $TS render sphere:16 --model \
        --width $1 --height $2
    err_has "  says the limit" "frame is $1x$2, but the model's framebuffer holds at most 640x480"
done
expect_rc 0 "ref renders beyond the device's limit (1000x100)" $TS ref sphere:16 --width 1000 \
    --height 100 --out "$WORK/wide.png"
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
    expect_rc 0 "${sc#"$MODELS/"} --model, hidden triangles dropped" $TS render $sc --model --immediate --json
    crc=$(json_field fb_crc); sent=$(json_field triangles); hidden=$(json_field hidden_dropped)
    case $sc in *human.zae) HUMAN_HIDDEN=$hidden ;; esac
    # shellcheck disable=SC2086
    expect_rc 0 "  --send-all" $TS render $sc --model --immediate --json --send-all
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
expect_rc 2 "light straight behind the scene" $TS render sphere --model --light 0,0,1
expect_rc 2 "light behind the scene once quantized (x = 1e-5)" $TS render sphere --model --light 0.00001,0,1
err_has "  shows the wire value" "\(0, 0, 16384\) / 16384 on the wire"
expect_rc 2 "  the reference refuses it too (it used to exit 1)" $TS ref sphere --light 0.00001,0,1 --out "$WORK/x.png"
expect_rc 0 "a light just off that axis renders (x = 0.001)" $TS render sphere:8 --model --light 0.001,0,1
expect_rc 2 "--up 0,0,0" $TS render sphere --model --up 0,0,0
expect_rc 0 "render --help states the device's frame limit" $TS render --help
check "  (640x480, from the handshake)" grep -q "640x480 on every board" "$WORK/out"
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
expect_rc 5 "a host name that does not resolve" $TS info --port tcp:nohost.invalid:5
err_has "  says so (not 'No route to host')" "cannot resolve host 'nohost.invalid'"
expect_rc 5 "serial device that does not exist" $TS info --port serial:/dev/tristream-none
expect_rc 5 "serial path that is not a tty" $TS info --port serial:/etc/hostname
expect_rc 5 "qemu with a missing firmware" $TS info --port qemu --firmware "$WORK/none.elf"
err_has "  says firmware not found" "firmware .* not found"

fake() { # kind mode: starts fakedev, sets FAKE (its port or pty) and FAKE_PID
    coproc FAKEDEV_PROC { FAKEDEV_SECONDS=30 exec "$FAKEDEV" "$1" "$2"; }
    FAKE_PID=$FAKEDEV_PROC_PID
    read -r -t 5 FAKE <&"${FAKEDEV_PROC[0]}"
}
unfake() { kill $FAKE_PID 2>/dev/null; wait $FAKE_PID 2>/dev/null; }

# --- a well-behaved fake device (firmware/app over a 4x1 frame double) -------------------------
# Its firmware id has an escape sequence, DEL, a byte that is not UTF-8, a valid UTF-8 letter,
# a quote and a backslash: `info --json` must stay valid JSON in UTF-8, the text must not pass
# escape sequences to the terminal.
export FAKEDEV_FW_ID=$(printf 'fw\033[31m\177\377\303\251"\\')
fake tcp device
expect_rc 0 "info --json of a device with a hostile firmware id" $TS info --port tcp:127.0.0.1:$FAKE --json
want=$(printf '"firmware": "fw\\u001b[31m\\u007f\\u00ff\303\251\\"\\\\"')
check "  the id is escaped ($want)" grep -qF "$want" "$WORK/out"
check "  the output is valid UTF-8" iconv -f UTF-8 -t UTF-8 "$WORK/out" -o /dev/null
if command -v python3 >/dev/null; then
    check "  and valid JSON" json_ok "$WORK/out"
    # every counter the firmware sends, by its name (LINK_CTR_LIST, MSG_STATUS_LIST), as a number
    check "  the STATUS counters are keyed by name" python3 -c '
import json, sys
st = json.load(open(sys.argv[1], encoding="utf-8"))["status"]
want = ["empty", "crc_err", "dup", "frames_rx_ok", "frames_tx", "bytes_tx", "retx", "rto",
        "handshakes", "peer_resets", "uart_overflow", "boot_id", "app_rejects", "frames_done"]
sys.exit(not (all(isinstance(st.get(k), int) for k in want) and st["handshakes"] >= 1
              and not any(k.startswith("counter") or k.isdigit() for k in st)))' "$WORK/out"
fi
unfake
fake tcp device
expect_rc 0 "info (text) of the same device, -v -v" $TS info --port tcp:127.0.0.1:$FAKE -v -v
check "  no control byte reaches the terminal" test "$(LC_ALL=C tr -d '\n -~' <"$WORK/out" | wc -c)" -eq 0
check "  the counters by name, in lines of at most 100 columns" sh -c "
    grep -qE '^status +empty=[0-9]+, oversize=[0-9]+,' '$WORK/out' &&
    grep -qE '^ +.*handshakes=[1-9]' '$WORK/out' &&
    awk '/^(status| )/ && length > 100 { bad = 1 } END { exit bad }' '$WORK/out'"
check "  no unnamed counter" test "$(grep -c 'counter' "$WORK/out")" -eq 0
check "  the trace names the messages (tx HELLO, tx STATUS_REQ, rx STATUS)" \
    sh -c "grep -q 'tx HELLO seq' '$WORK/err' && grep -q 'tx STATUS_REQ seq' '$WORK/err' &&
           grep -q 'rx STATUS seq' '$WORK/err' && ! grep -q 'type 0x' '$WORK/err'"
unfake
unset FAKEDEV_FW_ID
fake tcp device
bounded expect_rc 2 "a frame wider than the device's framebuffer (5x1 on a 4x1 device)" \
    $TS render sphere:8 --width 5 --height 1 --port tcp:127.0.0.1:$FAKE --out "$WORK/x.png"
err_has "  refused after the handshake, before streaming" "device's framebuffer holds at most 4x1"
check "  at once ($ELAPSED s <= 2 s)" test $ELAPSED -le 2
unfake
if command -v script >/dev/null; then
    fake tcp device
    script -qfec "$TS render sphere:8 --width 4 --height 1 --send-all --immediate --port tcp:127.0.0.1:$FAKE" \
        /dev/null >"$WORK/tty" 2>&1
    report $? "render on a terminal (script(1))"
    check "  draws the triangles' progress" grep -q "20/20 sent, 20 acked" "$WORK/tty"
    check "  and the readback's" grep -q "readback 16/16 bytes" "$WORK/tty"
    unfake
fi
fake tcp device
expect_rc 0 "render not on a terminal" $TS render sphere:8 --width 4 --height 1 --port tcp:127.0.0.1:$FAKE
check "  draws no progress (stderr empty)" test ! -s "$WORK/err"
unfake
fake tcp device
expect_rc 0 "render --json over a link" $TS render sphere:8 --width 4 --height 1 \
    --port tcp:127.0.0.1:$FAKE --json
if command -v python3 >/dev/null; then
    # the link's figures by name: counts as integers, the timer in ms (an RTT was measured)
    check "  valid JSON with the link's figures" python3 -c '
import json, sys
j = json.load(open(sys.argv[1], encoding="utf-8"))
counts = ["retransmissions", "rto_expiries", "fast_retransmissions", "spurious_retransmissions",
          "device_resets", "link_lost", "replays", "reconnects"]
sys.exit(not (all(isinstance(j[k], int) and j[k] >= 0 for k in counts)
              and j["retransmissions"] <= j["rto_expiries"] + j["fast_retransmissions"]
              and 0 < j["srtt_ms"] <= j["rto_ms"] <= 1000))' "$WORK/out"
fi
unfake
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
# --- spin (retained mode) on bad input ---------------------------------------------------------
expect_rc 2 "spin without a mesh" $TS spin --model
expect_rc 2 "spin with both --port and --model" $TS spin sphere:8 --model --port qemu
expect_rc 2 "spin of a .tri file (screen space, no mesh)" $TS spin "$WORK/s.tri" --model
err_has "  says it needs a mesh" "spin needs a mesh"
expect_rc 2 "spin --out is refused (--out-dir takes the frames)" $TS spin sphere:8 --model --out "$WORK/x.png"
expect_rc 2 "spin --frames 0" $TS spin sphere:8 --model --frames 0
expect_rc 2 "render --frames is refused" $TS render sphere:8 --model --frames 3
expect_rc 4 "spin --out-dir that cannot be created" $TS spin sphere:8 --model --out-dir /nonexistent/x
expect_rc 0 "spin --model --json, 3 frames" $TS spin sphere:16 --model --frames 3 --json
check "  one JSON object a frame with the issue's keys" python3 -c '
import json, sys
rows = [json.loads(l) for l in open(sys.argv[1], encoding="utf-8")]
keys = {"frame", "device_cycles", "cpu_instr", "rast_cycles", "link_bytes", "fb_crc", "max_err"}
sys.exit(not (len(rows) == 3 and all(keys <= set(r) for r in rows)
              and [r["frame"] for r in rows] == [0, 1, 2] and rows[0]["fb_crc"] != rows[1]["fb_crc"]))' "$WORK/out"
expect_rc 0 "spin --model --out-dir: a PNG a frame and a contact sheet" $TS spin sphere:16 --model \
    --frames 2 --width 64 --height 48 --out-dir "$WORK/spin"
check "  frame-000.png, frame-001.png, contact.png" \
    test -s "$WORK/spin/frame-000.png" -a -s "$WORK/spin/frame-001.png" -a -s "$WORK/spin/contact.png"
expect_rc 0 "render --model of a mesh streams by default; --retained keeps it" $TS render sphere:16 --model --json
check "  \"mode\": \"immediate\"" grep -q '"mode": "immediate"' "$WORK/out"
expect_rc 0 "  --retained" $TS render sphere:16 --model --json --retained
check "  \"mode\": \"retained\"" grep -q '"mode": "retained"' "$WORK/out"
expect_rc 2 "  --retained is refused by ref" $TS ref sphere:16 --out "$WORK/x.png" --retained
finish
