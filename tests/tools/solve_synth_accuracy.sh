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
PYTHONDONTWRITEBYTECODE=1 PYTHONPATH="$(dirname "$0")" python3 - "$out/score.json" <<'PY'
import sys
from accuracy_checks import Report
report = Report(sys.argv[1])
init, solve = report.actor("init"), report.actor("solve")
# Measured (AMD EPYC, 2 cores, PoCL): init 3.21 px, 3.62 deg, MAE 0.116, 1.04 mm aligned, 6.83 mm; solve 0.36 px,
# 0.23 deg, MAE 0.019, 0.33 mm aligned, 1.00 mm in camera space (0.86 mm of it the translation, mostly depth), 2.08
# active weights against the truth's 3.17 (ratio 1.52), with the landmarks at a tenth of their weight at full size
# (docs/formats.md "Solve policy"; with one weight at every level: 0.47 px, 0.30 deg, MAE 0.019, 0.33 mm aligned,
# 1.06 mm, ratio 1.38). The bounds are 1.5x these figures; the weight MAE's 1.5x 0.019.
report.improves(init, solve, ("reprojection_px", "rotation_deg", "weight_mae"))
report.within(init, solve, {"reprojection_px": 0.54, "rotation_deg": 0.35, "weight_mae": 0.028, "aligned_mm": 0.5,
                            "vertex_mm": 1.5})
ratio = max(solve["active"], solve["active_truth"]) / max(min(solve["active"], solve["active_truth"]), 1e-9)
print(f"active weights: solve {solve['active']:.3g}, truth {solve['active_truth']:.3g} (ratio {ratio:.3g}, bound 2.1)")
if not ratio <= 2.1:
    report.fail(f"active weights: the solve's {solve['active']:.3g} against the truth's {solve['active_truth']:.3g}")
report.finish()
PY
