#!/usr/bin/env bash
# Installs FaceLab's system dependencies from Debian 12 packages, then configures and builds it.
# Idempotent: with everything installed and built, a second run takes seconds.
#   scripts/setup.sh [--no-build]      environment: FACELAB_BUILD_DIR (default build), CMAKE_BUILD_TYPE
set -euo pipefail
cd "$(dirname "$0")/.."

packages=(
  build-essential cmake ninja-build pkg-config git ca-certificates zstd curl
  pocl-opencl-icd ocl-icd-opencl-dev opencl-headers opencl-clhpp-headers clinfo
  libembree-dev libopencv-dev libopenmesh-dev libopenimageio-dev openimageio-tools libopenexr-dev
  libceres-dev libeigen3-dev libtbb-dev libglfw3-dev libimgui-dev libgtest-dev libgmock-dev
  libdlib-dev libdlib-data nlohmann-json3-dev xvfb xauth ffmpeg python3 python3-venv ccache
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing ${#missing[@]} Debian packages: ${missing[*]}"
  sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
else
  echo "setup: all ${#packages[@]} Debian packages present"
fi

[ "${1:-}" = "--no-build" ] && exit 0

build_dir=${FACELAB_BUILD_DIR:-build}
if [ ! -f "$build_dir/build.ninja" ]; then
  cmake -S . -B "$build_dir" -G Ninja -DCMAKE_BUILD_TYPE="${CMAKE_BUILD_TYPE:-Release}"
fi
cmake --build "$build_dir" -j "$(nproc)"
echo "setup: built in $build_dir"
