#!/usr/bin/env bash
# Builds and runs every benchmark in bench/ and writes their reports to bench/reports/ (or DIR):
#   scripts/bench.sh [DIR]
# Benchmarks are never part of ctest: this machine is shared and noisy, so they report ratios measured in
# one run beside absolute figures, with the machine named in every report.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-bench/reports}
build_dir=${FACELAB_BUILD_DIR:-build}
scripts/setup.sh
scripts/fetch-assets.sh
export POCL_CACHE_DIR=$PWD/$build_dir/pocl-cache FACELAB_CACHE=$PWD/$build_dir/bench-cache
mkdir -p "$POCL_CACHE_DIR" "$FACELAB_CACHE" "$out"
for bench in "$build_dir"/bench/*/bench_*; do
  [ -x "$bench" ] || continue
  # The accuracy benchmark's tools (the scorer, the ground-truth mesh export) run under bench/run.sh instead.
  case $(basename "$bench") in bench_score | bench_gt_mesh) continue ;; esac
  echo "== $(basename "$bench")"
  "$bench" --rig assets/ict-facekit/rig.json --out "$out"
done
