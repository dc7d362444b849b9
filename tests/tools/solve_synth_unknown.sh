#!/usr/bin/env bash
# solve_synth_unknown.sh BATCH SCORE SHOTS: the solve's convergence for an unknown actor (identity and albedo solved)
# on synth_accuracy_shot.sh's shot in SHOTS, starting from the landmark init with mediapipe478. Passes when the solve
# improves on the init in the shape (the error after a similarity alignment), reprojection and rotation, when its
# shape beats the mean identity's at the true pose and weights (the identity was solved), meets issue 11's 1.5 mm
# for the shape, and stays within 1.5x what this code measured (see the issue 11 note) in reprojection, rotation
# and weight MAE.
# The depth/scale part (the translation) is printed, not bounded: a larger face farther away looks nearly the same,
# and on the shots of seeds 2 and 3 it is 38-40 mm against this shot's 17 mm.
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
# Measured (AMD EPYC, 2 cores, PoCL) on this shot (skin's specular lobe): init 3.88 mm aligned, 3.90 px, 3.43 deg,
# MAE 0.107, 8.6 mm translation, 8.58 mm; solve 1.16 mm aligned, 1.09 px, 1.24 deg, MAE 0.022, 6.8 mm translation,
# 6.65 mm in camera space, with the identity solved before the albedo and with the pose held (docs/design.md §6,
# "Identity, pose held"; the policy before it: 2.01 mm, 2.04 px, 1.94 deg, MAE 0.025, 16.9 mm). The bounds other
# than the shape's are 1.5x the solve's figures.
report.improves(init, solve, ("aligned_mm", "reprojection_px", "rotation_deg"))
print(f"aligned_mm: the mean identity at the true pose and weights {mean_identity['aligned_mm']:.4g}")
if not solve["aligned_mm"] < mean_identity["aligned_mm"]:
    report.fail(f"aligned_mm: the solve ({solve['aligned_mm']:.4g}) does not beat the mean identity at the true pose "
                f"and weights ({mean_identity['aligned_mm']:.4g}): the identity was not solved")
report.within(init, solve, {"aligned_mm": 1.5, "reprojection_px": 1.63, "rotation_deg": 1.86, "weight_mae": 0.033})
print(f"depth/scale part: translation init {init['translation_mm']:.4g} mm, solve {solve['translation_mm']:.4g} mm; "
      f"camera-space error init {init['vertex_mm']:.4g} mm, solve {solve['vertex_mm']:.4g} mm (not bounded)")
report.finish()
PY
