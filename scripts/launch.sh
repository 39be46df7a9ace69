# shellcheck shell=bash
# The one launcher of scripts/session.sh and scripts/teach.sh (sourced, not run):
#   pf_launch_init TASK TRANSPORT DIR   chooses how nodes run (`ros2 run` when ROS 2 is sourced
#                                       and our packages are in the workspace, else the console
#                                       scripts over dds), the discovery settings (loopback
#                                       only, a free ROS_DOMAIN_ID in 1..101 unless one is
#                                       set: pf_ros.domain), the
#                                       session folder, and writes DIR/pf.env for a second
#                                       terminal (`pf-say --session DIR new`).
#   pf_start NAME PKG EXE ARGS...       starts a node in the background, log in DIR/NAME.log
#   pf_run PKG EXE ARGS...              runs a node in the foreground (this terminal)
#   pf_task_or_help USAGE ARG           exits 0 printing the script's header (ARG -h, --help),
#                                       2 printing USAGE unless ARG is a task name
#   pf_need_value OPTION ARGC           exits 2 unless the option has a value after it
#   pf_check_int OPTION VALUE MIN       exits 2 unless VALUE is a whole number >= MIN
#   pf_check_number OPTION VALUE        exits 2 unless VALUE is a number
#   pf_check_positive OPTION VALUE      exits 2 unless VALUE is a number > 0
#   pf_check_competence OPTION VALUE    exits 2 unless VALUE is a number >= 0
#   pf_double VALUE                     VALUE as a ROS double literal (1 -> 1.0: -p x:=1 is
#                                       an integer, which a double parameter refuses)
#   pf_log_end NAME                     the last non-empty line of DIR/NAME.log
#   pf_watch                            tells this terminal, once, when a node pf_start started
#                                       is gone, with its log's last line (a person should
#                                       never wait on a node that is not there)
# Sets ROOT, MODE, PY, PARAMS, DIR, TRANSPORT, PIDS; on exit every started node is stopped.
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"

# Options are checked before any node starts, so that a typo costs no session.
pf_task_or_help() {
  case "$2" in
    -h|--help)  # the comment block under the shebang is the script's help
      sed -n '2,/^[^#]/p' "$0" | sed -e '/^[^#]/d' -e 's/^# \{0,1\}//'; exit 0;;
    ''|-*) echo "usage: $(basename "$0") $1 (--help for more)" >&2; exit 2;;
  esac
}

pf_need_value() {
  [ "$2" -ge 2 ] || { echo "$(basename "$0"): $1 needs a value" >&2; exit 2; }
}

pf_check_int() {
  [[ "$2" =~ ^[0-9]+$ ]] && [ "$2" -ge "$3" ] || {
    echo "$(basename "$0"): $1 must be a whole number >= $3, got '$2'" >&2; exit 2; }
}

pf_check_number() {
  [[ "$2" =~ ^-?([0-9]+\.?[0-9]*|\.[0-9]+)([eE][-+]?[0-9]+)?$ ]] || {
    echo "$(basename "$0"): $1 must be a number, got '$2'" >&2; exit 2; }
}

pf_check_positive() {
  pf_check_number "$1" "$2"
  awk -v x="$2" 'BEGIN { exit !(x > 0) }' || {
    echo "$(basename "$0"): $1 must be positive, got '$2'" >&2; exit 2; }
}

pf_check_competence() {
  pf_check_number "$1" "$2"
  awk -v x="$2" 'BEGIN { exit !(x >= 0) }' || {
    echo "$(basename "$0"): $1 must be >= 0 (0: the learner learns it online), got '$2'" >&2
    exit 2; }
}

pf_double() {
  if [[ "$1" =~ ^-?[0-9]+$ ]]; then echo "$1.0"; else echo "$1"; fi
}

