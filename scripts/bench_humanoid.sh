#!/usr/bin/env bash
# Humanoid benchmark: executor throughput vs bare stepSimulation, PF queries to success on the
# 13- and 20-posture lattices, learner latency. Options: --seeds N --json PATH (and see --help).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$ROOT/scripts/setup.sh"
cd "$ROOT"
exec "$PF_PYTHON" scripts/bench_humanoid.py "$@"
