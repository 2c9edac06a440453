#!/bin/sh
# tests/jtag/run.sh: the flash recipe end to end without a board, and the FPGA boards' CI.
#
# For each FPGA board, `make flash` runs its OpenOCD command line (tests/jtag/openocd-load) with
# only the adapter swapped: remote_bitbang to tests/jtag/jtag_model, which is the board's FPGA
# TAP (Xilinx BSCAN tunnel / ECP5 ER1-ER2) with a RISC-V Debug Module 0.13 over a RAM image.
# Checks:
#   - each loadable segment of the ELF is in the model's memory byte for byte, the core was
#     started at the ELF entry, and that image boots in a paused QEMU (then continued);
#   - a stuck RAM bit in the model makes verify fail, and the firmware is then not started;
#   - the boot check itself fails on a dump with one flipped bit (the check can fail);
#   - bad input: unknown board, a board without JTAG, no adapter, no target, no debug module;
#   - each board's openocd.cfg parses; each board's firmware links for its ISA, fits its
#     memory, and is integer only.
# Environment (from make): O BUILD HOSTBUILD CROSS QEMU NM. Output: one line per check, then
# "N passed, N failed".
set -u
cd "$(dirname "$0")/../.."
O=${O:-build}
BUILD=${BUILD:-$O/qemu-virt}
HOSTBUILD=${HOSTBUILD:-$O/host}
CROSS=${CROSS:-riscv64-unknown-elf-}
QEMU=${QEMU:-qemu-system-riscv32}
MODEL=$HOSTBUILD/jtag_model
BOOT_ELF=$BUILD/tests/jtag_boot.elf
BOARDS="arty-a7 ulx3s"
# The test image is built for qemu-virt, so the model's RAM sits where QEMU's does.
RAM_BASE=0x80000000
RAM_SIZE=0x400000
RESET_VECTOR=0x00000000 # the SoC boot ROM; the flash recipe must move the core to the entry

pass=0 fail=0
ok() { echo "ok - $*"; pass=$((pass + 1)); }
bad() { echo "FAIL - $*"; fail=$((fail + 1)); }
check() { # check COND-STATUS DESCRIPTION
    if [ "$1" -eq 0 ]; then ok "$2"; else bad "$2"; fi
}

tmp=$(mktemp -d "${TMPDIR:-/tmp}/jtag-test.XXXXXX")
model_pid=
cleanup() {
    [ -n "$model_pid" ] && kill "$model_pid" 2>/dev/null
    [ -n "${KEEP_TMP:-}" ] && { echo "kept $tmp"; return; }
    rm -rf "$tmp"
}
trap cleanup EXIT INT TERM

for f in "$MODEL" "$BOOT_ELF"; do
    [ -f "$f" ] || { bad "missing $f (build it with make test)"; echo "$pass passed, $fail failed"; exit 1; }
done

tap_of() { case $1 in arty-a7) echo xc7 ;; ulx3s) echo ecp5 ;; esac; }

# start_model NAME [model options]: the model listens on $tmp/NAME.sock; waits (bounded) for it.
# start_xvc NAME [model options]: the same as a Xilinx Virtual Cable; its port is in $tmp/NAME.port.
start_model() { model_session "$1" --socket sock "$@"; }
start_xvc() { model_session "$1" --xvc port "$@"; }
model_session() {
    m=$tmp/$1 how=$2 ext=$3; shift 4
    rm -f "$m.$ext"
    "$MODEL" "$how" "$m.$ext" --dump "$m.bin" --stats "$m.stats" --cfg-dump "$m.cfg" \
        --timeout 60 "$@" 2>"$m.model.err" &
    model_pid=$!
    i=0
    while [ ! -e "$m.$ext" ] && [ $i -lt 100 ]; do
        sleep 0.05; i=$((i + 1))
    done
    [ -e "$m.$ext" ]
}
wait_model() {
    [ -n "$model_pid" ] && wait "$model_pid"
    model_rc=$?
    model_pid=
    return $model_rc
}
stat_of() { sed -n "s/^$2=//p" "$tmp/$1.stats"; }

