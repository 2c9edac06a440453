#!/bin/sh
# tests/vertex/crc-match.sh: the vertex stage emits the same records, bit for bit, on the host
# build (vertex_crc_host) and on rv32 under QEMU (test_vertex_target), for every view of
# tests/vertex/scenes.c (front, turned, close, cut by the near plane, the eye inside): its
# integer arithmetic is the same on both. Needs HOSTBUILD and BUILD (set by `make test`).
set -u
pass=0 fail=0
check() {
    if [ "$1" = 0 ]; then pass=$((pass + 1)); echo "ok - $2"
    else fail=$((fail + 1)); echo "FAIL - $2"; fi
}

host=$("$HOSTBUILD/vertex_crc_host" | grep '^crc ') ; check $? "host scenes ran"
qemu=$(tests/run-qemu "$BUILD/tests/test_vertex_target.elf" 2>/dev/null | tr -d '\r' | grep '^crc ')
check $? "QEMU scenes ran"
n=$(printf '%s\n' "$host" | grep -c '^crc [a-z-]* [0-9a-f]\{8\} ')
[ "$n" = 5 ] ; check $? "host drew 5 views ($n)"
e=$(printf '%s\n' "$host" | awk '$5 > 0' | wc -l)
[ "$e" = 5 ] ; check $? "every view emits triangles ($e)"
c=$(printf '%s\n' "$host" | awk '$9 > 0' | wc -l)
[ "$c" -ge 3 ] ; check $? "at least 3 views clip triangles ($c)"
tmp=${TMPDIR:-/tmp}/vertex-crc.$$
printf '%s\n' "$qemu" >"$tmp"
diffs=$(printf '%s\n' "$host" | diff - "$tmp" | grep -c '^[<>]')
rm -f "$tmp"
[ "$diffs" = 0 ] ; check $? "host and QEMU records identical ($diffs differing lines)"
echo "$pass passed, $fail failed"
[ "$fail" = 0 ]
