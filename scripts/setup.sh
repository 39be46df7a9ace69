#!/usr/bin/env bash
# Create .venv when missing and install the three packages with their dependencies.
# Sourced by demo.sh, test.sh and the benchmarks; safe to run again (fast when up to date).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="${PF_VENV:-$ROOT/.venv}"
PY="${PYTHON:-python3}"
if [ ! -x "$VENV/bin/python" ]; then
  echo "[setup] creating $VENV" >&2
  "$PY" -m venv "$VENV"
fi
STAMP="$VENV/.pf-installed"
HASH="$(cat "$ROOT"/*/setup.py "$ROOT/scripts/requirements-dev.txt" | sha256sum | cut -c1-16)"
if [ ! -f "$STAMP" ] || [ "$(cat "$STAMP")" != "$HASH" ]; then
  echo "[setup] installing packages into $VENV" >&2
  "$VENV/bin/python" -m pip install -q --upgrade pip >&2
  "$VENV/bin/python" -m pip install -q -r "$ROOT/scripts/requirements-dev.txt" >&2
  "$VENV/bin/python" -m pip install -q -e "$ROOT/pf_msgs_py" -e "$ROOT/pf_ros[dds]" \
    -e "$ROOT/pf_sim_bridge" >&2
  echo "$HASH" > "$STAMP"
fi
export PF_PYTHON="$VENV/bin/python"
export PATH="$VENV/bin:$PATH"
