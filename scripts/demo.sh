#!/usr/bin/env bash
# Set up .venv (scripts/setup.sh) and run the main job: a scripted PF session on the 13-posture
# humanoid lattice, as three separate processes (scripts/session.sh; arguments pass through).
# It prints what the nodes are doing from the start (the executor first explores 1,000 random
# moves in the simulator: about half a minute here), then one line per answer. It stops when the
# recommendation has been within 5% of the optimum for 3 answers in a row (--confirm 3): the
# README's success definition ("stays there for the rest of the run") checked over those 3,
# and says so; it fails (exit 1) when 20 answers pass without that.
# Usage: scripts/demo.sh [session.sh options, e.g. --seed 3 --transport dds]
set -euo pipefail
case "${1:-}" in -h|--help)  # this comment block is the help
  sed -n '2,/^[^#]/p' "$0" | sed -e '/^[^#]/d' -e 's/^# \{0,1\}//'; exit 0;; esac
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$ROOT/scripts/setup.sh"
exec "$ROOT/scripts/session.sh" nao_lattice13 --budget 20 --confirm 3 --timeout 900 "$@"
