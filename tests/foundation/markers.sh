# tests/foundation/markers.sh - a generated table kept between two marker lines of a document
# (sourced by the staleness checks: tests/raster/regs-check.sh, tests/link/msgs-check.sh,
# tests/tristream/names-check.sh). Each marker must be a whole line, once.
#
# markers_ok DOC BEGIN END       0 if DOC has exactly one BEGIN line and one END line
# markers_current DOC BEGIN END TABLE   0 if the lines between them are TABLE's
# markers_replace DOC BEGIN END TABLE   writes TABLE between them (DOC rewritten in place)

markers_ok() {
    [ "$(grep -cxF "$2" "$1")" = 1 ] && [ "$(grep -cxF "$3" "$1")" = 1 ]
}

markers_current() {
    awk -v b="$2" -v e="$3" '$0 == e { f = 0 } f; $0 == b { f = 1 }' "$1" | cmp -s - "$4"
}

markers_replace() {
    awk -v b="$2" -v e="$3" -v t="$4" '
        $0 == b { print; while ((getline l < t) > 0) print l; skip = 1; next }
        $0 == e { skip = 0 }
        !skip' "$1" > "$1.new" && mv "$1.new" "$1"
}