pf_launch_init() {
  local task="$1"
  TRANSPORT="$2"; DIR="$3"
  PARAMS="$ROOT/config/$task.yaml"
  if [ ! -f "$PARAMS" ]; then
    local known; known=$(cd "$ROOT/config" && ls -- *.yaml | sed 's/\.yaml$//' | tr '\n' ' ')
    echo "$(basename "$0"): unknown task '$task' (no $PARAMS); tasks: ${known% }" >&2
    exit 2
  fi
  case "$TRANSPORT" in
    auto|rclpy|dds) ;;
    *) echo "$(basename "$0"): --transport must be auto, rclpy or dds, got '$TRANSPORT'" >&2
       exit 2;;
  esac
  if command -v ros2 >/dev/null 2>&1 && ros2 pkg prefix pf_ros >/dev/null 2>&1 \
      && [ "$TRANSPORT" != "dds" ]; then
    MODE=ros2; PY=python3
  else
    MODE=scripts
    # shellcheck source=setup.sh
    source "$ROOT/scripts/setup.sh"
    PY="$PF_PYTHON"
    [ "$TRANSPORT" = "auto" ] && TRANSPORT=dds
    if [ "$TRANSPORT" = rclpy ] && ! "$PY" -c 'import rclpy' 2>/dev/null; then
      echo "$(basename "$0"): --transport rclpy: rclpy does not import here; source ROS 2" \
        "Jazzy's setup.bash first, or use --transport dds" >&2
      exit 2
    fi
  fi
  export CYCLONEDDS_URI="${CYCLONEDDS_URI:-file://$ROOT/config/cyclonedds_loopback.xml}"
  export ROS_AUTOMATIC_DISCOVERY_RANGE="${ROS_AUTOMATIC_DISCOVERY_RANGE:-LOCALHOST}"
  # A private domain per session unless ROS_DOMAIN_ID is set (set it to watch with ros2 CLI):
  # one in the safe range 1..101 that no local process uses and no other session claimed
  # (pf_ros.domain; the claim ends with this script).
  PF_CLAIMED_DOMAIN=""
  if [ -z "${ROS_DOMAIN_ID:-}" ]; then
    ROS_DOMAIN_ID="$("$PY" -m pf_ros.domain --pid $$)" || exit 2
    PF_CLAIMED_DOMAIN="$ROS_DOMAIN_ID"
  fi
  export ROS_DOMAIN_ID
  DIR="${DIR:-$ROOT/sessions/$task-$(date +%Y%m%d-%H%M%S)-$$}"
  mkdir -p "$DIR"
  DIR="$(cd "$DIR" && pwd)"
  {
    echo "# discovery settings of this session: source it, or pf-say --session $DIR ..."
    printf 'export ROS_DOMAIN_ID=%q\n' "$ROS_DOMAIN_ID"
    printf 'export CYCLONEDDS_URI=%q\n' "$CYCLONEDDS_URI"
    printf 'export ROS_AUTOMATIC_DISCOVERY_RANGE=%q\n' "$ROS_AUTOMATIC_DISCOVERY_RANGE"
    [ "$MODE" = scripts ] && printf 'export PF_TRANSPORT=%q\n' "$TRANSPORT"
  } > "$DIR/pf.env"
  PIDS=(); PF_NAMES=(); PF_WATCHER=""
  trap pf_cleanup EXIT
  trap 'exit 130' INT TERM
}

# what `ros2 run PKG EXE` starts, exec'ed directly so that our signals reach the node;
# PF_DETACH=1: in a session of its own (setsid), so that a Ctrl-C in this terminal reaches only
# the foreground node, and the background ones stay up until pf_cleanup stops them (the
# learner must still be there to store the answer the person just gave).
pf_exec_node() {
  local pkg="$1" exe="$2"; shift 2
  local pre=()
  [ "${PF_DETACH:-0}" = 1 ] && command -v setsid >/dev/null && pre=(setsid)
  if [ "$MODE" = ros2 ]; then
    exec "${pre[@]}" "$(ros2 pkg prefix "$pkg")/lib/$pkg/$exe" "$@"
  else
    exec "${pre[@]}" "pf-$exe" --transport "$TRANSPORT" "$@"
  fi
}

pf_start() {
  local name="$1"; shift
  ( PF_DETACH=1 pf_exec_node "$@" ) >"$DIR/$name.log" 2>&1 &
  PIDS+=($!)
  PF_NAMES+=("$name")
  echo "${PIDS[*]}" > "$DIR/pids"
}

pf_alive() {  # a process that exists and has not ended (a zombie has)
  local stat
  stat="$(cat "/proc/$1/stat" 2>/dev/null)" || { kill -0 "$1" 2>/dev/null; return; }
  stat="${stat##*) }"
  [ "${stat%% *}" != Z ]
}

pf_log_end() {
  grep -v '^[[:space:]]*$' "$DIR/$1.log" 2>/dev/null | tail -n 1
}

pf_watch() {
  local pids=("${PIDS[@]}") names=("${PF_NAMES[@]}") me
  me="$(basename "$0")"
  (
    declare -A told=()
    while sleep 1; do
      for i in "${!names[@]}"; do
        [ -n "${told[$i]:-}" ] && continue
        pf_alive "${pids[$i]}" && continue
        told[$i]=1
        local last
        last="$(pf_log_end "${names[$i]}")"
        printf '\r\n%s: the %s node stopped; its log (%s) ends: %s\n' \
          "$me" "${names[$i]}" "$DIR/${names[$i]}.log" "${last:-(empty)}" >&2
        printf '%s: %s %s resumes\n' "$me" 'every answer given is stored: q quits, and the' \
          "same command with --dir $DIR" >&2
      done
    done
  ) &
  PF_WATCHER=$!
}

pf_run() {
  ( pf_exec_node "$@" )
}

pf_cleanup() {
  local pid
  [ -n "${PF_WATCHER:-}" ] && kill -TERM "$PF_WATCHER" 2>/dev/null
  for pid in "${PIDS[@]}"; do kill -TERM "$pid" 2>/dev/null || true; done
  for _ in 1 2 3 4 5 6 7 8 9 10; do
    local any=0
    for pid in "${PIDS[@]}"; do kill -0 "$pid" 2>/dev/null && any=1; done
    [ "$any" = 0 ] && break
    sleep 0.2
  done
  for pid in "${PIDS[@]}"; do kill -KILL "$pid" 2>/dev/null || true; done
  for pid in "${PIDS[@]}"; do wait "$pid" 2>/dev/null || true; done
  if [ -n "${PF_CLAIMED_DOMAIN:-}" ]; then
    "$PY" -m pf_ros.domain --release "$PF_CLAIMED_DOMAIN" || true
  fi
}
