#!/usr/bin/env bash
# The person-in-the-loop benchmark: scripts/teach.sh driven by single keys on a pseudo-terminal
# by a scripted person (M_E 0.25) on the 13-posture lattice; rows like the other benchmarks.
# Options: --seeds N (default 3), --first-seed S, --budget Q (answers per session, default 10),
# --competence M_E, --task TASK, --json PATH (default results/bench_teach.json).
# Each seed first waits for the executor's 1,000 triplets in the simulator (minutes).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$ROOT/scripts/setup.sh"
cd "$ROOT"
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1
exec "$PF_PYTHON" scripts/bench_teach.py "$@"
