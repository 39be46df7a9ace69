#!/usr/bin/env bash
# A whole scripted PF session as separate processes, no launch files:
#   scripts/session.sh TASK [--budget N] [--timeout S] [--seed K] [--competence M_E]
#                           [--transport auto|rclpy|dds] [--dir SESSION_DIR] [--json PATH]
# TASK: gridworld | nao_lattice13 | nao_lattice20 (parameters from config/TASK.yaml).
# Starts executor, learner and a scripted feedback node in the background (`ros2 run` when
# ROS 2 is sourced and our packages are in the workspace, else the console scripts), with
# loopback-only discovery, prints one line per query and a summary, exits 0 on success,
# non-zero on failure (1 budget spent, 3 timeout, 4 a node died), and always stops its children.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
TASK="${1:-}"
[ -n "$TASK" ] && [ "${TASK#-}" = "$TASK" ] || {
  echo "usage: $0 TASK [--budget N] [--timeout S] [--seed K] [--competence M_E]" >&2; exit 2; }
shift
BUDGET=30; TIMEOUT=300; SEED=0; COMPETENCE=""; TRANSPORT="${PF_TRANSPORT:-auto}"; DIR=""; JSON=""
while [ $# -gt 0 ]; do
  case "$1" in
    --budget) BUDGET="$2"; shift 2;;
    --timeout) TIMEOUT="$2"; shift 2;;
    --seed) SEED="$2"; shift 2;;
    --competence) COMPETENCE="$2"; shift 2;;
    --transport) TRANSPORT="$2"; shift 2;;
    --dir) DIR="$2"; shift 2;;
    --json) JSON="$2"; shift 2;;
    *) echo "session.sh: unknown option $1" >&2; exit 2;;
  esac
done
PARAMS="$ROOT/config/$TASK.yaml"
[ -f "$PARAMS" ] || { echo "session.sh: no parameter file $PARAMS" >&2; exit 2; }

if command -v ros2 >/dev/null 2>&1 && ros2 pkg prefix pf_ros >/dev/null 2>&1 \
    && [ "$TRANSPORT" != "dds" ]; then
  MODE=ros2; PY=python3
  # what `ros2 run PKG EXE` starts, exec'ed directly so that our signals reach the node
  run_node() {
    local pkg="$1" exe="$2"; shift 2
    exec "$(ros2 pkg prefix "$pkg")/lib/$pkg/$exe" "$@"
  }
else
  MODE=scripts
  # shellcheck source=setup.sh
  source "$ROOT/scripts/setup.sh"
  PY="$PF_PYTHON"
  [ "$TRANSPORT" = "auto" ] && TRANSPORT=dds
  run_node() { local pkg="$1" exe="$2"; shift 2; exec "pf-$exe" --transport "$TRANSPORT" "$@"; }
fi
export CYCLONEDDS_URI="${CYCLONEDDS_URI:-file://$ROOT/config/cyclonedds_loopback.xml}"
export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
# A private domain per session unless ROS_DOMAIN_ID is set (set it to watch with ros2 CLI).
export ROS_DOMAIN_ID="${ROS_DOMAIN_ID:-$(( RANDOM % 213 + 20 ))}"
DIR="${DIR:-$ROOT/sessions/$TASK-$(date +%Y%m%d-%H%M%S)-$$}"
mkdir -p "$DIR"
echo "session: task $TASK, budget $BUDGET queries, timeout ${TIMEOUT}s, $MODE" \
  "(transport $TRANSPORT, ROS_DOMAIN_ID $ROS_DOMAIN_ID), folder $DIR"

PIDS=()
cleanup() {
  local pid
  for pid in "${PIDS[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
  for _ in 1 2 3 4 5 6 7 8 9 10; do
    local any=0
    for pid in "${PIDS[@]}"; do kill -0 "$pid" 2>/dev/null && any=1; done
    [ "$any" = 0 ] && break
    sleep 0.2
  done
  for pid in "${PIDS[@]}"; do kill -KILL "$pid" 2>/dev/null || true; done
  for pid in "${PIDS[@]}"; do wait "$pid" 2>/dev/null || true; done
}
trap cleanup EXIT
trap 'exit 130' INT TERM

ROSARGS=(--ros-args --params-file "$PARAMS" -p "seed:=$SEED")
FB_ARGS=("${ROSARGS[@]}" -p mode:=scripted)
[ -n "$COMPETENCE" ] && FB_ARGS+=(-p "competence:=$COMPETENCE")
run_node pf_sim_bridge executor "${ROSARGS[@]}" >"$DIR/executor.log" 2>&1 &
PIDS+=($!)
run_node pf_ros learner "${ROSARGS[@]}" -p "session_dir:=$DIR" >"$DIR/learner.log" 2>&1 &
PIDS+=($!)
run_node pf_ros feedback "${FB_ARGS[@]}" >"$DIR/feedback.log" 2>&1 &
PIDS+=($!)

echo "${PIDS[*]}" > "$DIR/pids"
MON=(--budget "$BUDGET" --timeout "$TIMEOUT" --task "$TASK"
     --pids "$(IFS=,; echo "${PIDS[*]}")" --json "${JSON:-$DIR/summary.json}")
[ "$MODE" = scripts ] && MON+=(--transport "$TRANSPORT")
set +e
"$PY" "$ROOT/scripts/session_monitor.py" "${MON[@]}"
CODE=$?
set -e
if [ "$CODE" != 0 ]; then
  echo "session: failed (exit $CODE); node logs in $DIR" >&2
  tail -n 5 "$DIR"/*.log >&2 || true
fi
exit "$CODE"
