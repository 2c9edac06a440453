#!/bin/bash
# tests/raster/setup32.sh: setup's 32-bit fast paths give bit for bit the commands and planes of
# its 64-bit reference paths: rast_setup_dump (fast paths) and rast_setup_dump_wide
# (-DSETUP_WIDE_ONLY) must print the same CRC over 20000 random triangles (see setup_dump.c).
set -u
pass=0 fail=0
check() { if [ "$1" = 0 ]; then pass=$((pass + 1)); echo "ok - $2"; else fail=$((fail + 1)); echo "FAIL - $2"; fi; }

fast=$("$HOSTBUILD/rast_setup_dump") ; check $? "fast-path build ran"
wide=$("$HOSTBUILD/rast_setup_dump_wide") ; check $? "64-bit build ran"
echo "# fast: $fast"
echo "# wide: $wide"
n=$(echo "$fast" | awk '{print $2}')
[ "${n:-0}" -gt 10000 ] ; check $? "more than 10000 TRI commands compared ($n)"
[ -n "$fast" ] && [ "$fast" = "$wide" ] ; check $? "fast paths bit-identical to the 64-bit paths"
echo "$pass passed, $fail failed"
[ "$fail" = 0 ]
