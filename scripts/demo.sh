#!/usr/bin/env bash
# Set up .venv (scripts/setup.sh) and run the main job: a scripted PF session on the 13-posture
# humanoid lattice, as three separate processes (scripts/session.sh; arguments pass through).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$ROOT/scripts/setup.sh"
exec "$ROOT/scripts/session.sh" nao_lattice13 "$@"
