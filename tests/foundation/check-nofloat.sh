#!/usr/bin/env bash
# tests/foundation/check-nofloat.sh [ELF...]: device code is integer only.
#
# 1. No `float` or `double` in firmware/ or hal/ sources (comments aside).
# 2. No soft-float helper (libgcc's __adddf3, __mulsf3, __floatsidf, __fixdfsi, ...) linked into
#    any image: the firmware and every target test of $BUILD (or the ELFs given).
set -u
cd "$(dirname "$0")/../.."
pass=0 fail=0
hits=$(grep -RnwE 'float|double' firmware hal --include='*.c' --include='*.h' --include='*.S' 2>/dev/null |
       grep -vE '^[^:]+:[0-9]+:\s*(/\*|\*|//)')
if [ -z "$hits" ]; then
    echo "ok - no float/double in firmware/ or hal/"; pass=$((pass + 1))
else
    echo "FAIL - float/double in device code:"; echo "$hits" | head -n 10; fail=$((fail + 1))
fi
elfs=("$@")
[ ${#elfs[@]} -eq 0 ] && mapfile -t elfs < <(find "${BUILD:-build/qemu-virt}" -name '*.elf' 2>/dev/null | sort)
[ ${#elfs[@]} -gt 0 ] || { echo "FAIL - no firmware images found under ${BUILD:-build/qemu-virt}"; fail=$((fail + 1)); }
softfloat='^__(add|sub|mul|div|neg|cmp|eq|ne|lt|le|gt|ge|un|unord)(sf|df|tf)[23]$|^__(fix|fixuns)(sf|df|tf)(si|di|ti)$|^__float(un)?(si|di|ti)(sf|df|tf)$|^__(extend|trunc)(sf|df|tf)(sf|df|tf)2$'
for elf in "${elfs[@]}"; do
    bad=$(${NM:-riscv64-unknown-elf-nm} "$elf" 2>/dev/null | awk '{print $NF}' | grep -E "$softfloat" | sort -u | tr '\n' ' ')
    if [ -z "$bad" ]; then
        echo "ok - $elf links no soft-float helper"; pass=$((pass + 1))
    else
        echo "FAIL - $elf links soft-float helpers: $bad"; fail=$((fail + 1))
    fi
done
echo "$pass passed, $fail failed"
[ $fail -eq 0 ]
