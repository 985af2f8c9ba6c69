#!/usr/bin/env bash
# The suite's main job: bootstrap .venv, then run the default closed-loop scenario.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
"$root/scripts/bootstrap.sh"
export PATH="$root/.venv/bin:$PATH"
cd "$root"
exec quad-bringup "$@"
