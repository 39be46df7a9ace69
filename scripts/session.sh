#!/usr/bin/env bash
# A whole scripted PF session as separate processes, no launch files:
#   scripts/session.sh TASK [--budget N] [--timeout S] [--seed K] [--competence M_E]
#                           [--learner-competence M_A] [--confirm K]
#                           [--transport auto|rclpy|dds] [--dir SESSION_DIR] [--json PATH]
#                           [--learner-param NAME:=VALUE ...]
# TASK: gridworld | cartpole | bicycle | nao_lattice13 | nao_lattice20 | nao_reach | nao_wave | nao_balance
# (parameters from config/TASK.yaml). --learner-param overrides one learner parameter (again
# for more), e.g. --learner-param 'optimiser_options:="{budget: 24}"' for a quick session
# (a YAML string: quoted inside, as ros2 run would need it).
# --competence sets M_E, the competence of the *scripted user* (how noisy its answers are);
# --learner-competence sets M_A, the competence the *learner assumes* (0: learned online);
# both default to the task file's values.
# Starts executor, learner and a scripted feedback node in the background (scripts/launch.sh),
# prints one line per query and a summary, exits 0 on success (the recommendation within the
# success tolerance for --confirm K queries in a row, default 1), non-zero on failure (1 budget
# spent, 3 timeout, 4 a node died), and always stops its children.
set -euo pipefail
# shellcheck source=launch.sh
source "$(dirname "${BASH_SOURCE[0]}")/launch.sh"
TASK="${1:-}"
pf_task_or_help "TASK [--budget N] [--timeout S] [--seed K] [--competence M_E] \
[--learner-competence M_A] [--confirm K] [--transport T] [--dir DIR] [--json PATH] [--learner-param NAME:=VALUE]" "$TASK"
shift
BUDGET=30; TIMEOUT=300; SEED=0; COMPETENCE=""; LEARNER_COMPETENCE=""; CONFIRM=1
TRANSPORT="${PF_TRANSPORT:-auto}"; DIR=""; JSON=""; LEARNER_EXTRA=()
while [ $# -gt 0 ]; do
  case "$1" in --*) pf_need_value "$1" $#;; esac
  case "$1" in
    --budget) BUDGET="$2"; shift 2;;
    --timeout) TIMEOUT="$2"; shift 2;;
    --seed) SEED="$2"; shift 2;;
    --competence) COMPETENCE="$2"; shift 2;;
    --learner-competence) LEARNER_COMPETENCE="$2"; shift 2;;
    --confirm) CONFIRM="$2"; shift 2;;
    --transport) TRANSPORT="$2"; shift 2;;
    --dir) DIR="$2"; shift 2;;
    --json) JSON="$2"; shift 2;;
    --learner-param) LEARNER_EXTRA+=(-p "$2"); shift 2;;
    *) echo "session.sh: unknown option $1" >&2; exit 2;;
  esac
done
pf_check_int --budget "$BUDGET" 1
pf_check_int --seed "$SEED" 0
pf_check_int --confirm "$CONFIRM" 1
pf_check_positive --timeout "$TIMEOUT"
[ -z "$COMPETENCE" ] || pf_check_positive --competence "$COMPETENCE"
[ -z "$LEARNER_COMPETENCE" ] || pf_check_competence --learner-competence "$LEARNER_COMPETENCE"
pf_launch_init "$TASK" "$TRANSPORT" "$DIR"
echo "session: task $TASK, budget $BUDGET queries, timeout ${TIMEOUT}s, $MODE" \
  "(transport $TRANSPORT, ROS_DOMAIN_ID $ROS_DOMAIN_ID), folder $DIR"

ROSARGS=(--ros-args --params-file "$PARAMS" -p "seed:=$SEED")
FB_ARGS=("${ROSARGS[@]}" -p mode:=scripted)
[ -n "$COMPETENCE" ] && FB_ARGS+=(-p "competence:=$(pf_double "$COMPETENCE")")
LEARNER_ARGS=("${ROSARGS[@]}" -p "session_dir:=$DIR")
[ -n "$LEARNER_COMPETENCE" ] && LEARNER_ARGS+=(-p "competence:=$(pf_double "$LEARNER_COMPETENCE")")
[ ${#LEARNER_EXTRA[@]} -gt 0 ] && LEARNER_ARGS+=("${LEARNER_EXTRA[@]}")
pf_start executor pf_sim_bridge executor "${ROSARGS[@]}"
pf_start learner pf_ros learner "${LEARNER_ARGS[@]}"
pf_start feedback pf_ros feedback "${FB_ARGS[@]}"

MON=(--budget "$BUDGET" --timeout "$TIMEOUT" --task "$TASK" --confirm "$CONFIRM" --dir "$DIR"
     --pids "$(IFS=,; echo "${PIDS[*]}")" --json "${JSON:-$DIR/summary.json}")
[ "$MODE" = scripts ] && MON+=(--transport "$TRANSPORT")
set +e
# the monitor ends itself at --timeout; `timeout` is the guard should it hang in the middleware
timeout --foreground -k 10 "$((${TIMEOUT%.*} + 60))" "$PY" "$ROOT/scripts/session_monitor.py" "${MON[@]}"
CODE=$?
set -e
if [ "$CODE" = 124 ] || [ "$CODE" = 137 ]; then
  echo "session: the monitor hung past its timeout and was stopped" >&2
  CODE=3
fi
if [ "$CODE" != 0 ]; then
  echo "session: failed (exit $CODE); node logs in $DIR" >&2
  tail -n 5 "$DIR"/*.log >&2 || true
fi
exit "$CODE"