# flash_via_model NAME BOARD ELF: the same `make flash` a user runs, adapter swapped.
flash_via_model() {
    JTAG_MODEL_SOCKET=$tmp/$1.sock OPENOCD_TIMEOUT=60 ${MAKE:-make} -s --no-print-directory O="$O" BOARD="$2" \
        FLASH_ELF="$3" OPENOCD_ADAPTER=tests/jtag/remote_bitbang.cfg flash >"$tmp/$1.log" 2>&1
}

# flash_model NAME BOARD ELF MODEL-OPTIONS...: a model session with one `make flash`; sets rc.
flash_model() {
    n=$1 fb=$2 fe=$3; shift 3
    start_model "$n" "$@"
    flash_via_model "$n" "$fb" "$fe"
    rc=$?
    wait_model
}
# refused LOG MESSAGE: the last command ($rc) failed and LOG says MESSAGE.
refused() { [ "$rc" -ne 0 ] && grep -q "$2" "$1"; }
# make_refuses NAME MESSAGE MAKE-ARGS...: make fails and says MESSAGE; sets rc.
make_refuses() {
    n=$1 msg=$2; shift 2
    ${MAKE:-make} -s --no-print-directory O="$O" "$@" >"$tmp/$n.log" 2>&1
    rc=$?
    refused "$tmp/$n.log" "$msg"
}

# segments_match ELF DUMP [BASE]: every PT_LOAD with file bytes is at its physical address in
# DUMP, the model's RAM image starting at BASE (default RAM_BASE).
segments_match() {
    base=${3:-$RAM_BASE}
    ${CROSS}readelf -lW "$1" | awk '$1 == "LOAD" { print $2, $4, $5 }' | {
        n=0 bad=0
        while read -r off paddr filesz; do
            [ $((filesz)) -eq 0 ] && continue
            n=$((n + 1))
            dd if="$1" bs=1 skip=$((off)) count=$((filesz)) status=none >"$tmp/seg.want"
            dd if="$2" bs=1 skip=$((paddr - base)) count=$((filesz)) status=none >"$tmp/seg.got"
            cmp -s "$tmp/seg.want" "$tmp/seg.got" || { echo "  segment at $paddr differs"; bad=1; }
        done
        [ $n -gt 0 ] && [ $bad -eq 0 ]
    }
}

# boot_dump DUMP [PC [SECONDS]]: QEMU starts paused with DUMP in RAM (and the pc at PC, else
# through QEMU's own reset code to 0x80000000, as with -kernel), then the monitor continues it;
# the UART goes to $tmp/uart.log. Exit: the guest's (semihosting), 124 if still running after
# SECONDS.
# The firmware's boot id comes from the Goldfish RTC (hal/rtc.c); a fixed base on the virtual
# clock makes it the same on every boot, so two boots can be compared byte for byte.
PINNED_RTC="-rtc base=2020-01-01T00:00:00,clock=vm"
boot_dump() {
    set -- "$1" "${2:-}" "${3:-30}"
    printf 'cont\n' | timeout "$3" "$QEMU" -machine virt -m 128M -bios none -display none \
        -monitor stdio -serial "file:$tmp/uart.log" -S -icount shift=0,sleep=off $PINNED_RTC \
        -semihosting-config enable=on,target=native \
        -device "loader,file=$1,addr=$RAM_BASE,force-raw=on" \
        ${2:+-device "loader,addr=$2,cpu-num=0"} >/dev/null 2>"$tmp/qemu.err"
}

entry=$(${CROSS}readelf -h "$BOOT_ELF" | sed -n 's/^ *Entry point address: *//p')

