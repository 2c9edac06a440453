#!/usr/bin/env bash
# tests/foundation/test-scripts.sh: the foundation's end-to-end checks, with real QEMU runs.
#
# - the retired-instruction count of a fixed workload is identical on two runs;
# - the UART answers input that arrives through the RX interrupt;
# - an unclaimed access prints mcause/mepc/mtval and exits with 0x7f;
# - `make BOARD=nonsense` stops with one line naming the known boards;
# - `make help` lists every public target; `make run` on stdio prints its banner;
# - the test runner itself fails on a failing program (so `make test` can fail).
set -u
cd "$(dirname "$0")/../.."
B=${BUILD:-build/qemu-virt}
run=boards/qemu-virt/run
pass=0 fail=0
check() { if [ "$1" = 0 ]; then echo "ok - $2"; pass=$((pass + 1)); else echo "FAIL - $2"; fail=$((fail + 1)); fi; }

a=$(timeout 60 $run "$B/tests/test_instret.elf" </dev/null 2>&1 | grep -a 'workload instret=' | tr -d '\r')
b=$(timeout 60 $run "$B/tests/test_instret.elf" </dev/null 2>&1 | grep -a 'workload instret=' | tr -d '\r')
[ -n "$a" ] && [ "$a" = "$b" ]; check $? "instruction count identical on two runs ($a / $b)"

out=$( (sleep 1; printf 'hello board\r'; sleep 0.3; printf 'quit\r') | timeout 60 $run "$B/tests/uart_echo.elf" 2>&1 | tr -d '\r')
echo "$out" | grep -q '^echo: hello board$'; check $? "the UART echoes a line received by interrupt"
echo "$out" | grep -q 'rx overflows 0, rx errors 0'; check $? "no RX overflow or line error"

out=$(timeout 60 $run "$B/tests/fault_report.elf" </dev/null 2>&1); rc=$?
out=$(echo "$out" | tr -d '\r')
[ $rc -eq 127 ]; check $? "an unclaimed access ends the program with exit code 0x7f (got $rc)"
echo "$out" | grep -qE '^FAULT mcause=5 mepc=0x800[0-9a-f]{5} mtval=0x0a200000$'
check $? "the fault report names mcause, mepc and mtval"

# MAKEFLAGS= : under `make -jN test` the nested make would add a jobserver warning line
out=$(MAKEFLAGS= make --no-print-directory BOARD=nonsense 2>&1); rc=$?
[ $rc -ne 0 ] && [ "$(echo "$out" | wc -l)" -eq 1 ] && echo "$out" | grep -q "Unknown BOARD 'nonsense'.*qemu-virt"
check $? "make BOARD=nonsense: one line naming the known boards, non-zero exit"

# `make help` names every .PHONY target of the Makefile and the fragments, but these internal
# ones (and itself); `make run` on stdio says the UART is binary and how to reach it over TCP.
internal="help fuzz-bins bench-check-ready"
help=$(MAKEFLAGS= make --no-print-directory help 2>&1)
missing=
for t in $(MAKEFLAGS= make -qp help 2>/dev/null | sed -n 's/^\.PHONY: //p'); do
    case " $internal " in *" $t "*) continue ;; esac
    echo "$help" | grep -qE "^  (.*;  )?$t( |:)" || missing="$missing $t"
done
[ -z "$missing" ]; check $? "make help names every public target (missing:${missing:- none})"
out=$(MAKEFLAGS= timeout 5 make --no-print-directory O="${O:-build}" BOARD=qemu-virt run \
      </dev/null 2>&1 >/dev/null)
echo "$out" | grep -q "QEMU_SERIAL=tcp:127.0.0.1:"
check $? "make run on stdio prints a banner pointing at QEMU_SERIAL=tcp:..."

tmp=$(mktemp -d)
printf 'echo "3 passed, 1 failed"; exit 1\n' >"$tmp/bad.sh"
printf 'echo "2 passed, 0 failed"\n' >"$tmp/good.sh"
printf 'exit 3\n' >"$tmp/silent.sh"
out=$(O=$tmp TEST_FILTER= tests/run-tests.sh "script:$tmp/good.sh" "script:$tmp/bad.sh" "script:$tmp/silent.sh"); rc=$?
[ $rc -ne 0 ] && echo "$out" | tail -n 1 | grep -qx '5 passed, 2 failed'
check $? "the runner sums counts and fails on a failing program"
rm -rf "$tmp"

echo "$pass passed, $fail failed"
[ $fail -eq 0 ]
