#!/usr/bin/env bash
# Learner latency per query as the archive of answers grows (t) and as D grows; memory.
# Options: --answers 10,100,1000 --dims 5,25,100 --queries N --json PATH.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$ROOT/scripts/setup.sh"
cd "$ROOT"
export OMP_NUM_THREADS=1 OPENBLAS_NUM_THREADS=1 MKL_NUM_THREADS=1
exec "$PF_PYTHON" scripts/bench_growth.py "$@"
