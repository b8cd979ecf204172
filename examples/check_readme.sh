#!/usr/bin/env bash
# The README's code that comes from the examples must be the examples' code, which CI compiles
# and runs: every README line `<!-- code: PATH TAG -->` is followed by a fenced block equal to
# the lines of PATH between `// [readme:TAG]` and `// [/readme:TAG]` (or `#` comments). Exits 1 naming the first
# block that differs.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
status=0
count=0
while read -r lineno path tag; do
  count=$((count + 1))
  [ -f "$path" ] || { echo "check_readme: README.md:$lineno names $path, which does not exist" >&2; status=1; continue; }
  want=$(awk -v tag="$tag" '
    $0 ~ "(//|#) \\[/readme:" tag "\\]" { on = 0 }
    on { print }
    $0 ~ "(//|#) \\[readme:" tag "\\]" { on = 1 }' "$path")
  [ -n "$want" ] || { echo "check_readme: $path has no [readme:$tag] region" >&2; status=1; continue; }
  got=$(awk -v start="$lineno" '
    NR == start + 1 && /^```/ { on = 1; next }
    on && /^```/ { exit }
    on { print }' README.md)
  if [ "$want" != "$got" ]; then
    echo "check_readme: the block after README.md:$lineno is not $path [readme:$tag]:" >&2
    diff <(echo "$want") <(echo "$got") >&2 || true
    status=1
  fi
done < <(grep -n '^<!-- code: ' README.md | sed -E 's/^([0-9]+):<!-- code: ([^ ]+) ([^ ]+) -->.*/\1 \2 \3/')
[ "$count" -gt 0 ] || { echo "check_readme: README.md has no <!-- code: --> blocks" >&2; exit 1; }
[ "$status" -eq 0 ] && echo "check_readme: $count README code block(s) match the examples"
exit "$status"
