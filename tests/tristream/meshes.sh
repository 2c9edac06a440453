#!/usr/bin/env bash
# tests/tristream/meshes.sh - every file of Debian's assimp-testmodels that tristream loads, rendered
# through the firmware's own code (`render --model`) with phong and with adaptive (the default):
# phong (the exact per-pixel baseline) must be within 1 level of the double-precision reference
# on every file, and adaptive (the default) too.
#
# A file where phong is off by more than a level fails, and is not judged for adaptive (it says
# nothing of adaptive's approximation): it would be two faces nearer than the device's 24-bit
# depth resolves, or a bug in the depth path or the reference. A file that does not load
# (images, material files, formats assimp refuses) is counted. So that the test cannot pass by
# loading nothing, it also requires that at least MESHES_MIN files load and are judged (298 of
# 595 are, in ~10 s on 2 cores).
# Found by it: OBJ/regr01.obj, where adaptive painted a face across a crease (max err 79.7), and
# IFC/AC14-FZK-Haus.ifc, where the reference broke a tie of coplanar faces by rounding (37 levels).
. "$(dirname "$0")/lib.sh"

MESHES_MIN=${MESHES_MIN:-250}
JOBS=${JOBS:-2}

# one file -> "phong_rc phong_err adaptive_rc adaptive_err path" in $WORK/r/<index>
render_one() {
    local i=$1 f=$2 prc arc pe ae rrc re
    timeout 300 "$TS" render "$f" --model --shading phong --json >"$WORK/r/$i.p" 2>/dev/null
    prc=$?
    pe=$(grep -o '"max_err":{[^}]*"all":[0-9.]*' "$WORK/r/$i.p" | sed 's/.*"all"://')
    if [ "$prc" = 0 ]; then
        timeout 300 "$TS" render "$f" --model --shading adaptive --json >"$WORK/r/$i.a" 2>/dev/null
        arc=$?
        ae=$(grep -o '"max_err":{[^}]*"all":[0-9.]*' "$WORK/r/$i.a" | sed 's/.*"all"://')
    fi
    if [ "$prc" = 0 ]; then
        timeout 300 "$TS" render "$f" --model --retained --shading phong --json >"$WORK/r/$i.r" 2>/dev/null
        rrc=$?
        re=$(grep -o '"max_err":{[^}]*"all":[0-9.]*' "$WORK/r/$i.r" | sed 's/.*"all"://')
    fi
    echo "$prc ${pe:--} ${arc:--} ${ae:--} ${rrc:--} ${re:--} $f" >"$WORK/r/$i"
}
export -f render_one
export TS WORK

mkdir -p "$WORK/r"
find "$MODELS" -type f | LC_ALL=C sort | awk '{print NR " " $0}' >"$WORK/files"
while read -r i f; do printf '%s\0%s\0' "$i" "$f"; done <"$WORK/files" |
    xargs -0 -n2 -P"$JOBS" bash -c 'render_one "$0" "$1"'

judged=0
retained_off=
skipped=0
notloaded=0
while read -r i f; do
    read -r prc pe arc ae rrc re _ <"$WORK/r/$i"
    name=${f#"$MODELS"/}
    if [ "$prc" != 0 ]; then
        notloaded=$((notloaded + 1))
        [ "$prc" = 3 ] || report 1 "$name: phong exit $prc (3 is 'does not load'; anything else is a failure)"
        continue
    fi
    if awk -v e="$pe" 'BEGIN { exit !(e > 1) }'; then
        skipped=$((skipped + 1))
        report 1 "$name: phong within 1 level of the reference (phong $pe: adaptive not judged)"
        continue
    fi
    judged=$((judged + 1))
    ok=1
    [ "$arc" = 0 ] && awk -v e="$ae" 'BEGIN { exit !(e <= 1) }' && ok=0
    report $ok "$name: adaptive within 1 level where phong is (phong $pe, adaptive $ae, exit $arc)"
    if [ "$rrc" != 0 ] || awk -v e="$re" 'BEGIN { exit !(e > 1) }'; then
        retained_off="$retained_off $name"
        echo "# $name: retained phong $re levels off (exit $rrc), streamed $pe"
    fi
done <"$WORK/files"
echo "# $judged judged, $skipped with phong over 1 level, $notloaded do not load"
check "at least $MESHES_MIN meshes loaded and judged ($judged)" test "$judged" -ge "$MESHES_MIN"
# Retained mode (`render --retained`, the device's vertex stage) is not yet within a level of the
# reference on every file, so render streams by default. Measured at this commit: 5 files, the
# LWO2 ones because the palette of 16 materials is built over the whole mesh (the streamed
# frame's, and the reference's, over the triangles in view), BLEND/Suzanne_248, SuzanneSubdiv_252
# and yxa_1 from the geometry (up to 128 levels on 0.5 % of yxa's pixels). This bound keeps it
# from growing; the goal is 0.
n_off=$(echo $retained_off | wc -w)
check "retained phong over 1 level on at most 5 files ($n_off:$retained_off)" test "$n_off" -le 5
finish
