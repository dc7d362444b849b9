#!/usr/bin/env bash
# The accuracy benchmark (docs/benchmarks.md): renders the path-traced ground-truth cases of bench/gt/ (or
# reuses them from the cache), runs on each FaceLab's solve (when facelab_batch has it), FaceLab's landmark
# init alone and the MediaPipe peer, scores them all with bench_score (with the floors), and writes the report
# bench/reports/accuracy-<date>-<commit>.md + .json with its plots in bench/reports/accuracy-<date>-<commit>/.
#   bench/setup.sh && bench/run.sh [--case NAME]... [--frames N]
# Environment: FACELAB_BUILD_DIR (default build), FACELAB_GT_CACHE (default $FACELAB_CACHE/gt, else
# ~/.cache/facelab/gt): where cases and runs go, never the tree.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
build=${FACELAB_BUILD_DIR:-build}
cache=${FACELAB_GT_CACHE:-${FACELAB_CACHE:-$HOME/.cache/facelab}/gt}
shared=${FACELAB_SHARED:-$root/../shared}
rig=$root/assets/ict-facekit/rig.json
python=$root/bench/.venv/bin/python
cases=()
gen_args=()
while [ $# -gt 0 ]; do
  case $1 in
    --case) cases+=("$2"); gen_args+=(--case "$2"); shift 2 ;;
    --frames) gen_args+=(--frames "$2"); shift 2 ;;
    *) echo "bench/run.sh: unknown argument $1 (see the header of bench/run.sh)" >&2; exit 2 ;;
  esac
done
[ -x "$python" ] || { echo "bench/run.sh: run bench/setup.sh first (it makes bench/.venv)" >&2; exit 1; }
[ -f "$rig" ] || scripts/fetch-assets.sh
if [ ! -f "$build/build.ninja" ] && [ ! -f "$build/Makefile" ]; then
  cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release
fi
nice -n 10 cmake --build "$build"
export POCL_CACHE_DIR=${POCL_CACHE_DIR:-$root/$build/pocl-cache}
mkdir -p "$POCL_CACHE_DIR" "$cache"
batch=$root/$build/bin/facelab_batch
score=$root/$build/bench/score/bench_score
commit=$(git rev-parse --short HEAD)
[ -z "$(git status --porcelain --untracked-files=no)" ] || commit="$commit+dirty"
runs=$cache/runs/$commit
mkdir -p "$runs"

echo "== ground truth (Mitsuba, cached in $cache/cases)"
nice -n 15 "$python" bench/gt/generate.py --build "$build" --rig "$rig" --out "$cache/cases" "${gen_args[@]}" \
  | tee "$runs/generate.log"
