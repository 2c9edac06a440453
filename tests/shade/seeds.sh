#!/bin/sh
# tests/shade/seeds.sh: the random shading tests (test_shade_tri, test_shade_highlight) over
# several seeds: each program once per TEST_SEED in [FIRST, FIRST + COUNT), one check per run
# (its closing line "0 failed"). `make test` runs seeds 1..4 (seed 0 is the programs' own run);
# the slow sweep is `tests/shade/seeds.sh 0 50` (~1 min). A failing run names its seed, so
# `TEST_SEED=S build/host/tests/test_shade_tri` replays it (the over-bound triangle is printed).
# Needs HOSTBUILD (set by `make test`; default build/host).
set -u
case "${1:-}" in
-h | --help)
    echo "usage: tests/shade/seeds.sh [FIRST [COUNT]]   (default: 1 4)"
    echo "Runs test_shade_tri and test_shade_highlight with TEST_SEED=FIRST..FIRST+COUNT-1."
    exit 0 ;;
esac
first=${1:-1} count=${2:-4}
hb=${HOSTBUILD:-build/host}
pass=0 fail=0
s=$first
while [ "$s" -lt $((first + count)) ]; do
    for t in test_shade_tri test_shade_highlight; do
        out=$(TEST_SEED=$s "$hb/tests/$t" 2>&1)
        if [ $? = 0 ] && echo "$out" | grep -q ' 0 failed$'; then
            pass=$((pass + 1))
            echo "ok - $t TEST_SEED=$s"
        else
            fail=$((fail + 1))
            echo "FAIL - $t TEST_SEED=$s: $(echo "$out" | grep '^FAIL' | head -3 | tr '\n' ' ')"
        fi
    done
    s=$((s + 1))
done
echo "$pass passed, $fail failed"
[ "$fail" = 0 ]
