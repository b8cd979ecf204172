#!/usr/bin/env bash
# Installs the Debian packages Penumbra builds with, when they are missing. Idempotent.
set -euo pipefail

packages=(
  cmake make g++ clang
  libglm-dev libopenimageio-dev openimageio-tools libtinygltf-dev nlohmann-json3-dev libstb-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libembree-dev libcli11-dev libmeshoptimizer-dev
  assimp-testmodels   # real-world glTF samples for tests/scene/test_gltf_real_files
  fonts-dejavu-core   # the TrueType font of the bench's plot labels (app/plot.h)
)

# Optional group: the Mesa llvmpipe peer of `penumbra bench --peer` (bench/peer/, issue 8).
# Installed only with PENUMBRA_PEER=1 (e.g. `PENUMBRA_PEER=1 cmake/setup.sh`); without these
# packages CMake skips bench/penumbra_peer and everything else builds as before.
#   libegl-dev libgl-dev: EGL and OpenGL headers and link libraries (CMake's OpenGL EGL component)
#   libgl1-mesa-dri libegl-mesa0: Mesa's EGL and its llvmpipe driver, to run the peer
if [ "${PENUMBRA_PEER:-0}" = "1" ]; then
  packages+=(libegl-dev libgl-dev libgl1-mesa-dri libegl-mesa0)
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi

echo "setup: installing missing Debian packages: ${missing[*]}"
sudo=""
if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
