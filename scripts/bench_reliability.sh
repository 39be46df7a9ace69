#!/usr/bin/env bash
# Reliability benchmark over the dds node graph: the learner SIGKILLed at random points, every
# subset of the nodes killed and restarted, executor failover, a malformed-input corpus, resume
# time at 1,000 answers and a 2,000-answer soak (latency p99, learner memory growth).
#   scripts/bench_reliability.sh [--kills 10] [--failovers 3] [--flood 200]
#                                [--soak-answers 2000] [--resume-at 1000] [--only SECTIONS]
#                                [--json PATH]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck source=setup.sh
source "$ROOT/scripts/setup.sh"
export CYCLONEDDS_URI="${CYCLONEDDS_URI:-file://$ROOT/config/cyclonedds_loopback.xml}"
exec "$PF_PYTHON" "$ROOT/scripts/bench_reliability.py" "$@"
