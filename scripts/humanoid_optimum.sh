#!/usr/bin/env bash
# Record the continuous humanoid tasks' optima (a long CMA-ES run on the hidden utility) in
# pf_sim_bridge/pf_sim_bridge/data/humanoid_optima.json. Options: --tasks reach,wave,balance,
# --duration S, --evals N, --random N, --processes P, --seed K.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$ROOT/scripts/setup.sh"
cd "$ROOT"
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1
exec "$PF_PYTHON" scripts/humanoid_optimum.py "$@"
