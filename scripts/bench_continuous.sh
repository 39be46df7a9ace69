#!/usr/bin/env bash
# PF on the continuous worlds: queries to success, latency, learner rollouts.
# Options: --seeds N (default 21), --first-seed S, --json PATH,
# --worlds cartpole,bicycle,nao_reach,nao_wave,nao_balance, --optimisers lspi,cmaes,
# --settings 1,0.25, --budget Q, --processes P, --model-processes P (humanoid rollouts),
# --model-budget N (humanoid rollouts per optimise call), --bicycle-features quadratic|bumps.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$ROOT/scripts/setup.sh"
cd "$ROOT"
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1
exec "$PF_PYTHON" scripts/bench_continuous.py "$@"
