#!/usr/bin/env bash
# PF on the paper's gridworld: queries to success, utility curves, user error, latency.
# Options: --seeds N (default 21), --first-seed S, --targets corner|random, --budget Q
# (default 60), --json PATH, --plots PREFIX, --only SETTINGS, --oracle, --ties, --set KEY=VALUE.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$ROOT/scripts/setup.sh"
cd "$ROOT"
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1
exec "$PF_PYTHON" scripts/bench_gridworld.py "$@"
