#!/usr/bin/env bash
# tests/link/idle-cpu.sh - an idle firmware sleeps (wfi, hal/idle.h) instead of spinning, and its
# timers still fire while it sleeps. Boots the firmware in QEMU with nobody on the UART (as an
# idle `make run`) and measures the CPU time QEMU uses (utime + stime of /proc/PID/stat) over a
# wall interval. Bound: a quarter of the interval. CPU time, not wall time: a loaded machine
# gives a spinning QEMU less CPU, never an idle one more, so load cannot make this fail (it can
# only hide a spin). Measured: the spinning firmware used 4.7 s of CPU in 10 s on a shared
# machine (10 s on an idle one), the sleeping one 0.00-0.01 s. The UART log must hold the
# ANNOUNCEs of the 500 ms timer (>= 3 frames in the interval, about 8 expected), which only a
# timer interrupt or the UART can wake it for.
set -u
BUILD=${BUILD:-build/qemu-virt}
FW=$BUILD/firmware.elf
SECONDS_IDLE=${IDLE_SECONDS:-3}
pass=0 fail=0 n=0
report() { n=$((n + 1)); if [ "$1" = 0 ]; then pass=$((pass + 1)); echo "ok $n - $2"; else fail=$((fail + 1)); echo "FAIL $n - $2"; fi; }
log=$(mktemp)
QEMU_SERIAL="file:$log" timeout 60 boards/qemu-virt/run "$FW" >/dev/null 2>&1 &
qpid=$!
sleep 1
# timeout execs QEMU's runner, which execs QEMU: the QEMU is timeout's child
pid=$(pgrep -P "$qpid" | head -1)
pid=${pid:-$qpid}
tck=$(getconf CLK_TCK)
cpu() { awk '{print $14 + $15}' "/proc/$pid/stat" 2>/dev/null || echo -1; }
a=$(cpu)
sleep "$SECONDS_IDLE"
b=$(cpu)
kill "$qpid" 2>/dev/null
wait "$qpid" 2>/dev/null
used=$((b - a))
[ "$a" -ge 0 ] && [ "$b" -ge 0 ] && [ $((used * 4)) -le $((SECONDS_IDLE * tck)) ]
report $? "idle QEMU used $used/$tck s of CPU in $SECONDS_IDLE s (bound: a quarter)"
zeros=$(od -An -v -tx1 "$log" | tr -s ' ' '\n' | grep -c '^00$')
[ "$zeros" -ge 6 ]
report $? "the firmware kept announcing while idle ($zeros frame delimiters in the UART log)"
rm -f "$log"
echo "$pass passed, $fail failed"
exit $((fail > 125 ? 125 : fail))
