#!/bin/sh
# tests/shade/crc-match.sh: every span kernel x BRDF gives the same output CRC-32C on the host
# build (shade_vectors_host) and on rv32 under QEMU (test_shade_target): integer-only kernels
# are bit-identical across the two. Needs HOSTBUILD and BUILD (set by `make test`).
set -u
pass=0 fail=0
check() { if [ "$1" = 0 ]; then pass=$((pass + 1)); echo "ok - $2"; else fail=$((fail + 1)); echo "FAIL - $2"; fi; }

host=$("$HOSTBUILD/shade_vectors_host" | grep '^crc ') ; check $? "host vectors ran"
qemu=$(tests/run-qemu "$BUILD/tests/test_shade_target.elf" 2>/dev/null | tr -d '\r' | grep '^crc ')
check $? "QEMU vectors ran"
n=$(echo "$host" | wc -l)
[ "$n" = 40 ] ; check $? "host printed 40 kernel x BRDF CRCs ($n)"
diffs=$(printf '%s\n' "$host" | diff - "$(printf '%s\n' "$qemu" >/tmp/shade-crc-qemu.$$; echo /tmp/shade-crc-qemu.$$)" | grep -c '^[<>]')
rm -f /tmp/shade-crc-qemu.$$
[ "$diffs" = 0 ] ; check $? "host and QEMU CRCs identical ($diffs differing lines)"
echo "$pass passed, $fail failed"
[ "$fail" = 0 ]
