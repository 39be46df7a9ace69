#!/usr/bin/env bash
# Create .venv when missing and install the three packages with their dependencies.
# Sourced by demo.sh, test.sh and the benchmarks; safe to run again (fast when up to date).
# Sourcing it leaves the caller's shell options as they were (the work runs in a subshell
# with `set -euo pipefail`) and only exports PF_PYTHON and the venv's bin on PATH; a failure
# returns 1 (exits 1 when run rather than sourced).
_pf_setup() (
  set -euo pipefail
  ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
  VENV="${PF_VENV:-$ROOT/.venv}"
  PY="${PYTHON:-python3}"
  make_venv() { "$PY" -m venv "$VENV" >/dev/null 2>&1; }
  if [ ! -x "$VENV/bin/python" ]; then
    echo "[setup] creating $VENV" >&2
    if ! make_venv; then
      rm -rf "$VENV"
      # Debian ships venv's pip bootstrap separately (python3-venv).
      if command -v apt-get >/dev/null && [ "$(id -u)" = 0 ]; then
        echo "[setup] installing python3-venv with apt-get" >&2
        apt-get update -qq >&2 && apt-get install -y -qq python3-venv >&2
      elif command -v apt-get >/dev/null && sudo -n true 2>/dev/null; then
        sudo apt-get update -qq >&2 && sudo apt-get install -y -qq python3-venv >&2
      fi
      make_venv || { echo "[setup] cannot create a venv with $PY; install python3-venv" >&2
                     exit 1; }
    fi
  fi
  STAMP="$VENV/.pf-installed"
  HASH="$(cat "$ROOT"/*/setup.py "$ROOT"/scripts/{requirements-dev,constraints}.txt | sha256sum \
    | cut -c1-16)"
  if [ ! -f "$STAMP" ] || [ "$(cat "$STAMP")" != "$HASH" ]; then
    echo "[setup] installing packages into $VENV (a few minutes the first time)" >&2
    # Noise dropped from pip's messages (its exit code is kept): warnings about this machine's
    # unused local indexes, and setuptools' note on every editable install that a folder named
    # like the package may shadow it (each package's folder does; the tests run with -P).
    pip_install() {
      "$VENV/bin/python" -m pip install -q -c "$ROOT/scripts/constraints.txt" "$@" 2> >(awk '
        /is ignored: it is neither/ { next }
        /BuildBackendWarning: Editable installation/ { skip = 12 }
        skip > 0 { skip--; if (/with strategy, WheelFile/) skip = 0; next }
        { print }' >&2)
    }
    pip_install --upgrade pip
    pip_install -r "$ROOT/scripts/requirements-dev.txt"
    pip_install -e "$ROOT/pf_msgs_py" -e "$ROOT/pf_ros[dds,report]" -e "$ROOT/pf_sim_bridge[bench]"
    # (pybullet announces its build time on every import: shown only if the check fails)
    check="$("$VENV/bin/python" -c "import pf_ros.loop, pf_sim_bridge.gridworld, pybullet, cyclonedds" \
      2>&1)" || { echo "$check" >&2; echo "[setup] installation failed" >&2; exit 1; }
    echo "$HASH" > "$STAMP"
  fi
)
if _pf_setup; then
  _pf_root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
  export PF_PYTHON="${PF_VENV:-$_pf_root/.venv}/bin/python"
  export PATH="${PF_VENV:-$_pf_root/.venv}/bin:$PATH"
  unset _pf_root
  unset -f _pf_setup
else
  unset -f _pf_setup
  # shellcheck disable=SC2317
  return 1 2>/dev/null || exit 1
fi
