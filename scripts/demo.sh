#!/usr/bin/env bash
# Set up .venv (scripts/setup.sh) and run the main job: a scripted PF session.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$ROOT/scripts/setup.sh"
cd "$ROOT"
exec "$PF_PYTHON" scripts/demo_gridworld.py "$@"
