#!/usr/bin/env bash
# Probe the runs that end short of success: which answers would lift them
# (docs/learner_experiments.md).
# Options: --world gridworld|lattice13|lattice20, --targets corner|random (gridworld) or
# POSTURE|all (lattices, replayed from the reference model), --seeds N (default 42),
# --first-seed S, --budget Q, --answers K (default 30), --user-competence M,
# --duel-competences M1,M2,.., --duel-runs N (default 2000), --set KEY=VALUE, --json PATH.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$ROOT/scripts/setup.sh"
cd "$ROOT"
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1
exec "$PF_PYTHON" scripts/probe_plateau.py "$@"
