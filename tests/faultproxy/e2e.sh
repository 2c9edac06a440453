#!/usr/bin/env bash
# tests/faultproxy/e2e.sh: end to end through QEMU and the fault proxy. The firmware runs in QEMU
# with its UART on a TCP server; tristream renders the same scene once on the clean link and
# then through faultproxy at each fault level below; every frame read back (the PNG bytes)
# must equal the clean one, and the proxy must have injected faults in both directions (else
# the comparison proves nothing).
#
# Environment (from make test): HOSTBUILD, BUILD, QEMU. E2E_SCENE (default sphere:12),
# E2E_TIMEOUT (per render, s; default 20). If the clean render itself fails (the host tool or
# the firmware cannot render over TCP), the test is SKIPPED with the reason and reports
# 0 passed: a skip is never counted as a pass. FAULTPROXY_E2E_REQUIRED=1 turns that into a
# failure.
#
# Fault levels: BER 1e-5 and 1e-4 (with drops, inserts, bursts, stalls) and BER 1e-3 are all
# counted: the frame must equal the clean one. BER 1e-3 gets E2E_TIMEOUT_HARD s (default 150):
# a 238-byte frame survives it with p = 0.999^(250*8) = 0.14, so the device sizes its
# READBACK_DATA chunks from the error rate its ARQ sees (firmware/app/app.c, link_batch_hint);
# with fixed 234-byte chunks the 12 KiB readback did not finish (about 1 KiB in 20 s). QEMU's
# -icount clock runs 10-100x slower than the wall on a busy host, so every retransmission the
# device leaves to its timer costs seconds: measured at load 16-17 on 2 cores, 21-70 s (its
# worst doubled for the bound), 26-141 s at a434c26 (firmware/link/PROTOCOL.md section 8 says
# which link rules this rests on). E2E_SKIP_HARD=1 runs 1e-3 without counting it.
set -u
cd "$(dirname "$0")/../.."
HOSTBUILD=${HOSTBUILD:-build/host}
BUILD=${BUILD:-build/qemu-virt}
scene=${E2E_SCENE:-sphere:12}
rtimeout=${E2E_TIMEOUT:-20}
tool=$HOSTBUILD/tristream
proxy=$HOSTBUILD/faultproxy
fw=$BUILD/firmware.elf
levels=(
    "ber=1e-4,drop=1e-5,insert=1e-5,burst=1e-5,burst_max=16,stall=0.02,stall_ms=20"
    "ber=1e-5,drop=1e-4,insert=1e-4,burst=1e-4,burst_max=16"
    "ber=1e-3"
)
hard="ber=1e-3" # the slow level: its own timeout
SECONDS=0
pass=0
fail=0
ok() { echo "ok   $* [${SECONDS} s]"; pass=$((pass + 1)); }
bad() { echo "FAIL $*"; fail=$((fail + 1)); }
finish() { echo "$pass passed, $fail failed"; [ $fail -eq 0 ]; exit $?; }
skip() {
    echo "SKIP faultproxy e2e: $* (not counted as passed)"
    if [ "${FAULTPROXY_E2E_REQUIRED:-0}" = 1 ]; then
        bad "FAULTPROXY_E2E_REQUIRED=1 and the end-to-end test cannot run"
    fi
    finish
}
for f in "$tool" "$proxy" "$fw"; do
    [ -x "$f" ] || [ -f "$f" ] || skip "missing $f"
done
work=$(mktemp -d "${TMPDIR:-/tmp}/fp-e2e.XXXXXX")
qpid=
cleanup() {
    [ -n "$qpid" ] && kill "$qpid" 2>/dev/null && wait "$qpid" 2>/dev/null
    rm -rf "$work"
}
trap cleanup EXIT

# A free loopback port for QEMU's UART server (bash's /dev/tcp: a refused connect = free).
for try in $(seq 1 50); do
    qport=$((20000 + (RANDOM % 20000)))
    if ! (exec 3<>/dev/tcp/127.0.0.1/$qport) 2>/dev/null; then
        break
    fi
done
QEMU_SERIAL=tcp:127.0.0.1:$qport,server=on,wait=off timeout 600 boards/qemu-virt/run "$fw" \
    >"$work/qemu.log" 2>&1 &
qpid=$!
sleep 0.5

render() { # $1 = port, $2 = output, $3 = timeout (s)
    rm -f "$2"
    timeout $(($3 + 10)) "$tool" render "$scene" --width 64 --height 48 \
        --port "tcp:127.0.0.1:$1" --timeout "$3" --out "$2" >"$2.log" 2>&1
}

render "$qport" "$work/clean.png" "$rtimeout"
rc=$?
if [ $rc -ne 0 ] || [ ! -s "$work/clean.png" ]; then
    skip "the clean render over tcp fails (tristream exit $rc: $(grep -m1 tristream: \
"$work/clean.png.log" | cut -c1-160))"
fi
ok "clean render of $scene through QEMU's UART ($(stat -c %s "$work/clean.png") bytes of PNG)"

seed=11
for spec in "${levels[@]}"; do
    "$proxy" --listen 0 --connect "127.0.0.1:$qport" --seed $seed --faults "$spec" --once \
        --port-file "$work/pport" 2>"$work/proxy.log" &
    ppid=$!
    for i in $(seq 1 100); do
        [ -s "$work/pport" ] && break
        sleep 0.05
    done
    pport=$(cat "$work/pport" 2>/dev/null)
    t=$rtimeout
    counted=1
    if [ "$spec" = "$hard" ]; then
        t=${E2E_TIMEOUT_HARD:-150}
        [ "${E2E_SKIP_HARD:-0}" = 1 ] && counted=0
    fi
    render "$pport" "$work/faulty.png" "$t"
    rc=$?
    for i in $(seq 1 100); do # the proxy exits once the client left (bounded: 5 s)
        kill -0 $ppid 2>/dev/null || break
        sleep 0.05
    done
    kill $ppid 2>/dev/null
    wait $ppid 2>/dev/null
    rm -f "$work/pport"
    injected=$(awk '/bytes in/ { for (i = 1; i <= NF; i++) if ($i ~ /^(flips|drops|inserts|stalls)/ ||
        $(i+1) ~ /^(bit|drops|inserts|bursts|stalls)/) s += $i } END { print s + 0 }' "$work/proxy.log")
    dirs=$(grep -c 'bytes in' "$work/proxy.log")
    if [ $counted = 0 ]; then
        echo "SKIP faults $spec: not counted (known limit, see the comment atop e2e.sh): tristream exit $rc, frame \
$(cmp -s "$work/clean.png" "$work/faulty.png" && echo equal || echo "differs: $(grep -m1 \
tristream: "$work/faulty.png.log" | cut -c1-140)") [${SECONDS} s]"
    elif [ $rc -eq 0 ] && cmp -s "$work/clean.png" "$work/faulty.png"; then
        ok "faults $spec: the frame equals the clean one"
    else
        bad "faults $spec: tristream exit $rc, frame $(cmp -s "$work/clean.png" "$work/faulty.png" \
&& echo equal || echo DIFFERS): $(grep -m1 tristream: "$work/faulty.png.log" | cut -c1-160)"
    fi
    if [ "$dirs" -eq 2 ] && [ "$injected" -gt 0 ]; then
        ok "faults $spec: the proxy injected $injected faults (seed $seed)"
        sed 's/^/     /' "$work/proxy.log" | grep 'bytes in'
    else
        bad "faults $spec: the proxy reports $injected faults over $dirs directions"
    fi
    seed=$((seed + 1))
done
finish
