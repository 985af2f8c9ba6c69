#!/usr/bin/env bash
# Create or refresh the suite's virtual environment at .venv/ (idempotent).
# Re-installs only when requirements.txt or a package's setup files changed.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$root"
py="${PYTHON:-python3}"
if [ ! -x .venv/bin/python ]; then
    echo "[bootstrap] creating .venv with $($py --version)" >&2
    "$py" -m venv .venv
fi
stamp_now="$(cat requirements.txt src/*/setup.py src/*/setup.cfg | sha256sum | cut -d' ' -f1)"
stamp_file=.venv/.suite-stamp
if [ "$(cat "$stamp_file" 2>/dev/null || true)" != "$stamp_now" ]; then
    echo "[bootstrap] installing pinned dependencies and the three packages into .venv" >&2
    .venv/bin/python -m pip install -q --disable-pip-version-check -r requirements.txt
    .venv/bin/python -m pip install -q --disable-pip-version-check --no-deps \
        -e src/quad_msgs_tools -e src/quad_plant_sim -e src/quad_damping
    echo "$stamp_now" > "$stamp_file"
fi