for b in $BOARDS; do
    tap=$(tap_of "$b")
    # --- the flash recipe through the model ------------------------------------------------
    model="--tap $tap --ram $RAM_BASE:$RAM_SIZE --reset-vector $RESET_VECTOR"
    flash_model "$b" "$b" "$BOOT_ELF" $model
    check $rc "$b: make flash (OpenOCD over remote_bitbang, $tap TAP) loads, verifies, starts"
    [ $rc -eq 0 ] || sed 's/^/  | /' "$tmp/$b.log" | tail -n 15
    segments_match "$BOOT_ELF" "$tmp/$b.bin"
    check $? "$b: model memory equals the ELF's loadable segments"
    pc=$(stat_of "$b" resume_pc)
    [ "$(stat_of "$b" halted)" = 0 ] && [ $((pc)) -eq $((entry)) ]
    check $? "$b: the core was started at the ELF entry ($pc, want $entry)"
    boot_dump "$tmp/$b.bin" "$pc"
    rc=$?
    grep -q '^3 passed, 0 failed' "$tmp/uart.log" 2>/dev/null
    check $(( rc != 0 || $? != 0 )) "$b: the image loaded over JTAG boots in QEMU (exit $rc)"

    # --- a stuck bit: verify fails and the firmware is not started ---------------------------
    flash_model "$b-corrupt" "$b" "$BOOT_ELF" $model --corrupt $((RAM_BASE + 0x400))
    refused "$tmp/$b-corrupt.log" 'verify FAILED' && [ "$(stat_of "$b-corrupt" halted)" = 1 ]
    check $? "$b: a corrupted word fails verify (exit $rc), clear message, core left halted"

    # --- bad input ---------------------------------------------------------------------------
    rm -f "$tmp/none.sock"
    flash_via_model none "$b" "$BOOT_ELF"
    rc=$?
    refused "$tmp/none.log" 'no JTAG adapter'
    check $? "$b: no adapter: clear message, exit $rc"
    flash_model "$b-notap" "$b" "$BOOT_ELF" --tap none --ram "$RAM_BASE:$RAM_SIZE"
    refused "$tmp/$b-notap.log" 'no JTAG target'
    check $? "$b: no target on the chain: clear message, exit $rc"
    flash_model "$b-nodm" "$b" "$BOOT_ELF" $model --no-dm
    refused "$tmp/$b-nodm.log" 'no RISC-V debug module'
    check $? "$b: FPGA without the soft core: clear message, exit $rc"

    # --- the board's own configuration -------------------------------------------------------
    openocd -f "boards/$b/openocd.cfg" -c shutdown >"$tmp/parse.log" 2>&1
    check $? "$b: boards/$b/openocd.cfg parses (openocd -f ... -c shutdown)"
done

# --- the real firmware (qemu-virt build) through the model boots like the ELF itself --------
# One load of the real image (bitbang is slow: ~11 KiB/s on an idle machine, 3x slower loaded).
fw=$BUILD/firmware.elf
if [ -f "$fw" ]; then
    bytes=$(${CROSS}size "$fw" | awk 'NR == 2 { print $1 + $2 }')
    fw_entry=$(${CROSS}readelf -h "$fw" | sed -n 's/^ *Entry point address: *//p')
    if [ "$bytes" -gt $((128 * 1024)) ]; then
        ok "firmware.elf through the model # skip: $bytes bytes, ~$((bytes / 11000)) s over bitbang"
    else
        flash_model fw arty-a7 "$fw" --tap xc7 --ram "$RAM_BASE:$RAM_SIZE"
        [ $rc -eq 0 ] && segments_match "$fw" "$tmp/fw.bin" &&
            [ $(($(stat_of fw resume_pc))) -eq $((fw_entry)) ]
        check $? "firmware.elf ($bytes bytes) loads, verifies and is started at $fw_entry"
        # The firmware serves its link forever: compare 3 s of its UART output (fixed
        # instruction counts under -icount) booted from the dump and booted from the ELF, both
        # through QEMU's reset code and the same pinned RTC, so even its boot id (from the RTC
        # and mcycle) must agree.
        boot_dump "$tmp/fw.bin" "" 3
        mv "$tmp/uart.log" "$tmp/uart-jtag.log"
        timeout 3 "$QEMU" -machine virt -m 128M -bios none -display none -monitor none \
            -serial "file:$tmp/uart-elf.log" -icount shift=0,sleep=off $PINNED_RTC \
            -semihosting-config enable=on,target=native -kernel "$fw" >/dev/null 2>&1
        n1=$(wc -c <"$tmp/uart-jtag.log") n2=$(wc -c <"$tmp/uart-elf.log")
        n=$((n1 < n2 ? n1 : n2))
        [ "$n" -gt 0 ] && cmp -s -n "$n" "$tmp/uart-jtag.log" "$tmp/uart-elf.log"
        check $? "firmware.elf loaded over JTAG boots in QEMU and says what the ELF says ($n bytes compared)"
    fi
