#!/usr/bin/env bash
# tests/link/boot_id.sh - the firmware's boot id differs on every boot, under QEMU's -icount
# too (where the cycle counter at boot is the same every run; the id comes from the Goldfish
# RTC, hal/rtc.c). Boots the firmware three times (`tristream info --port qemu`, a fresh QEMU
# each time) and checks the three ids are non-zero and pairwise different.
set -u
BUILD=${BUILD:-build/qemu-virt}
HOSTBUILD=${HOSTBUILD:-build/host}
FW=$BUILD/firmware.elf
pass=0 fail=0 n=0
report() { n=$((n + 1)); if [ "$1" = 0 ]; then pass=$((pass + 1)); echo "ok $n - $2"; else fail=$((fail + 1)); echo "FAIL $n - $2"; fi; }
ids=()
for boot in 1 2 3; do
    out=$(timeout 60 "$HOSTBUILD/tristream" info --port qemu --firmware "$FW" --json --timeout 20)
    id=$(printf '%s' "$out" | sed -nE 's/.*"boot_id": "([0-9]+)".*/\1/p')
    [ -n "$id" ] && [ "$id" != 0 ]; report $? "boot $boot reports a non-zero boot id (${id:-none})"
    ids+=("${id:-x$boot}")
done
[ "${ids[0]}" != "${ids[1]}" ] && [ "${ids[1]}" != "${ids[2]}" ] && [ "${ids[0]}" != "${ids[2]}" ]
report $? "three boots, three different boot ids (${ids[*]})"
echo "$pass passed, $fail failed"
exit $((fail > 125 ? 125 : fail))
