#!/usr/bin/env bash
# The accuracy benchmark's Python side (docs/benchmarks.md): a venv in bench/.venv (git-ignored) with
# Mitsuba 3 (the path tracer of bench/gt/), NumPy, OpenCV (the peer's blendshape model and PnP) and
# matplotlib (the report's plots), all from PyPI. Idempotent; the README's set-up (scripts/setup.sh) comes first.
set -euo pipefail
cd "$(dirname "$0")"
venv=.venv
packages=(mitsuba==3.9.1 numpy matplotlib opencv-python-headless)
# Debian's Python (the pyenv or conda one a developer may have first on PATH is not on CI's machines).
python=/usr/bin/python3
if ! "$python" -c 'import ensurepip' 2>/dev/null; then
  sudo=; [ "$(id -u)" -eq 0 ] || sudo=sudo
  $sudo apt-get install -y --no-install-recommends python3-venv
fi
if [ ! -x "$venv/bin/python" ]; then
  "$python" -m venv "$venv"
fi
if ! "$venv/bin/python" -c 'import mitsuba, numpy, matplotlib, cv2' 2>/dev/null; then
  nice -n 15 "$venv/bin/pip" install --quiet --upgrade pip
  nice -n 15 "$venv/bin/pip" install --quiet "${packages[@]}"
fi
"$venv/bin/python" -c 'import mitsuba, cv2; print("bench/setup.sh: Mitsuba", mitsuba.__version__, "OpenCV", cv2.__version__, "in bench/.venv")'