[ ${#cases[@]} -gt 0 ] || mapfile -t cases < <("$python" -c 'import sys; sys.path.insert(0, "bench/gt"); import generate; print("\n".join(generate.CASES))')

# FaceLab's own cache for the benchmark (compiled rig, programs, the landmark embedding), beside the cases:
# the embedding there is calibrated over the profile case's yaws, which a user's default one may not be.
export FACELAB_CACHE=$cache/facelab
if ! ls "$FACELAB_CACHE"/landmarks/mediapipe478-*.json > /dev/null 2>&1; then
  nice -n 10 "$batch" rig calibrate-landmarks "$rig" --plugin mediapipe478 --renders 120 --yaw-range 65
fi
embedding=$(ls -t "$FACELAB_CACHE"/landmarks/mediapipe478-*.json | head -n 1)
has_solve=0
"$batch" solve --help > /dev/null 2>&1 && has_solve=1

seconds() { "$python" -c "import sys; print((float(sys.argv[2]) - float(sys.argv[1])) / float(sys.argv[3]))" "$@"; }
for name in "${cases[@]}"; do
  case_dir=$cache/cases/$name
  out=$runs/$name
  mkdir -p "$out"
  frames=$("$python" -c 'import json,sys; print(len(json.load(open(sys.argv[1]))["frames"]))' "$case_dir/generated.json")
  echo "== $name: landmark init"
  t0=$(date +%s.%N)
  nice -n 10 "$batch" landmarks "$case_dir/shot.json" --plugin mediapipe478 --init --embedding "$embedding" --out "$out/landmarks" \
    --no-overlays > "$out/landmarks.log" 2>&1 || { tail -n 5 "$out/landmarks.log"; exit 1; }
  t1=$(date +%s.%N)
  solutions=("init=$out/landmarks/init.json")
  timing=(--seconds "init=$(seconds "$t0" "$t1" "$frames")")
  if [ $has_solve = 1 ]; then
    echo "== $name: solve"
    t2=$(date +%s.%N)
    # From the init above (and its landmarks), so the solve's column starts where the init's ends.
    nice -n 10 "$batch" solve "$case_dir/shot.json" --init "$out/landmarks/init.json" --out "$out/solve" \
      > "$out/solve.log" 2>&1 \
      || { tail -n 5 "$out/solve.log"; exit 1; }
    t3=$(date +%s.%N)
    solutions=("facelab=$out/solve/solution.json" "${solutions[@]}")
    timing+=(--seconds "facelab=$(seconds "$t2" "$t3" "$frames")")
    # Stage ablations on the cases with targets: the same solve without one term (the shot's solve.terms
    # entry set to null). The variant shot sits beside the original, whose plate paths are relative to it.
    if [ "$name" = frontal ] || [ "$name" = profile ]; then
      for term in sparsity temporal; do
        variant=$case_dir/shot.no_$term.json
        "$python" -c 'import json, sys
d = json.load(open(sys.argv[1])); d.setdefault("solve", {}).setdefault("terms", {})[sys.argv[2]] = None
json.dump(d, open(sys.argv[3], "w"), indent=2)' "$case_dir/shot.json" "$term" "$variant"
        echo "== $name: solve without $term"
        t4=$(date +%s.%N)
        nice -n 10 "$batch" solve "$variant" --init "$out/landmarks/init.json" --out "$out/solve-no_$term" \
          > "$out/solve-no_$term.log" 2>&1 || { tail -n 5 "$out/solve-no_$term.log"; exit 1; }
        t5=$(date +%s.%N)
        solutions+=("facelab-no_$term=$out/solve-no_$term/solution.json")
        timing+=(--seconds "facelab-no_$term=$(seconds "$t4" "$t5" "$frames")")
      done
      # The same actor known: its truth's identity (all the rig's modes) and albedo given, the landmark init and
      # the solve made again for it, so the known-actor figures are judged on plates FaceLab did not render too.
      tests/tools/with_known_identity.sh "$case_dir/shot.json" gt.json "$case_dir/shot.known.json"
      echo "== $name: solve as a known actor"
      t6=$(date +%s.%N)
      nice -n 10 "$batch" landmarks "$case_dir/shot.known.json" --plugin mediapipe478 --init --embedding "$embedding" \
        --out "$out/landmarks-known" --no-overlays > "$out/landmarks-known.log" 2>&1 \
        || { tail -n 5 "$out/landmarks-known.log"; exit 1; }
      nice -n 10 "$batch" solve "$case_dir/shot.known.json" --init "$out/landmarks-known/init.json" --out "$out/solve-known" \
        > "$out/solve-known.log" 2>&1 || { tail -n 5 "$out/solve-known.log"; exit 1; }
      t7=$(date +%s.%N)
      solutions+=("facelab-known=$out/solve-known/solution.json")
      timing+=(--seconds "facelab-known=$(seconds "$t6" "$t7" "$frames")")
    fi
  fi
  echo "== $name: peer"
  peer_s=$("$python" bench/peer/mediapipe_peer.py --shot "$case_dir/shot.json" --landmarks "$out/landmarks/landmarks.json" \
    --embedding "$embedding" --models "$shared/models/mediapipe" --cache "$cache/cases/.work" --out "$out/peer.json" \
    | "$python" -c 'import json,sys; print(json.load(sys.stdin)["seconds_per_frame"])')
  solutions+=("peer=$out/peer.json")
  timing+=(--seconds "peer=$peer_s")
  echo "== $name: score"
  "$score" --truth "$case_dir/gt.json" --floors "${timing[@]}" --json "$out/score.json" "${solutions[@]}" \
    | tee "$out/score.txt"
  # Overlays for the contact sheet: the best solution available, on four frames.
  best=${solutions[0]#*=}
  first=$("$python" -c 'import json,sys; f=json.load(open(sys.argv[1]))["frames"]; print(f"{f[0]}-{f[-1]}")' "$case_dir/generated.json")
  nice -n 10 "$batch" render "$case_dir/shot.json" --solution "$best" --out "$out/review" --frames "$first" \
    --format jpg > "$out/render.log" 2>&1 || tail -n 5 "$out/render.log"
done

echo "== report"
"$python" bench/report/accuracy_report.py --runs "$runs" --cases "$cache/cases" --commit "$commit" \
  --reports bench/reports --batch "$batch" "${cases[@]}"
