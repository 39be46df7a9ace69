#!/usr/bin/env bash
# Set up .venv (scripts/setup.sh), lint with ament's flake8 settings, then run the test suite.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$ROOT/scripts/setup.sh"
cd "$ROOT"
# A virtual display for the PyBullet GUI-mode test (skipped where it cannot be installed).
if ! command -v xvfb-run >/dev/null && command -v apt-get >/dev/null && [ "$(id -u)" = 0 ]; then
  echo "[test] installing xvfb with apt-get" >&2
  { apt-get install -y -qq xvfb || { apt-get update -qq && apt-get install -y -qq xvfb; }; } \
    >/dev/null 2>&1 || echo "[test] xvfb not installed: the GUI-mode test will be skipped" >&2
fi
# Headless Chromium for the report-page test (skipped where it cannot be installed).
if ! command -v chromium >/dev/null && command -v apt-get >/dev/null && [ "$(id -u)" = 0 ]; then
  echo "[test] installing chromium with apt-get (once; about a minute)" >&2
  { apt-get install -y -qq chromium || { apt-get update -qq && apt-get install -y -qq chromium; }; } \
    >/dev/null 2>&1 || echo "[test] chromium not installed: the report-page test will be skipped" >&2
fi
"$PF_PYTHON" -m flake8 pf_msgs_py pf_ros pf_sim_bridge tests scripts
"$PF_PYTHON" -P -m pytest -q tests "$@"  # -P: the package folders in . must not shadow the installs
