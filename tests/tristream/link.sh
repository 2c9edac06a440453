#!/usr/bin/env bash
# tests/tristream/link.sh - the link as users meet it (issue 16): `--port qemu` takes its QEMU
# child down with it (SIGINT, SIGTERM, SIGKILL of tristream); a device that talks but makes no
# progress ends a render at --timeout with its own exit code (fakedev ackall / idleack); a
# firmware whose QEMU is stopped 150 ms in every 400 ms (SIGSTOP/SIGCONT) still delivers the
# exact frame, with retransmitted frames <= 5 % of the frames sent over a pty, 10 % over TCP
# (see that section; counts, not seconds: they
# hold on a busy machine; issue 16 measured 3038 of 3305 over a pty before the fix); unstalled
# beside two CPU hogs, nothing resent before the device's first ack, and resent <= 1 % over a
# pty (5 % over TCP, see that section); a QEMU
# killed mid-frame and restarted on its TCP port: the render reopens the port, replays the
# frame and delivers it exactly (RECONNECT_RUNS times, default 2), one message per event; not
# restarted: exit 5 once --timeout is up.
set -u
. "$(dirname "$0")/lib.sh"
BUILD=${BUILD:-build/qemu-virt}
FW=$BUILD/firmware.elf
if [ ! -f "$FW" ]; then
    echo "# $FW does not exist: nothing to test"
    finish
fi
gone() { # pid: 0 once the process no longer exists (a zombie counts as gone), within 5 s
    local i st; for i in $(seq 50); do
        st=$(ps -o stat= -p "$1" 2>/dev/null) || return 0
        case $st in Z*) return 0 ;; esac
        sleep 0.1
    done; return 1
}

# --- --port qemu: the QEMU child dies with tristream -----------------------------------------------
set -m # job control: background jobs do not start with SIGINT ignored
for sig in INT TERM KILL; do
    $TS render sphere:64 --width 160 --height 120 --port qemu --firmware "$FW" -v --timeout 30 \
        >/dev/null 2>"$WORK/q.err" &
    TPID=$!
    for i in $(seq 100); do grep -q "link up" "$WORK/q.err" && break; sleep 0.1; done
    QPID=$(pgrep -P "$TPID" | head -1)
    check "--port qemu started its QEMU child (pid ${QPID:-none}) and shook hands" \
        test -n "$QPID" -a -n "$(grep 'link up' "$WORK/q.err")"
    kill -$sig "$TPID"
    wait "$TPID" 2>/dev/null
    if [ -n "$QPID" ]; then
        check "  kill -$sig of tristream: its QEMU child is gone within 5 s" gone "$QPID"
        kill -KILL "$QPID" 2>/dev/null
    fi
done
set +m

# --- a device that talks but makes no progress -------------------------------------------------
# Each wait without progress is bounded by --timeout 3 (the handshake takes one more bound at
# most); the exit code is 6 (device), not 5 (link: nothing valid from the device).
for mode in ackall idleack; do
    coproc FAKEDEV_PROC { FAKEDEV_SECONDS=30 exec "$FAKEDEV" tcp $mode; }
    FAKE_PID=$FAKEDEV_PROC_PID
    read -r -t 5 FAKE <&"${FAKEDEV_PROC[0]}"
    t0=$SECONDS
    expect_rc 6 "render against a device that is $mode" \
        timeout 30 $TS render sphere:8 --port tcp:127.0.0.1:$FAKE --out "$WORK/x.png" --timeout 3
    elapsed=$((SECONDS - t0))
    err_has "  says the frame makes no progress" "answers but the frame makes no progress"
    check "  gives up within the bound ($elapsed s <= 8 s)" test $elapsed -le 8
    case $mode in
        ackall) err_has "  says END_FRAME was acked and no result came" "no FRAME_RESULT came" ;;
        idleack) err_has "  says nothing sent was acked" "nothing sent was acked" ;;
    esac
    kill $FAKE_PID 2>/dev/null; wait $FAKE_PID 2>/dev/null
done

