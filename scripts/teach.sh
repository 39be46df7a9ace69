#!/usr/bin/env bash
# Teach the robot yourself: the PF graph with you answering in this terminal.
#   scripts/teach.sh TASK [--dir SESSION_DIR] [--seed K] [--learner-competence M_A]
#                         [--transport auto|rclpy|dds] [--no-render]
# TASK: nao_lattice13 | nao_lattice20 | gridworld | cartpole | bicycle | nao_reach | nao_wave |
# nao_balance (parameters from config/TASK.yaml).
# Starts the executor and the learner in the background (logs in the session folder) and the
# feedback node in terminal mode in the foreground: single keys n (new better), b (best
# stays), t (tie), s (skip), u (undo), r (replay), q (quit). Demonstrations are rendered to
# SESSION_DIR/render; each question names its side-by-side GIF and shows both runs as text
# (a map, a summary or the postures taken). Give the same --dir again to resume a session.
# A second terminal answers with
# `pf-say --session SESSION_DIR new` (or `source SESSION_DIR/pf.env` then `pf-say new`).
set -euo pipefail
# shellcheck source=launch.sh
source "$(dirname "${BASH_SOURCE[0]}")/launch.sh"
TASK="${1:-}"
pf_task_or_help "TASK [--dir DIR] [--seed K] [--learner-competence M_A] [--transport T] \
[--no-render]" "$TASK"
shift
SEED=0; LEARNER_COMPETENCE=""; TRANSPORT="${PF_TRANSPORT:-auto}"; DIR=""; RENDER=1
while [ $# -gt 0 ]; do
  case "$1" in --seed|--learner-competence|--transport|--dir) pf_need_value "$1" $#;; esac
  case "$1" in
    --seed) SEED="$2"; shift 2;;
    --learner-competence) LEARNER_COMPETENCE="$2"; shift 2;;
    --transport) TRANSPORT="$2"; shift 2;;
    --dir) DIR="$2"; shift 2;;
    --no-render) RENDER=0; shift;;
    *) echo "teach.sh: unknown option $1" >&2; exit 2;;
  esac
done
pf_check_int --seed "$SEED" 0
[ -z "$LEARNER_COMPETENCE" ] || pf_check_competence --learner-competence "$LEARNER_COMPETENCE"
pf_launch_init "$TASK" "$TRANSPORT" "$DIR"
RESUME=""
[ -f "$DIR/session.sqlite" ] && RESUME=" (resuming)"
echo "teach: task $TASK, $MODE (transport $TRANSPORT, ROS_DOMAIN_ID $ROS_DOMAIN_ID)," \
  "folder $DIR$RESUME"
echo "teach: from another terminal: pf-say --session $DIR new   (or: source $DIR/pf.env)"

ROSARGS=(--ros-args --params-file "$PARAMS" -p "seed:=$SEED")
EXEC_ARGS=("${ROSARGS[@]}")
FB_ARGS=("${ROSARGS[@]}" -p mode:=terminal)
if [ "$RENDER" = 1 ]; then
  EXEC_ARGS+=(-p "render_dir:=$DIR/render")
  FB_ARGS+=(-p "render_dir:=$DIR/render")
fi
LEARNER_ARGS=("${ROSARGS[@]}" -p "session_dir:=$DIR")
[ -n "$LEARNER_COMPETENCE" ] && LEARNER_ARGS+=(-p "competence:=$(pf_double "$LEARNER_COMPETENCE")")
pf_start executor pf_sim_bridge executor "${EXEC_ARGS[@]}"
pf_start learner pf_ros learner "${LEARNER_ARGS[@]}"
# keeps scores and beliefs in the session's store for pf-report
MON=(--record-only --dir "$DIR" --task "$TASK")
[ "$MODE" = scripts ] && MON+=(--transport "$TRANSPORT")
setsid "$PY" "$ROOT/scripts/session_monitor.py" "${MON[@]}" >"$DIR/monitor.log" 2>&1 &
PIDS+=($!)
pf_watch
set +e
pf_run pf_ros feedback "${FB_ARGS[@]}" 2>"$DIR/feedback.log"
CODE=$?
set -e
if [ "$CODE" != 0 ] && [ "$CODE" != 130 ]; then
  echo "teach: the feedback node stopped (exit $CODE); its log ends: $(pf_log_end feedback)" >&2
fi
echo "teach: report: pf-report $DIR   (node logs in $DIR)"
exit "$CODE"
