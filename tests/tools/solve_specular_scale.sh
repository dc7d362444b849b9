#!/usr/bin/env bash
# solve_specular_scale.sh BATCH DIR: solves DIR/known_actor.json with its actor's specular scale set to 0.5 (a copy of
# the shot beside it), from DIR/known/init.json, and passes when the solution records 0.5: the scale the solve
# shaded with, which `render` then uses. No stage of the default policy frees it.
set -euo pipefail
batch=$1 dir=$2
rm -rf "$dir/specular_solve"
python3 - "$dir/known_actor.json" "$dir/specular_actor.json" <<'PY'
import json, sys
shot = json.load(open(sys.argv[1]))
shot["actors"][0]["specular"] = 0.5
json.dump(shot, open(sys.argv[2], "w"), indent=2)
PY
"$batch" -q solve "$dir/specular_actor.json" --init "$dir/known/init.json" --out "$dir/specular_solve" --no-windows
python3 - "$dir/specular_solve/solution.json" <<'PY'
import json, sys
specular = json.load(open(sys.argv[1]))["actors"][0].get("specular")
print(f"the solution's specular scale: {specular}")
if specular != 0.5:
    sys.exit(f"the solution's specular scale is {specular}, the shot's 0.5")
PY