# --- a stalling device --------------------------------------------------------------------------
json_field() { sed -nE "s/.*\"$1\": \"?([^\",}]*)\"?.*/\1/p" "$2"; }
SCENE=sphere:48
SIZE="--width 48 --height 32"
expect_rc 0 "render $SCENE --model (the reference CRC)" $TS render $SCENE $SIZE --model --json
want=$(json_field fb_crc "$WORK/out")
start_qemu() { # serial: boots the firmware like `make run`; sets QPID
    QEMU_SERIAL=$1 boards/qemu-virt/run "$FW" >"$WORK/qemu.log" 2>&1 &
    QPID=$!
}
pick_port() { # sets P to a free local TCP port (bound by fakedev's listener for a moment)
    coproc FP { FAKEDEV_SECONDS=1 exec "$FAKEDEV" tcp close; }
    read -r -t 5 P <&"${FP[0]}"; kill $FP_PID 2>/dev/null; wait $FP_PID 2>/dev/null
}
boot_tcp() { # boots QEMU with its UART on tcp:127.0.0.1:$P and waits until it listens
    local i; start_qemu "tcp:127.0.0.1:$P,server=on,wait=off"
    for i in $(seq 50); do (exec 3<>/dev/tcp/127.0.0.1/$P) 2>/dev/null && return 0; sleep 0.1; done
}
render_bg() { # timeout_s: a render over tcp:$P in the background (TPID), once the link is up
    timeout 120 $TS render $SCENE $SIZE --port tcp:127.0.0.1:$P --json -v --timeout "$1" \
        >"$WORK/rc.json" 2>"$WORK/rc.err" &
    TPID=$!
    local i; for i in $(seq 100); do grep -q "link up" "$WORK/rc.err" && break; sleep 0.1; done
}
stall_loop() { # pid: stop it 150 ms in every 400 ms until it is gone
    while kill -STOP "$1" 2>/dev/null; do sleep 0.15; kill -CONT "$1" 2>/dev/null; sleep 0.25; done
}
boot_line() { # tcp|pty: boots QEMU on that line; sets QPID and PORT
    if [ "$1" = tcp ]; then
        pick_port
        boot_tcp
        PORT=tcp:127.0.0.1:$P
    else
        start_qemu pty
        for i in $(seq 50); do
            PTY=$(sed -nE 's/.*char device redirected to (\/dev\/pts\/[0-9]+).*/\1/p' "$WORK/qemu.log")
            [ -n "$PTY" ] && break; sleep 0.1
        done
        PORT=serial:$PTY
    fi
}
link_counts() { # sets sent and retx from the last render's "link: ..." line
    sent=$(sed -nE 's/.*link: ([0-9]+) frames sent.*/\1/p' "$WORK/err")
    retx=$(sed -nE 's/.*link: .* ([0-9]+) retransmitted.*/\1/p' "$WORK/err")
}
for line in tcp pty; do
    boot_line $line
    stall_loop "$QPID" &
    SPID=$!
    t0=$SECONDS
    expect_rc 0 "render $SCENE over $line, QEMU stopped 150 ms in every 400 ms" \
        timeout 120 $TS render $SCENE $SIZE --port $PORT --json -v --timeout 30
    elapsed=$((SECONDS - t0))
    kill $SPID 2>/dev/null; wait $SPID 2>/dev/null
    kill -CONT "$QPID" 2>/dev/null; kill "$QPID" 2>/dev/null; wait "$QPID" 2>/dev/null
    crc=$(json_field fb_crc "$WORK/out")
    check "  bit-identical: framebuffer CRC $crc equals the model's $want" test "$crc" = "$want"
    link_counts
    # Issue 16's goal is 5 %; over TCP it is not met reliably (5 of 90 in one CI run, 3-5 of ~90
    # usually): QEMU's TCP chardev runs with Nagle's algorithm, the RTT is ~50 ms against ~8 ms
    # over a pty, and about one stall in two then ends in a spurious RTO. So TCP is held at 10 %
    # (a regression bound) until the runner's chardev sends without delay (nodelay: tried, it
    # speeds the link ~10x and needs the timing-based tests reworked); the pty at the goal.
    pct=5; [ $line = tcp ] && pct=10
    check "  retransmitted ${retx:-?} of ${sent:-?} frames sent (<= $pct %), in $elapsed s" \
        test -n "$sent" -a -n "$retx" -a "$((${retx:-1} * 100))" -le "$((${sent:-0} * pct))"
done

