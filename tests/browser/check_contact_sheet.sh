#!/usr/bin/env bash
# The contact sheet of `penumbra render --dump-passes` in a real browser: for each technique
# given (default: sv-zfail pcss wedges), render the built-in scene with --dump-passes, open
# DIR/index.html in headless Chromium (Debian's `chromium`, installed here when missing) and
# require the page's own check to report every <img> decoded ("N of N images decoded", written
# by the page's load handler, read from the DOM Chromium dumps). Keeps a screenshot of each page
# as OUT/<algo>/contact-sheet.png.
#   tests/browser/check_contact_sheet.sh BUILD_DIR OUT [ALGO...]
set -euo pipefail
build="${1:?usage: check_contact_sheet.sh BUILD_DIR OUT [ALGO...]}"
out="${2:?usage: check_contact_sheet.sh BUILD_DIR OUT [ALGO...]}"
shift 2
algos=("$@")
[ ${#algos[@]} -gt 0 ] || algos=(sv-zfail pcss wedges)

if ! command -v chromium >/dev/null 2>&1; then
  echo "check_contact_sheet: installing Debian's chromium"
  sudo=""
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq --no-install-recommends chromium >/dev/null
fi

# Root in CI: Chromium's sandbox needs a user namespace it may not get, hence --no-sandbox; the
# page is our own local file.
chrome=(chromium --headless=new --no-sandbox --disable-gpu --disable-dev-shm-usage --no-first-run
        --allow-file-access-from-files --virtual-time-budget=10000)
status=0
mkdir -p "$out"
for algo in "${algos[@]}"; do
  dir="$out/$algo"
  rm -rf "$dir"
  "$build/penumbra" render --algo "$algo" --res 320x240 --threads 2 --out "$dir/frame.png" --dump-passes "$dir/passes" \
    2>"$dir.log" >/dev/null || { cat "$dir.log"; echo "check_contact_sheet: $algo: render failed"; exit 1; }
  page="$dir/passes/index.html"
  want=$(grep -o '<img ' "$page" | wc -l)
  if [ "$want" -lt 3 ]; then echo "check_contact_sheet: $algo: only $want pictures on the sheet"; status=1; continue; fi
  dom=$("${chrome[@]}" --dump-dom "file://$(realpath "$page")" 2>"$dir/chromium.log") || {
    tail -n 20 "$dir/chromium.log"; echo "check_contact_sheet: $algo: chromium failed"; exit 1; }
  line=$(printf '%s' "$dom" | grep -o '<p id="decoded">[^<]*</p>' || true)
  if [ "$line" != "<p id=\"decoded\">$want of $want images decoded</p>" ]; then
    echo "check_contact_sheet: $algo: expected all $want images decoded, the page says: ${line:-nothing (its script did not run)}"
    status=1
    continue
  fi
  "${chrome[@]}" --hide-scrollbars --window-size=1400,1600 --screenshot="$dir/contact-sheet.png" "file://$(realpath "$page")" \
    2>>"$dir/chromium.log" >/dev/null
  if [ ! -s "$dir/contact-sheet.png" ]; then echo "check_contact_sheet: $algo: no screenshot"; status=1; continue; fi
  echo "check_contact_sheet: $algo: $want of $want images decoded; screenshot $dir/contact-sheet.png"
done
exit $status