fi

# --- each board's own build: links for its ISA, fits its memory, integer only, flashes ------
sym() { ${CROSS}nm "$1" | awk -v s="$2" '$3 == s { print "0x" $1 }'; }
for b in $BOARDS; do
    fw=$O/$b/firmware.elf
    small=$O/$b/tests/jtag_boot.elf
    ${MAKE:-make} -s --no-print-directory O="$O" BOARD="$b" "$fw" >"$tmp/build-$b.log" 2>&1
    check $? "$b: firmware.elf links"
    [ -f "$fw" ] || sed 's/^/  | /' "$tmp/build-$b.log" | tail -n 8
    ${MAKE:-make} -s --no-print-directory O="$O" BOARD="$b" "$small" >>"$tmp/build-$b.log" 2>&1
    check $? "$b: the HAL, the board runtime and a target test link (jtag_boot.elf)"
    march=$(sed -n 's/^BOARD_MARCH *:= *//p' "boards/$b/board.mk")
    for elf in "$fw" "$small"; do
        [ -f "$elf" ] || continue
        name=$(basename "$elf")
        arch=$(${CROSS}readelf -A "$elf" | sed -n 's/.*Tag_RISCV_arch: "\(.*\)"/\1/p')
        flags=$(${CROSS}readelf -h "$elf" | sed -n 's/^ *Flags: *//p')
        # rv32im: base I and M, no C (the soft core has no compressed decoder), soft-float ABI.
        case $arch in *_[acdfv][0-9]*) good=1 ;; rv32i[0-9]*_m[0-9]*) good=0 ;; *) good=1 ;; esac
        [ $good -eq 0 ] && [ "$flags" = "0x0" ]
        check $? "$b: $name is $march (arch $arch, e_flags $flags: no RVC, soft-float ABI)"
        flash=$(sym "$elf" __flash) flash_size=$(sym "$elf" __flash_size)
        ram=$(sym "$elf" __ram) ram_size=$(sym "$elf" __ram_size)
        ${CROSS}readelf -lW "$elf" | awk '$1 == "LOAD" && $6 != "0x00000" { print $4, $6 }' |
            { out=0
              while read -r paddr memsz; do
                  lo=$((paddr)) hi=$((paddr + memsz))
                  if [ $lo -ge $((flash)) ] && [ $hi -le $((flash + flash_size)) ]; then continue; fi
                  if [ $lo -ge $((ram)) ] && [ $hi -le $((ram + ram_size)) ]; then continue; fi
                  echo "  segment $paddr+$memsz outside memory.ld"; out=1
              done
              [ $out -eq 0 ] && [ -n "$flash" ] && [ -n "$ram" ]; }
        check $? "$b: $name fits the board's memory (segments inside memory.ld's regions)"
        e=$(${CROSS}readelf -h "$elf" | sed -n 's/^ *Entry point address: *//p')
        [ -n "$e" ] && [ $((e)) -eq $((flash)) ]
        check $? "$b: $name starts at the start of RAM ($e), where the boot ROM jumps"
        NM=${CROSS}nm tests/foundation/check-nofloat.sh "$elf" >"$tmp/nofloat.log" 2>&1
        check $? "$b: $name is integer only (no float/double, no soft-float helpers)"
    done
    # A board-linked image through the board's own map (the real firmware is loaded once, above,
    # to keep the test short).
    if [ -f "$small" ]; then
        base=$(sym "$small" __flash)
        flash_model "own-$b" "$b" "$small" --tap "$(tap_of "$b")" --ram "$base:0x1000000"
        [ $rc -eq 0 ] && segments_match "$small" "$tmp/own-$b.bin" "$base"
        check $? "$b: make flash of jtag_boot.elf linked for $b (at $base) loads and verifies"
    fi
done

