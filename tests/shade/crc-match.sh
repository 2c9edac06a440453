#!/bin/sh
# tests/shade/crc-match.sh: every span kernel x BRDF gives the same output CRC-32C on the host
# build (shade_vectors_host) and on rv32 under QEMU (test_shade_target), and so does the
# framebuffer after lit triangles through shade_triangle() for every method: integer-only
# kernels are bit-identical across the two. Needs HOSTBUILD and BUILD (set by `make test`).
set -u
pass=0 fail=0
check() { if [ "$1" = 0 ]; then pass=$((pass + 1)); echo "ok - $2"; else fail=$((fail + 1)); echo "FAIL - $2"; fi; }

host=$("$HOSTBUILD/shade_vectors_host" | grep -E '^(crc|tri) ') ; check $? "host vectors ran"
qemu=$(tests/run-qemu "$BUILD/tests/test_shade_target.elf" 2>/dev/null | tr -d '\r' | grep -E '^(crc|tri) ')
check $? "QEMU vectors ran"
n=$(echo "$host" | grep -c '^crc ')
[ "$n" = 48 ] ; check $? "host printed 48 kernel x BRDF CRCs ($n)"
n=$(echo "$host" | grep -c '^tri ')
[ "$n" = 18 ] ; check $? "host printed 18 method x BRDF framebuffer CRCs ($n)"
z=$(echo "$host" | grep -c ' 00000000$')
[ "$z" = 0 ] ; check $? "no vector failed to run on the host ($z zero CRCs)"
diffs=$(printf '%s\n' "$host" | diff - "$(printf '%s\n' "$qemu" >/tmp/shade-crc-qemu.$$; echo /tmp/shade-crc-qemu.$$)" | grep -c '^[<>]')
rm -f /tmp/shade-crc-qemu.$$
[ "$diffs" = 0 ] ; check $? "host and QEMU CRCs identical ($diffs differing lines)"
echo "$pass passed, $fail failed"
[ "$fail" = 0 ]
