#!/usr/bin/env bash
# What a user sees when a shader breaks: a copy of examples/consumer with one deliberate bug in
# the toon shader (the light direction's sign, in both its per-fragment and its lane form) is
# built against the installed package PREFIX. Checks that
#   1. exactly the toon tests fail, the golden failure names the first and worst pixel and
#      writes expected/actual/diff/heat map into one folder per test, and the probe failure gives
#      the pixel's fragment history (what reached it and why each was rejected or written);
#   2. PENUMBRA_UPDATE_GOLDENS=1 rewrites exactly the failing golden (toon/box), lists it, and
#      leaves the passing one (boxes/pcf) byte for byte alone.
# Usage: examples/check_broken_shader.sh PREFIX
set -euo pipefail
prefix="$1"
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
work="$(mktemp -d "${TMPDIR:-/tmp}/penumbra-broken.XXXXXX")"
trap 'rm -rf "$work"' EXIT
fail() { echo "check_broken_shader: $*" >&2; exit 1; }

cp -r "$here/consumer/." "$work/"
rm -rf "$work/build"
# The bug: N.L with the light behind the surface, so every face comes out black.
sed -i 's/glm::dot(glm::normalize(v.normal), light_dir)/glm::dot(glm::normalize(v.normal), -light_dir)/' "$work/toon_shader.h"
sed -i 's/L::dot(n, L::Vec3<N>(light_dir))/L::dot(n, L::Vec3<N>(-light_dir))/' "$work/toon_shader.h"
[ "$(grep -c -- '-light_dir' "$work/toon_shader.h")" -eq 2 ] || fail "the planted bug did not apply to toon_shader.h"

cmake -S "$work" -B "$work/build" -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$prefix" >/dev/null
cmake --build "$work/build" -j "$(nproc 2>/dev/null || echo 2)" >/dev/null
golden_before="$(cd "$work/golden" && find . -type f | sort | xargs sha256sum)"

# 1. The broken shader fails its tests, and the failure says where and why.
if CI=1 ctest --test-dir "$work/build" --output-on-failure >"$work/run1.log" 2>&1; then
  fail "the tests passed with a broken shader"
fi
failed="$(sed -n 's/^.*[0-9] - \([A-Za-z]*\.[A-Za-z]*\) (Failed).*$/\1/p' "$work/run1.log" | sort | tr '\n' ' ')"
want="ToonShader.AFaceTowardsTheLightGetsTheTopBand ToonShader.BoxFacesGetOneBandEach ToonShader.TheLaneFormDrawsTheSameBytes "
[ "$failed" = "$want" ] || fail "expected exactly the toon tests to fail, got: $failed"
for pattern in 'image differs from golden .*/golden/toon/box.png' 'first differing pixel (' 'worst differing pixel (' \
               'fragment(s) at this pixel' 'culled (back-facing, cull mode Back)' 'shaded (0, 0, 0, 1), written'; do
  grep -q -- "$pattern" "$work/run1.log" || fail "the failure output does not contain '$pattern' (see below)
$(cat "$work/run1.log")"
done
folder="$work/build/test-output/ToonShader.BoxFacesGetOneBandEach/toon/box"
for f in expected.png actual.png diff.png heatmap.png; do
  [ -s "$folder/$f" ] || fail "the failure folder has no $f: $folder"
  grep -q -- "$folder/$f" "$work/run1.log" || fail "the failure output does not print the path of $f"
done
[ "$golden_before" = "$(cd "$work/golden" && find . -type f | sort | xargs sha256sum)" ] || fail "a failing run in CI mode changed a golden"

# 2. Update mode rewrites exactly the failing golden and lists it.
rm -f "$work/build/test-output/updated_goldens.txt"
(unset CI; PENUMBRA_UPDATE_GOLDENS=1 ctest --test-dir "$work/build" >"$work/run2.log" 2>&1) || true
listed="$(awk '{print $2}' "$work/build/test-output/updated_goldens.txt" | sort -u | tr '\n' ' ')"
[ "$listed" = "$work/golden/toon/box.png " ] || fail "update mode listed '$listed', expected only golden/toon/box.png"
cmp -s "$here/consumer/golden/boxes/pcf.png" "$work/golden/boxes/pcf.png" || fail "update mode rewrote boxes/pcf.png, which passes"
if cmp -s "$here/consumer/golden/toon/box.png" "$work/golden/toon/box.png"; then fail "update mode did not rewrite toon/box.png"; fi
# After the update the goldens hold the broken picture, so only the probes still fail.
if CI=1 ctest --test-dir "$work/build" >"$work/run3.log" 2>&1; then fail "the probes passed with a broken shader"; fi
failed="$(sed -n 's/^.*[0-9] - \([A-Za-z]*\.[A-Za-z]*\) (Failed).*$/\1/p' "$work/run3.log" | sort | tr '\n' ' ')"
[ "$failed" = "ToonShader.AFaceTowardsTheLightGetsTheTopBand ToonShader.BoxFacesGetOneBandEach " ] ||
  fail "after the update expected only the probe tests to fail, got: $failed"
echo "check_broken_shader: a broken toon shader fails 3 tests with the failure folder and the pixel's history;" \
     "update mode rewrote exactly toon/box.png"
