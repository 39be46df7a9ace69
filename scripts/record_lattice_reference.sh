#!/usr/bin/env bash
# Record each posture lattice's reference model (the evaluator's) in pf_sim_bridge/data.
# Options: --sizes 13 20 (default both).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$ROOT/scripts/setup.sh"
cd "$ROOT"
exec "$PF_PYTHON" scripts/record_lattice_reference.py "$@"