# The boot check can fail: one flipped bit in the table of a good dump.
good=$tmp/arty-a7.bin
if [ -f "$good" ]; then
    cp "$good" "$tmp/flipped.bin"
    table=$(${CROSS}nm "$BOOT_ELF" | awk '$3 == "table" { print "0x" $1 }')
    off=$((table + 0x100 - RAM_BASE))
    byte=$(dd if="$good" bs=1 skip=$off count=1 status=none | od -An -tu1 | tr -d ' ')
    printf "$(printf '\\%03o' $((byte ^ 0x10)))" |
        dd of="$tmp/flipped.bin" bs=1 seek=$off conv=notrunc status=none
    boot_dump "$tmp/flipped.bin" "$entry"
    rc=$?
    [ $rc -ne 0 ] && grep -q 'FAIL' "$tmp/uart.log"
    check $? "a dump with one flipped bit does not pass the boot check (exit $rc)"
fi

# --- make bitstream through a fake cable: the fake's state is checked, not the exit code ----
# A .bit file as Vivado writes it (header fields a-d, then 'e' and the 4096-byte stream).
{ printf '\377\377\377\377\252\231\125\146'; head -c 4088 /dev/urandom; } >"$tmp/stream.bin"
{ printf '\000\011\017\360\017\360\017\360\017\360\000\000\001'
  printf 'a\000\011rast_soc\000b\000\0147a35tcsg324\000c\000\0132026/12/14\000'
  printf 'd\000\01101:00:00\000e\000\000\020\000'
  cat "$tmp/stream.bin"; } >"$tmp/soc.bit"
bitstream_via_fake() { # NAME: make bitstream BOARD=arty-a7 with the cable swapped; sets rc
    ${MAKE:-make} -s --no-print-directory O="$O" BOARD=arty-a7 BITSTREAM="$tmp/soc.bit" \
        OPENFPGALOADER_CABLE="-c xvc-client --ip 127.0.0.1 --port $(cat "$tmp/$1.port")" \
        bitstream >"$tmp/$1.log" 2>&1
    rc=$?
    wait_model
}
start_xvc xvc --tap xc7 --ram "$RAM_BASE:$RAM_SIZE"
bitstream_via_fake xvc
check $rc "arty-a7: make bitstream (openFPGALoader over XVC to the XC7 model) exits 0"
cmp -s "$tmp/xvc.cfg" "$tmp/stream.bin" && [ "$(stat_of xvc done)" = 1 ] &&
    [ "$(stat_of xvc jprograms)" = 1 ]
check $? "arty-a7: the FPGA received exactly the bitstream's stream (JPROGRAM, CFG_IN, JSTART: DONE)"
start_xvc xvc-none --tap none --ram "$RAM_BASE:$RAM_SIZE"
bitstream_via_fake xvc-none
check $(( rc == 0 )) "arty-a7: make bitstream with nothing on the cable fails (exit $rc)"

# Unknown board, a board without JTAG or FPGA, no bitstream: make refuses with a clear message.
make_refuses unk "Unknown BOARD 'no-such-board'" BOARD=no-such-board flash
check $? "unknown board: clear message, exit $rc"
make_refuses qv "not flashed over JTAG" BOARD=qemu-virt FLASH_ELF="$BOOT_ELF" flash
check $? "qemu-virt has no JTAG: clear message, exit $rc"
make_refuses bs "give the gateware's bitstream" BOARD=arty-a7 bitstream
check $? "make bitstream without BITSTREAM: clear message, exit $rc"
make_refuses bs2 "has no FPGA" BOARD=qemu-virt BITSTREAM="$BOOT_ELF" bitstream
check $? "make bitstream BOARD=qemu-virt: clear message, exit $rc"

# The boards' real adapters, absent here: the unchanged `make flash` fails cleanly. Skipped when
# an FTDI device (vendor 0403) is plugged in, so a developer's board is never touched by tests.
if grep -qs '^0403$' /sys/bus/usb/devices/*/idVendor; then
    ok "real adapters # skip: an FTDI device is connected"
else
    for b in $BOARDS; do
        make_refuses "real-$b" 'no JTAG adapter' BOARD="$b" FLASH_ELF="$BOOT_ELF" flash
        check $? "$b: make flash with the board's own adapter absent: clear message, exit $rc"
    done
fi

echo "$pass passed, $fail failed"
[ $fail -eq 0 ]