# --- unstalled on a busy host: two CPU hogs (one per core of a 2-core CI machine) for this part
# only, so QEMU shares its core whatever else runs. A device on a starved host answers a session's
# first data frame late (250-450 ms at load 11-13, where the former 88 ms initial RTO resent an
# early frame in every render): nothing may be resent before the device's first ack
# (firmware/link/link.c, rto_initial). Two to ten hogs on an otherwise idle machine do not
# delay the first answer that much, so this check guards against gross regressions only;
# test_endpoint's "first data frame answered after 450 ms" checks the timer exactly. Resent frames <= 1 % of those sent is the goal (issue 16) and holds over the pty
# (0 of ~94 in every run measured). Over TCP it does not yet: QEMU's socket chardev runs with
# Nagle, which puts SRTT near 50 ms (7-10 ms over the pty), and a QEMU descheduled for longer
# than SRTT + 4 RTTVAR mid-render takes a spurious RTO, 0-3 of 85 frames per render with two
# hogs; so TCP is held to 5 % here (4 of 85), which a regression of the timer still fails.
hogs=""
for i in 1 2; do timeout 300 sh -c 'while :; do :; done' & hogs="$hogs $!"; done
no_early_resend() { # 1 if the -v -v log shows a frame resent (RETX) before the device's first ack
    awk '/ rx / && / ack [1-9]/ { exit 0 }
         / tx / { for (i = 1; i < NF; i++) if ($i == "flags" && $(i + 1) ~ /^0x[2367abef]/) exit 1 }' \
        "$WORK/err"
}
for line in tcp pty; do
    boot_line $line
    t0=$SECONDS
    expect_rc 0 "render $SCENE over $line, unstalled, two CPU hogs beside QEMU" \
        timeout 120 $TS render $SCENE $SIZE --port $PORT --json -v -v --timeout 30
    elapsed=$((SECONDS - t0))
    kill "$QPID" 2>/dev/null; wait "$QPID" 2>/dev/null
    crc=$(json_field fb_crc "$WORK/out")
    check "  bit-identical: framebuffer CRC $crc equals the model's $want" test "$crc" = "$want"
    check "  no frame resent before the device's first ack (the initial RTO)" \
        no_early_resend
    link_counts
    pct=1; [ $line = tcp ] && pct=5
    check "  retransmitted ${retx:-?} of ${sent:-?} frames sent (<= $pct %), in $elapsed s" \
        test -n "$sent" -a -n "$retx" -a "$((${retx:-1} * 100))" -le "$((${sent:-0} * pct))"
done
kill $hogs 2>/dev/null; wait $hogs 2>/dev/null

# --- the connection drops: QEMU killed and restarted on the same port --------------------------
SCENE=sphere:64
expect_rc 0 "render $SCENE --model (the reference CRC)" $TS render $SCENE $SIZE --model --json
want=$(json_field fb_crc "$WORK/out")
pick_port
for run in $(seq "${RECONNECT_RUNS:-2}"); do
    boot_tcp
    render_bg 20
    sleep 0.5
    kill -KILL "$QPID"; wait "$QPID" 2>/dev/null
    sleep 0.5
    start_qemu "tcp:127.0.0.1:$P,server=on,wait=off"
    wait $TPID; rc=$?
    check "run $run: QEMU killed mid-frame and restarted: the render completes (exit $rc)" test $rc = 0
    crc=$(json_field fb_crc "$WORK/rc.json")
    check "  nothing lost or doubled: framebuffer CRC $crc equals the model's $want" test "$crc" = "$want"
    lost=$(grep -c "closed the connection" "$WORK/rc.err"); back=$(grep -c "reopened after" "$WORK/rc.err")
    check "  one message for the loss ($lost), one for the reopened port ($back)" test "$lost" = 1 -a "$back" = 1
    kill "$QPID" 2>/dev/null; wait "$QPID" 2>/dev/null
done
boot_tcp
render_bg 3
kill -KILL "$QPID"; wait "$QPID" 2>/dev/null
t0=$SECONDS
wait $TPID; rc=$?
elapsed=$((SECONDS - t0))
check "QEMU killed and not restarted: exit 5 once --timeout 3 is up ($rc, after $elapsed s <= 8)" \
    test $rc = 5 -a $elapsed -ge 2 -a $elapsed -le 8
check "  says the port did not come back" grep -q "did not come back within 3 s" "$WORK/rc.err"
finish
