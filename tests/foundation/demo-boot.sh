#!/usr/bin/env bash
# tests/foundation/demo-boot.sh ELF: the interim `make demo`: boots the UART echo image in QEMU,
# talks to it over its UART, and shows the conversation.
set -eu
elf=$1
echo "Booting $elf in QEMU (qemu-system-riscv32 virt, -icount shift=0) and talking to its UART:"
(sleep 1; printf 'hello from the host\r'; sleep 0.3; printf 'quit\r') |
    timeout 60 "$(dirname "$0")/../../boards/qemu-virt/run" "$elf" 2>&1 | tr -d '\r' | sed 's/^/  uart> /'
