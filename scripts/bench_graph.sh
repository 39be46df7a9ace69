#!/usr/bin/env bash
# Node-graph overhead benchmark: the same scripted session over the dds node graph and in one
# process (wall-time ratio, target <= 1.3), and message round-trip latency between nodes.
#   scripts/bench_graph.sh [--task gridworld] [--queries 100] [--repeat 3] [--rtt-samples 500]
#                          [--json PATH]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck source=setup.sh
source "$ROOT/scripts/setup.sh"
export CYCLONEDDS_URI="${CYCLONEDDS_URI:-file://$ROOT/config/cyclonedds_loopback.xml}"
exec "$PF_PYTHON" "$ROOT/scripts/bench_graph.py" "$@"
