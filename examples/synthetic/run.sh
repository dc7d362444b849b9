#!/usr/bin/env bash
# The synthetic default shot, whose answer is known: renders a performance of the ICT rig with FaceLab's own
# image model (facelab_batch synth), solves it as the main job solves carphone (facelab_batch solve, which runs
# the landmark init with mediapipe478 first), and prints the errors against the ground truth (bench/score).
#   examples/synthetic/run.sh [--frames N] [--size WxH] [--seed S] [extra facelab_batch options]
# Everything goes to out/synthetic/ (the shot under shot/, the solve under solve/).
set -euo pipefail
cd "$(dirname "$0")/../.."
frames=24 size=640x480 seed=1
while [ $# -gt 0 ]; do
  case $1 in
    --frames) frames=$2; shift 2 ;;
    --size) size=$2; shift 2 ;;
    --seed) seed=$2; shift 2 ;;
    *) break ;;
  esac
done
build_dir=${FACELAB_BUILD_DIR:-build}
scripts/setup.sh
scripts/fetch-assets.sh
export POCL_CACHE_DIR=${POCL_CACHE_DIR:-$PWD/$build_dir/pocl-cache}
mkdir -p "$POCL_CACHE_DIR"
batch=$build_dir/bin/facelab_batch
out=out/synthetic
"$batch" synth --rig assets/ict-facekit/rig.json --out "$out/shot" --frames "$frames" --size "$size" --seed "$seed" \
  --identity-modes 50 --specular 1 "$@"
solve() { "$batch" solve "$out/shot/shot.json" --out "$out/solve" --plugin mediapipe478 "$@" 2>&1 | tee "$out/solve.log"; }
if ! solve "$@"; then
  # The first run calibrates the rig's mediapipe478 embedding (cached), as run-shot.sh does.
  "$batch" rig calibrate-landmarks assets/ict-facekit/rig.json --plugin mediapipe478 --renders 96 "$@"
  rm -rf "$out/solve"
  solve "$@"
fi
"$build_dir"/bench/score/bench_score --truth "$out/shot/gt.json" init="$out/solve/landmarks/init.json" \
  solve="$out/solve/solution.json"
