#!/usr/bin/env bash
# solve_synth_unknown.sh BATCH SCORE SHOTS: the solve's convergence for an unknown actor (identity and albedo solved)
# on synth_accuracy_shot.sh's shot in SHOTS, starting from the landmark init with mediapipe478. Passes when the solve
# improves on the init in the shape (the error after a similarity alignment), reprojection and rotation, when its
# shape beats the mean identity's at the true pose and weights (the identity was solved), and stays within the
# bounds below: 1.5x what this code measured (see the issue 11 note). Issue 11's 1.5 mm is not met yet.
# The depth/scale part (the translation) is printed, not bounded: a larger face farther away looks nearly the same,
# and on the shots of seeds 2 and 3 it is 53-59 mm against this shot's 3.6-4.5 mm.
set -euo pipefail
batch=$1 score=$2 out=$3
rm -rf "$out/solve_unknown" "$out/score_unknown.json"
"$batch" -q solve "$out/shot/shot.json" --out "$out/solve_unknown" --plugin mediapipe478
"$score" --truth "$out/shot/gt.json" --floors --json "$out/score_unknown.json" init="$out/solve_unknown/landmarks/init.json" \
  solve="$out/solve_unknown/solution.json"
PYTHONDONTWRITEBYTECODE=1 PYTHONPATH="$(dirname "$0")" python3 - "$out/score_unknown.json" <<'PY'
import sys
from accuracy_checks import Report
report = Report(sys.argv[1])
init, solve, mean_identity = report.actor("init"), report.actor("solve"), report.actor("floor: mean identity")
# Measured (AMD EPYC, 2 cores, PoCL): init 3.63 mm aligned, 3.88 px, 3.28 deg, MAE 0.094, 7.5 mm translation, 6.63 mm;
# solve (closed-form albedo, coarse levels as the face sees them, the bench's Huber scale 0.02 and sparsity 0.007)
# 2.61 mm aligned, 2.30 px, 1.26 deg, MAE 0.022, 4.5 mm translation, 4.84 mm in camera space (with Huber 0.05 and
# sparsity 0.01: 2.62 mm, 2.17 px, 0.90 deg, MAE 0.024, 2.7 mm translation); the mean identity at the true pose and
# weights 2.84 mm aligned. The rotation bound is 1.5x 1.26 deg. With the landmarks at a tenth of their weight at
# full size: 2.55 mm aligned, 2.21 px, 1.19 deg, MAE 0.023, 3.7 mm translation, 4.05 mm in camera space.
report.improves(init, solve, ("aligned_mm", "reprojection_px", "rotation_deg"))
print(f"aligned_mm: the mean identity at the true pose and weights {mean_identity['aligned_mm']:.4g}")
if not solve["aligned_mm"] < mean_identity["aligned_mm"]:
    report.fail(f"aligned_mm: the solve ({solve['aligned_mm']:.4g}) does not beat the mean identity at the true pose "
                f"and weights ({mean_identity['aligned_mm']:.4g}): the identity was not solved")
report.within(init, solve, {"aligned_mm": 3.80, "reprojection_px": 3.32, "rotation_deg": 1.9, "weight_mae": 0.032})
print(f"depth/scale part: translation init {init['translation_mm']:.4g} mm, solve {solve['translation_mm']:.4g} mm; "
      f"camera-space error init {init['vertex_mm']:.4g} mm, solve {solve['vertex_mm']:.4g} mm (not bounded)")
report.finish()
PY
