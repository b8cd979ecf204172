#!/usr/bin/env bash
# The README's two quick-start commands:
#   cmake/quickstart.sh render   install what is missing, build, render the default scene to out/render.png
#   cmake/quickstart.sh test     install what is missing, build, run every test
# Extra arguments after `render` go to `penumbra render`. BUILD_DIR overrides build/.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
mode="${1:-}"
shift || true
case "$mode" in
  render|test) ;;
  *) echo "usage: cmake/quickstart.sh render|test [args]" >&2; exit 2 ;;
esac

bash cmake/setup.sh
build="${BUILD_DIR:-build}"
jobs="$(nproc 2>/dev/null || echo 2)"
cmake -S . -B "$build" -DCMAKE_BUILD_TYPE="${BUILD_TYPE:-Release}" ${CMAKE_ARGS:-} >/dev/null
if [ "$mode" = render ]; then
  cmake --build "$build" --target penumbra -j "$jobs"
  "$build/penumbra" render "$@"
else
  cmake --build "$build" -j "$jobs"
  ctest --test-dir "$build" --output-on-failure -j "$jobs" "$@"
fi
