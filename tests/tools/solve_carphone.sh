#!/usr/bin/env bash
# solve_carphone.sh BATCH RIG SHOT OUT: the solve on real footage, carphone's first 12 frames: no frame fails, and
# the photometric RMS in the face after the solve is below 0.85 of the landmark init's (seen with the solved
# albedo and light). The run-shot.sh run over all 120 frames measured 0.627 (0.0813 -> 0.0510); these 12 frames
# measure 0.42 (0.0848 -> 0.0356).
set -euo pipefail
batch=$1 rig=$2 shot=$3 out=$4
rm -rf "$out"
"$batch" -q rig calibrate-landmarks "$rig" --plugin mediapipe478 --renders 24 >/dev/null
log=$("$batch" -q solve "$shot" --out "$out" --frames 1-12 --no-windows 2>&1)
printf '%s\n' "$log"
printf '%s\n' "$log" | grep -Eq "^solved 12 \(actor, frame\) pairs into" || { echo "not every frame solved"; exit 1; }
ratio=$(printf '%s\n' "$log" | sed -nE 's/.*photometric RMS .*\(ratio ([0-9.]+)\).*/\1/p')
python3 -c "import sys; r = float('$ratio'); print('ratio', r); sys.exit(0 if r < 0.85 else 1)"
