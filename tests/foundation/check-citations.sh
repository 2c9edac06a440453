#!/usr/bin/env bash
# tests/foundation/check-citations.sh [--tree DIR]: every file the tree cites is in the tree.
#
# A user's clone has only the repository, so a comment or README that cites a document kept
# elsewhere (the team's working papers) leaves the reader nothing to open. Checked in every
# text file of the tree (git ls-files; all files but build/ and .git when it is no checkout):
#   1. every NAME.md or PATH/NAME.md: a file relative to the citing file's directory (README
#      links such as ../link/README.md) or to the tree's root;
#   2. "see PATH" where PATH starts with one of the tree's top-level directories and has an
#      extension ("see hal/rast_cmd.h"): that file exists;
#   3. the working papers' names without a path ("DESIGN §5", "METHODS 11", "STYLE's"): each is a
#      citation of a file the tree does not have (docs/DESIGN.md, docs/METHODS.md are the tree's).
# Not citations, so skipped: tokens built from a variable or a format ($out/report.md,
# %s/stability.md), paths under build/, and the bench's output names (report.md, stability.md,
# summary.md, link.md) and the SUMMARY.md placeholder of update-readme.sh's usage.
# Without --tree it checks this repository and then itself on a scratch tree with one dangling
# citation of each kind (it must fail there, or the check could not fail).
set -u
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
self_test=1
if [ "${1:-}" = "--tree" ]; then
    root=$(cd "$2" && pwd) || exit 2
    self_test=0
fi
cd "$root" || exit 2
pass=0 fail=0
bad() { echo "FAIL - $1"; fail=$((fail + 1)); }

# This script is left out: its comments and its scratch tree are examples, not citations.
self=tests/foundation/check-citations.sh
if git -C "$root" rev-parse --show-toplevel 2>/dev/null | grep -qx "$root"; then
    mapfile -t files < <(git ls-files | grep -v '^build/' | grep -vx "$self")
else
    mapfile -t files < <(find . -path ./.git -prune -o -path ./build -prune -o -type f -print |
                         sed 's|^\./||' | grep -vx "$self" | sort)
fi
[ ${#files[@]} -gt 0 ] || { echo "FAIL - no files under $root"; echo "0 passed, 1 failed"; exit 1; }
tops=$(printf '%s\n' "${files[@]}" | grep / | cut -d/ -f1 | sort -u | paste -sd'|')

# exists FILE TOKEN: TOKEN names a file relative to FILE's directory or to the root.
exists() {
    local dir
    dir=$(dirname "$1")
    [ -e "$dir/$2" ] || [ -e "$2" ]
}

# 1. *.md tokens. The look-behind keeps tokens whole: none starts inside a URL, a variable
#    ($out/x.md), a format (%s/x.md), a placeholder (<board>/x.md) or a make expansion.
n=0
while IFS= read -r hit; do
    file=${hit%%:*} rest=${hit#*:} line=${rest%%:*} tok=${rest#*:}
    case $tok in
        build/*|./build/*|report.md|stability.md|summary.md|link.md|SUMMARY.md) continue ;;
        /*) bad "$file:$line: cites $tok, outside the tree"; continue ;;
    esac
    n=$((n + 1))
    exists "$file" "$tok" || bad "$file:$line: cites $tok, which is not in the tree"
done < <(grep -HnoIP '(?<![\w./$%{})<>*~:@+-])[\w./-]*[\w-]\.md(?!\w)' -- "${files[@]}" 2>/dev/null)
[ $n -gt 0 ] && { echo "ok - $n citations of *.md files checked"; pass=$((pass + 1)); }

# 1b. "FILE.md section N", "FILE.md §N", "FILE.md N" and "FILE.md HN" (the first number only):
#     FILE has a heading "N." ("## 7. Lighting ...") or mentions the hard case HN.
n=0
while IFS= read -r hit; do
    file=${hit%%:*} rest=${hit#*:} line=${rest%%:*} tok=${rest#*:}
    doc=${tok%%.md*}.md num=${tok##*[ §]}
    if exists "$file" "$doc"; then
        path=$(dirname "$file")/$doc; [ -e "$path" ] || path=$doc
        n=$((n + 1))
        case $num in
            H*) grep -q "\\b$num\\b" "$path" ;;
            *) grep -qE "^#+ $num\\. " "$path" ;;
        esac || bad "$file:$line: cites $doc $num, a section or hard case $doc does not have"
    fi
done < <(grep -HnoIP '(?<![\w./$%{})<>*~:@+-])[\w./-]*[\w-]\.md\s+(?:section\s+|§)?H?\d+' \
              -- "${files[@]}" 2>/dev/null)
echo "ok - $n section numbers of cited files checked"; pass=$((pass + 1))

# 2. "see PATH" references to files of the tree.
n=0
see_re="\\bsee\\s+(\\.\\./)*(?:$tops)/[\\w./-]*\\.[A-Za-z]+\\b(?![/\\w])"
while IFS= read -r hit; do
    file=${hit%%:*} rest=${hit#*:} line=${rest%%:*} tok=${rest#*:}
    tok=${tok#* }; tok=${tok#"${tok%%[![:space:]]*}"}
    n=$((n + 1))
    exists "$file" "$tok" || bad "$file:$line: 'see $tok', which is not in the tree"
done < <(grep -HnoIiP "$see_re" -- "${files[@]}" 2>/dev/null)
echo "ok - $n 'see PATH' references checked"; pass=$((pass + 1))

# 3. working-paper names used as citations without a path.
paper_re="(?<![\\w./-])(?:DESIGN|METHODS|STYLE)(?:'s\\b|\\s+(?:§\\s*|section\\s+)?H?\\d+)"
while IFS= read -r hit; do
    file=${hit%%:*} rest=${hit#*:} line=${rest%%:*}
    bad "$file:$line: cites ${rest#*:} (a working paper; cite docs/DESIGN.md or docs/METHODS.md)"
done < <(grep -HnoIP "$paper_re" -- "${files[@]}" 2>/dev/null)

# The check must be able to fail: a scratch tree with one dangling citation of each kind.
if [ $self_test -eq 1 ]; then
    tmp=$(mktemp -d)
    mkdir -p "$tmp/docs" "$tmp/hal"
    printf '# Real\n\n## 1. One\n' >"$tmp/docs/REAL.md"
    printf '/* hal/x.h - see hal/x.h, docs/REAL.md section 1 */\n' >"$tmp/hal/x.h"
    printf '/* hal/y.c - docs/GONE.md, see hal/gone.c, METHODS §3, docs/REAL.md §2 */\n' \
        >"$tmp/hal/y.c"
    out=$(bash "$here/$(basename "$0")" --tree "$tmp"); rc=$?
    [ $rc -ne 0 ] && [ "$(echo "$out" | grep -c '^FAIL - hal/y.c:1:')" -eq 4 ] &&
        ! echo "$out" | grep -q '^FAIL - hal/x.h' &&
        echo "$out" | tail -n 1 | grep -qx '3 passed, 4 failed'
    if [ $? -eq 0 ]; then
        echo "ok - a scratch tree with 4 dangling citations fails with 4 FAIL lines"
        pass=$((pass + 1))
    else
        bad "the check does not fail on a scratch tree with dangling citations:"
        echo "$out" | sed 's/^/  | /'
    fi
    rm -rf "$tmp"
fi

echo "$pass passed, $fail failed"
[ $fail -eq 0 ]
