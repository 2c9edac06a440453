#!/usr/bin/env bash
# tests/tristream/crease.sh - two faces that cross in depth along a shallow line (a crease), the
# case where a subdivided face's split points must carry the depth of their own rounded position.
#
# Adaptive and highlight split a triangle into pieces whose new vertices are rounded to 1/16 px.
# When a split point of split points averaged its parents' *rounded* depths, its depth was off
# the face's plane by ~1/32 px of depth per level: near the line where another face crosses, the
# wrong face won the depth test (assimp-testmodels OBJ/regr01.obj: a bright pixel in a dark face,
# 79.7 levels; this scene: 211 / 164 / 123 levels at n = 10 / 32 / 100). Face A is bright, its
# normals 0.2 rad apart (adaptive subdivides it into Gouraud pieces), its depth steep in y
# (0.004 a px); face B is dark and crosses A's depth at 4e-5 a px across x.
# Bounds: adaptive within 1 level of the reference (its stated bound); highlight no worse than
# plain Gouraud on the same scene (it only adds vertices to it).
. "$(dirname "$0")/lib.sh"

cat >"$WORK/crease.tri" <<'EOF'
size 128 128
trin 3.3 3.1 0.3124 -0.191264 -0.191264 -0.962723  125.1 5.2 0.3208 0.193933 -0.0974536 -0.976162  6.7 124.9 0.7996 -0.0974536 0.193933 -0.976162
trin 2.2 2.6 0.307928 0.9 0.2 0.39  126.3 30.4 0.424092 0.9 0.25 0.35  50.1 126.2 0.804244 0.85 0.3 0.43
EOF

max_err() { # scene method shininess -> the frame's max error (levels) against the reference
    "$TS" render "$1" --model --shading "$2" --material "0.1,0.7,0.5,$3" --json |
        grep -o '"max_err":{[^}]*"all":[0-9.]*' | sed 's/.*"all"://'
}
le() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a <= b) }'; }

for n in 10 32 100; do
    a=$(max_err "$WORK/crease.tri" adaptive $n)
    h=$(max_err "$WORK/crease.tri" highlight $n)
    g=$(max_err "$WORK/crease.tri" gouraud $n)
    check "crease, n = $n: adaptive within 1 level ($a)" le "${a:-999}" 1
    check "crease, n = $n: highlight no worse than gouraud ($h <= $g)" le "${h:-999}" "${g:-0}"
done

# The mesh where users met it: adaptive (the default) within its bound, as phong is.
if [ -f "$MODELS/OBJ/regr01.obj" ]; then
    a=$(max_err "$MODELS/OBJ/regr01.obj" adaptive 32)
    p=$(max_err "$MODELS/OBJ/regr01.obj" phong 32)
    check "OBJ/regr01.obj: phong within 1 level ($p)" le "${p:-999}" 1
    check "OBJ/regr01.obj: adaptive within 1 level ($a)" le "${a:-999}" 1
else
    report 1 "assimp-testmodels is not installed ($MODELS/OBJ/regr01.obj)"
fi
finish
