#!/bin/sh
# host-tools/bench/update-readme.sh SUMMARY.md README.md - put the latest bench summary table
# (bench eval's summary.md) between the README's "bench-summary" markers, so the published
# table is always the one a run produced (`make bench-readme`, after `make bench`).
set -eu
[ $# -eq 2 ] || { echo "usage: $0 SUMMARY.md README.md" >&2; exit 2; }
summary=$1
readme=$2
[ -s "$summary" ] || { echo "$0: $summary is missing: run make bench first" >&2; exit 1; }
grep -q '^<!-- bench-summary begin -->$' "$readme" && grep -q '^<!-- bench-summary end -->$' "$readme" ||
    { echo "$0: $readme has no bench-summary markers" >&2; exit 1; }
tmp=$readme.tmp.$$
awk -v summary="$summary" '
    /^<!-- bench-summary begin -->$/ { print; while ((getline line < summary) > 0) print line; skip = 1; next }
    /^<!-- bench-summary end -->$/ { skip = 0 }
    !skip { print }
' "$readme" >"$tmp"
mv "$tmp" "$readme"
echo "bench: $readme updated from $summary"
