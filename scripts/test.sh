#!/usr/bin/env bash
# Set up .venv (scripts/setup.sh), lint with ament's flake8 settings, then run the test suite.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$ROOT/scripts/setup.sh"
cd "$ROOT"
"$PF_PYTHON" -m flake8 pf_msgs_py pf_ros pf_sim_bridge tests scripts
"$PF_PYTHON" -P -m pytest -q tests "$@"  # -P: the package folders in . must not shadow the installs
