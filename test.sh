#!/usr/bin/env bash
# The suite's test command: bootstrap .venv (and the headless Chromium the report test
# renders with), then run every test, integration tests included.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
"$root/scripts/bootstrap.sh"
if ! command -v chromium >/dev/null 2>&1 && command -v apt-get >/dev/null 2>&1 && [ "$(id -u)" = 0 ]; then
    echo "[test] installing Debian's chromium for the HTML report test" >&2
    (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium >/dev/null) \
        || echo "[test] chromium could not be installed; the report-rendering test will fail" >&2
fi
cd "$root"
exec .venv/bin/python -m pytest "$@"
