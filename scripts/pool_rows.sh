#!/usr/bin/env bash
# Pool benchmark rows over several JSON files (e.g. seed halves), with 95% intervals.
#   scripts/pool_rows.sh A.json B.json [...] [--json PATH]
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
# shellcheck source=setup.sh
source "$ROOT/scripts/setup.sh"
exec "$PF_PYTHON" "$ROOT/scripts/pool_rows.py" "$@"
