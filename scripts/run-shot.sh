#!/usr/bin/env bash
# The main job on a shot (default: examples/carphone/shot.json), doing the set-up first when anything is
# missing: validates the shot (`info`), evaluates every actor's rig on the OpenCL device placed in its hint
# box, runs the shot's landmark plugin over every frame with the landmark init (landmarks.json, overlays/ and
# init.json in out/<shot folder>/landmarks/), then the photometric solve (`solve`: solution.json, the albedo,
# checkpoints in out/<shot folder>/solve/), and renders the solution over the plates for review
# (out/<shot folder>/review/). The first run on a rig also calibrates the rig's landmark embedding for the
# plugin (cached under $FACELAB_CACHE).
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
mkdir -p "$out"
batch=$build_dir/bin/facelab_batch
"$batch" info "$shot" "$@"
"$batch" rig eval --shot "$shot" --out "$out" "$@"

landmarks() { "$batch" landmarks "$shot" --out "$out/landmarks" --init "$@" 2>&1 | tee "$out/landmarks.log"; }
if ! landmarks "$@"; then
  # Without an embedding of the rig for the shot's plugin the init stops before the first frame and names
  # the command that calibrates one: run it and try again. 96 renders (about half a minute on 2 cores) fit
  # as well as the default 200 on held-out renders.
  calibrate=$(grep -o 'rig calibrate-landmarks .*' "$out/landmarks.log" | tail -n 1) || exit 1
  read -r -a calibrate <<<"$calibrate"
  "$batch" "${calibrate[@]}" --renders 96 "$@"
  landmarks "$@"
fi
"$batch" solve "$shot" --out "$out/solve" --init "$out/landmarks/init.json" "$@"
"$batch" render "$shot" --solution "$out/solve/solution.json" --out "$out/review" "$@"
echo "run-shot: results in $out/"
