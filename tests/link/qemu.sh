#!/usr/bin/env bash
# tests/link/qemu.sh - the firmware image boots under QEMU and speaks TRILINK on its UART:
# tests/link/fw_talk checks ANNOUNCE, the handshake (with the rasterizer ID/VERSION read at
# boot), STATUS, a frame equal to the host model's, READBACK and a repeated END_FRAME.
# QEMU waits for the connection (server=on,wait=on), so ANNOUNCE at boot is seen; every wait is
# bounded (timeout here, FW_TALK_TIMEOUT_S inside fw_talk).
set -u
BUILD=${BUILD:-build/qemu-virt}
HOSTBUILD=${HOSTBUILD:-build/host}
FW=$BUILD/firmware.elf
port=$(( 20000 + ($$ % 20000) ))
for try in 1 2 3 4 5; do
    (exec 3<>/dev/tcp/127.0.0.1/$port) 2>/dev/null || break
    port=$((port + 1))
done
log=$(mktemp)
QEMU_SERIAL="tcp:127.0.0.1:$port,server=on,wait=on" timeout 120 boards/qemu-virt/run "$FW" \
    >"$log" 2>&1 &
qpid=$!
FW_TALK_TIMEOUT_S=90 timeout 100 "$HOSTBUILD/fw_talk" "$port"
rc=$?
kill "$qpid" 2>/dev/null
wait "$qpid" 2>/dev/null
if [ $rc -ne 0 ]; then
    echo "# QEMU output:"; sed 's/^/#   /' "$log" | head -20
fi
rm -f "$log"
exit $rc
