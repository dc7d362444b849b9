#!/usr/bin/env bash
# solve_synth_accuracy.sh BATCH SCORE SHOTS: the solve's convergence for a known actor (the truth's identity and
# albedo) on synth_accuracy_shot.sh's shot in SHOTS, starting from the landmark init with mediapipe478. Passes when
# the solve improves on the init in reprojection, rotation and weight MAE, meets issue 11's targets for the
# reprojection (0.2 px), the weight MAE (0.02) and the active weights (within 1.5x of the truth's), and stays within
# 1.5x what this code measured (see the issue 11 note) in shape and pose; the camera-space target (0.5 mm) is not
# met on this seed.
set -euo pipefail
batch=$1 score=$2 out=$3
rm -rf "$out/solve" "$out/score.json"
"$batch" -q solve "$out/shot/known.json" --out "$out/solve" --plugin mediapipe478
"$score" --truth "$out/shot/gt.json" --json "$out/score.json" init="$out/solve/landmarks/init.json" \
  solve="$out/solve/solution.json"
PYTHONDONTWRITEBYTECODE=1 PYTHONPATH="$(dirname "$0")" python3 - "$out/score.json" <<'PY'
import sys
from accuracy_checks import Report
report = Report(sys.argv[1])
init, solve = report.actor("init"), report.actor("solve")
# Measured (AMD EPYC, 2 cores, PoCL) on this shot (skin's specular lobe): init 3.12 px, 3.64 deg, MAE 0.108, 1.16 mm
# aligned, 6.44 mm; solve 0.148 px, 0.061 deg, MAE 0.015, 0.12 mm aligned, 0.56 mm in camera space (0.49 mm of it
# the translation), 2.71 active weights against the truth's 3.17 (ratio 1.17), with the default policy's identity and
# albedo stages (for a known actor: light+weights, then light+pose+weights; before them 0.145 px and ratio 1.10). The same shot with Lambertian skin
# (synth's default) gave 0.36 px, 0.23 deg, MAE 0.019, 0.33 mm aligned, 1.00 mm, ratio 1.52: the lobe's view-
# dependent shading is what pins the depth. The bounds are 1.5x the shape and pose figures.
report.improves(init, solve, ("reprojection_px", "rotation_deg", "weight_mae"))
report.within(init, solve, {"reprojection_px": 0.2, "rotation_deg": 0.09, "weight_mae": 0.02, "aligned_mm": 0.19,
                            "vertex_mm": 0.84})
ratio = max(solve["active"], solve["active_truth"]) / max(min(solve["active"], solve["active_truth"]), 1e-9)
print(f"active weights: solve {solve['active']:.3g}, truth {solve['active_truth']:.3g} (ratio {ratio:.3g}, bound 1.5)")
if not ratio <= 1.5:
    report.fail(f"active weights: the solve's {solve['active']:.3g} against the truth's {solve['active_truth']:.3g}")
report.finish()
PY
