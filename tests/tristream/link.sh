#!/usr/bin/env bash
# tests/tristream/link.sh - the link as users meet it (issue 16): `--port qemu` takes its QEMU
# child down with it (SIGINT, SIGTERM, SIGKILL of tristream); a device that talks but makes no
# progress ends a render at --timeout with its own exit code (fakedev ackall / idleack).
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
finish
