#!/usr/bin/env bash
# The main job on a shot (default: examples/carphone/shot.json), doing the set-up first when anything is
# missing. Until `facelab_batch solve` exists it validates the shot (`info`), evaluates every actor's rig on
# the OpenCL device placed in its hint box, and runs the shot's landmark plugin over every frame, writing
# overlays and landmarks.json into out/<shot folder>/.
#   scripts/run-shot.sh [SHOT] [extra facelab_batch options]
set -euo pipefail
cd "$(dirname "$0")/.."
shot=${1:-examples/carphone/shot.json}
[ $# -gt 0 ] && shift
build_dir=${FACELAB_BUILD_DIR:-build}
scripts/setup.sh
scripts/fetch-assets.sh
export POCL_CACHE_DIR=${POCL_CACHE_DIR:-$PWD/$build_dir/pocl-cache}
mkdir -p "$POCL_CACHE_DIR"
out=out/$(basename "$(dirname "$shot")")
batch=$build_dir/bin/facelab_batch
"$batch" info "$shot" "$@"
"$batch" rig eval --shot "$shot" --out "$out" "$@"
"$batch" landmarks "$shot" --out "$out/landmarks" "$@"
echo "run-shot: results in $out/"
