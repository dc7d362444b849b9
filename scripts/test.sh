#!/usr/bin/env bash
# Runs the whole test suite on PoCL's CPU device, doing the set-up first when anything is missing:
# Debian packages, assets, build. Extra arguments go to ctest (e.g. -L unit, -R rig).
set -euo pipefail
cd "$(dirname "$0")/.."
build_dir=${FACELAB_BUILD_DIR:-build}
scripts/setup.sh
scripts/fetch-assets.sh
# PoCL's kernel cache lives in the build tree (it reports zero devices when it cannot create it, and CI
# reuses it within a run); ctest sets the same for each test.
export POCL_CACHE_DIR=$PWD/$build_dir/pocl-cache FACELAB_CACHE=$PWD/$build_dir/facelab-cache
mkdir -p "$POCL_CACHE_DIR" "$FACELAB_CACHE"
cd "$build_dir"
ctest --output-on-failure -j "$(nproc)" --timeout 900 "$@"
