#!/usr/bin/env bash
# solve_synth_accuracy.sh BATCH SCORE SHOTS: the solve's convergence for a known actor (the truth's identity and
# albedo) on synth_accuracy_shot.sh's shot in SHOTS, starting from the landmark init with mediapipe478. Passes when
# the solve improves on the init in reprojection, rotation and weight MAE, and stays within the bounds below: 1.5x
# what this code measured (see the issue 11 note), which are not yet issue 11's targets (0.5 mm, 0.2 px, 0.02).
set -euo pipefail
batch=$1 score=$2 out=$3
rm -rf "$out/solve" "$out/score.json"
"$batch" -q solve "$out/shot/known.json" --out "$out/solve" --plugin mediapipe478
"$score" --truth "$out/shot/gt.json" --json "$out/score.json" init="$out/solve/landmarks/init.json" \
  solve="$out/solve/solution.json"
python3 - "$out/score.json" <<'PY'
import json, sys
doc = json.load(open(sys.argv[1]))
def find(node, label):
    # The scorer's report (facelab.accuracy/1): per solution label, its actors' figures.
    for s in doc["scores"]:
        if s["label"] == label:
            return s["actors"][0]
    raise SystemExit("no solution " + label)
init, solve = find(doc, "init"), find(doc, "solve")
# Measured (AMD EPYC, 2 cores, PoCL): init 3.22 px, 3.62 deg, MAE 0.116, 1.04 mm aligned, 6.84 mm; solve 0.38 px,
# 0.19 deg, MAE 0.019, 0.36 mm aligned, 1.15 mm in camera space (0.9 mm of it the translation, mostly depth), 2.25
# active weights against the truth's 3.17 (ratio 1.41).
bounds = {"reprojection_px": 0.57, "rotation_deg": 0.29, "weight_mae": 0.028, "aligned_mm": 0.54, "vertex_mm": 1.72}
failed = []
for key in ("reprojection_px", "rotation_deg", "weight_mae"):
    if not solve[key] < init[key]:
        failed.append(f"{key}: the solve ({solve[key]:.4g}) does not improve on the init ({init[key]:.4g})")
for key, bound in bounds.items():
    print(f"{key}: init {init[key]:.4g}, solve {solve[key]:.4g} (bound {bound})")
    if not solve[key] <= bound:
        failed.append(f"{key}: {solve[key]:.4g} > {bound}")
ratio = max(solve["active"], solve["active_truth"]) / max(min(solve["active"], solve["active_truth"]), 1e-9)
print(f"active weights: solve {solve['active']:.3g}, truth {solve['active_truth']:.3g} (ratio {ratio:.3g}, bound 2.1)")
if not ratio <= 2.1:
    failed.append(f"active weights: the solve's {solve['active']:.3g} against the truth's {solve['active_truth']:.3g}")
if failed:
    print("\n".join(failed))
    sys.exit(1)
PY
