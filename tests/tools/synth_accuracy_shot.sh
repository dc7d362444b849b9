#!/usr/bin/env bash
# synth_accuracy_shot.sh BATCH RIG OUT: the synthetic shot of the solve's convergence tests (FaceLab's own image
# model with skin's specular lobe, the default of a shot's actor, and 50 identity modes, so the rig can match it
# exactly), 24 frames at 640x480: OUT/shot/shot.json (its actor
# unknown), OUT/shot/known.json (the truth's identity and albedo), and mediapipe478's embedding calibrated on 24
# renders into $FACELAB_CACHE.
set -euo pipefail
batch=$1 rig=$2 out=$3
rm -rf "$out"
"$batch" -q synth --rig "$rig" --out "$out/shot" --frames 24 --size 640x480 --identity-modes 50 --specular 1
sed -E 's|"identity": *"unknown"|"identity": "gt.json"|' "$out/shot/shot.json" >"$out/shot/known.json"
"$batch" -q rig calibrate-landmarks "$rig" --plugin mediapipe478 --renders 24 >/dev/null
