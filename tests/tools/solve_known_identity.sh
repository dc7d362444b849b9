#!/usr/bin/env bash
# solve_known_identity.sh BATCH DIR: solves DIR/known_actor.json (the init's synthetic shot with its ground truth as
# a known identity of every rig mode, more than the solver's) from DIR/known/init.json, and passes when the
# solution keeps that identity whole: a known identity is not cut to the modes the solver would solve for.
set -euo pipefail
batch=$1 dir=$2
rm -rf "$dir/known_solve"
"$batch" -q solve "$dir/known_actor.json" --init "$dir/known/init.json" --out "$dir/known_solve" --no-windows
python3 - "$dir/gt.json" "$dir/known_solve/solution.json" <<'PY'
import json, sys
truth = json.load(open(sys.argv[1]))["actors"][0]["identity"]
solved = json.load(open(sys.argv[2]))["actors"][0]["identity"]
print(f"identity modes: truth {len(truth)}, solution {len(solved)}")
if len(solved) != len(truth):
    sys.exit(f"the solution has {len(solved)} identity weights, the known identity {len(truth)}")
worst = max(abs(a - b) for a, b in zip(truth, solved))
if worst > 1e-6:
    sys.exit(f"the known identity moved by up to {worst}")
PY
