#!/usr/bin/env bash
# with_known_identity.sh SHOT SOLUTION OUT: writes OUT, a copy of SHOT (beside it) whose unknown actors
# take their identity from SOLUTION (a path relative to OUT's folder): the known-actor form of a shot.
set -euo pipefail
sed -E "s|\"identity\": *\"unknown\"|\"identity\": \"$2\"|" "$1" >"$3"
grep -q "\"identity\": \"$2\"" "$3"
