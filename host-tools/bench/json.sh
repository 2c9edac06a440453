# host-tools/bench/json.sh - sourced by the bench's scripts (link.sh, retained.sh): values out of
# tristream's one-line JSON objects, without a JSON tool (none is a dependency).

# field FILE KEY: the first value of KEY (a number or a quoted string, quotes removed) of
# the flat keys; "" when absent.
field() {
    grep -o "\"$2\": *[^,}]*" "$1" | head -n 1 | sed 's/^[^:]*: *//; s/"//g'
}

# field_max_err FILE: metrics.max_err.all of `render --json` (levels; "" when absent).
field_max_err() {
    grep -o '"max_err": *{[^}]*"all": *[0-9.]*' "$1" | head -n 1 | sed 's/.*"all": *//'
}
