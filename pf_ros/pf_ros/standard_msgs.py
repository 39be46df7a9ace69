"""
Standard ROS messages built from the suite's state, so ROS tools can see it (pure functions).

Beside the JSON protocol, every node publishes ``diagnostic_msgs/DiagnosticArray`` on
``/diagnostics`` (its state and its counters of refused input, for rqt_robot_monitor), the
learner its utility estimate as ``std_msgs/Float64MultiArray`` (row 0 the posterior mean of
w, row 1 its spread: PlotJuggler or Foxglove plot them), and the executor
``sensor_msgs/JointState`` during humanoid demonstrations. Messages are dicts shaped like the
ROS message (the runtime port's representation of non-String types).
"""
import math
from typing import Any, Dict, List, Optional, Sequence

from pf_msgs_py import Status

DIAGNOSTIC_ARRAY = 'diagnostic_msgs/msg/DiagnosticArray'
FLOAT64_MULTI_ARRAY = 'std_msgs/msg/Float64MultiArray'
JOINT_STATE = 'sensor_msgs/msg/JointState'
OK, WARN, ERROR, STALE = 0, 1, 2, 3  # diagnostic_msgs/DiagnosticStatus levels


def stamp(t: float) -> Dict[str, int]:
    """builtin_interfaces/Time of wall-clock seconds ``t``."""
    sec = math.floor(t)
    return {'sec': int(sec), 'nanosec': min(int((t - sec) * 1e9), 999_999_999)}


def header(t: float, frame_id: str = '') -> Dict[str, Any]:
    """std_msgs/Header."""
    return {'stamp': stamp(t), 'frame_id': frame_id}


def diagnostics(status: Status, node_fqn: str, t: float) -> Dict[str, Any]:
    """Return the node's DiagnosticArray: WARN while some input has been refused, else OK."""
    values: List[Dict[str, str]] = []

    def kv(key: str, value: Any) -> None:
        values.append({'key': key, 'value': '' if value is None else str(value)})

    for key in ('state', 'task', 'session', 'iteration', 'n_queries', 'n_answers',
                'open_query_id', 'best_policy_id', 'noise_estimate', 'progress',
                'rejected_total', 'last_rejection'):
        kv(key, getattr(status, key))
    for reason, count in sorted(status.rejected.items()):
        kv('rejected/' + reason, count)
    message = status.state
    if status.progress is not None:
        message += f' ({100 * status.progress:.0f}%)'
    if status.rejected_total:
        message += f'; {status.rejected_total} input(s) refused, last: {status.last_rejection}'
    return {'header': header(t), 'status': [{
        'level': WARN if status.rejected_total else OK, 'name': node_fqn,
        'message': message, 'hardware_id': status.task, 'values': values}]}


def utility_estimate(mean: Sequence[float], spread: Sequence[float]) -> Optional[Dict[str, Any]]:
    """Float64MultiArray 2 x D: row 0 the posterior mean of w, row 1 its spread."""
    d = len(mean)
    if d == 0 or len(spread) != d:
        return None
    return {'layout': {'dim': [{'label': 'mean_spread', 'size': 2, 'stride': 2 * d},
                               {'label': 'feature', 'size': d, 'stride': d}],
                       'data_offset': 0},
            'data': [float(v) for v in mean] + [float(v) for v in spread]}


def joint_state(names: Sequence[str], position: Sequence[float], velocity: Sequence[float],
                t: float) -> Dict[str, Any]:
    """sensor_msgs/JointState (no efforts)."""
    return {'header': header(t), 'name': list(names),
            'position': [float(v) for v in position],
            'velocity': [float(v) for v in velocity], 'effort': []}
