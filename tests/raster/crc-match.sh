#!/bin/bash
# tests/raster/crc-match.sh: the fixed vertex-coloured scene gives the same framebuffer CRC-32C
# from the host model (rast_scene_host) and from QEMU (test_rast_target, trap-and-emulate), in
# every traversal mode. Needs HOSTBUILD and BUILD (set by `make test`).
set -u
pass=0 fail=0
check() { if [ "$1" = 0 ]; then pass=$((pass + 1)); echo "ok - $2"; else fail=$((fail + 1)); echo "FAIL - $2"; fi; }

host=$("$HOSTBUILD/rast_scene_host" | grep '^scene ') ; check $? "host model scene ran"
qemu=$(tests/run-qemu "$BUILD/tests/test_rast_target.elf" 2>/dev/null | tr -d '\r' | grep '^scene ')
check $? "QEMU scene ran"
echo "# host: $(echo $host)"
echo "# qemu: $(echo $qemu)"
[ "$(echo "$host" | wc -l)" = 3 ] ; check $? "host printed 3 modes"
[ -n "$host" ] && [ "$host" = "$qemu" ] ; check $? "same CRC from the host model and from QEMU"
echo "$pass passed, $fail failed"
[ "$fail" = 0 ]
