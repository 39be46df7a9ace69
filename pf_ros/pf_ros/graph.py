"""
The suite's node graph: topic names, their QoS, and the shell base class of every node.

Names are relative, as in ROS: ``pf/status`` is ``/pf/status`` at the root and
``/robot2/pf/status`` under ``-r __ns:=/robot2``; services are private (``~/save`` is
``/learner/save``); the runtime resolves and remaps them (``-r from:=to``) as rcl does.
Everything travels as JSON in std_msgs/msg/String. State topics are transient local so a late
joiner (or a restarted node) gets the latest sample; ``pf/feedback`` and ``pf/command`` are
volatile so that ``ros2 topic pub`` (default QoS) matches and old commands never replay.
"""
import sys
import textwrap
from typing import Any, Callable, Dict, List, Optional, Tuple, Type

from pf_msgs_py import decode, encode, MessageError, Status
from pf_ros import standard_msgs
from pf_ros.rejections import RejectionCounter
from pf_ros.runtime import DEFAULT_QOS, install_signal_handlers, latched, LATCHED_QOS
from pf_ros.runtime import make_runtime, QosProfile, Runtime, shutdown_or_leave
from pf_ros.runtime.parameters import ParamSpec
from pf_ros.runtime.params import parse_args, TRANSPORTS
from pf_ros.runtime.port import STRING

#: key -> (topic name, QoS)
TOPICS: Dict[str, Tuple[str, QosProfile]] = {
    'candidate': ('pf/candidate', LATCHED_QOS),
    'demonstration': ('pf/demonstration', LATCHED_QOS),
    'transitions': ('pf/transitions', LATCHED_QOS),
    'score': ('pf/score', latched(500)),
    'query': ('pf/query', LATCHED_QOS),
    'feedback': ('pf/feedback', DEFAULT_QOS),
    'preference': ('pf/preference', LATCHED_QOS),
    'status': ('pf/status', latched(1)),
    'best_policy': ('pf/best_policy', LATCHED_QOS),
    'command': ('pf/command', DEFAULT_QOS),
    # standard interfaces, for ROS tools (RViz, rqt, PlotJuggler, Foxglove)
    'diagnostics': ('/diagnostics', DEFAULT_QOS),
    'utility': ('pf/utility', LATCHED_QOS),
    'robot_description': ('robot_description', LATCHED_QOS),
    'joint_states': ('joint_states', DEFAULT_QOS),
}
#: message type of the topics that do not carry the JSON protocol (std_msgs/String)
TYPES = {
    'diagnostics': standard_msgs.DIAGNOSTIC_ARRAY,
    'utility': standard_msgs.FLOAT64_MULTI_ARRAY,
    'joint_states': standard_msgs.JOINT_STATE,
}
#: seconds between two DiagnosticArrays of a node (and one at every status change)
DIAGNOSTICS_PERIOD_S = 1.0
#: readers keep at least 10 samples so that a burst is not lost between two takes
READER_DEPTH = {'status': 50, 'score': 500}
MIN_READER_DEPTH = 10
#: topics whose readers keep the latest samples only (KEEP_LAST); every other reader is
#: KEEP_ALL (see reader_qos). None: a status is input too (the learner's confirms queries and
#: candidates, a malformed one must be counted), so it must not be overwritten unread.
LOSSY: Tuple[str, ...] = ()
#: std_srvs/Trigger services, by node: (service name, command)
SERVICES = {
    'learner': [('~/reset', 'reset'), ('~/save', 'save')],
    'executor': [('~/replay_best', 'replay_best')],
}

Out = List[Tuple[str, Any]]


def reader_qos(key: str) -> QosProfile:
    """
    Return the QoS of a reader of ``key``: KEEP_ALL with ``depth`` samples waiting at most.

    A reliable writer then waits for room, so a burst (or a flood of bad input next to a
    large sample) is never thinned out before the node has counted it. ``LOSSY`` state
    topics keep the last ``depth`` samples instead.
    """
    _, qos = TOPICS[key]
    depth = READER_DEPTH.get(key, max(qos.depth, MIN_READER_DEPTH))
    return QosProfile(reliable=qos.reliable, transient_local=qos.transient_local, depth=depth,
                      keep_all=key not in LOSSY)


class NodeShell:
    """
    Imperative shell shared by the nodes: publishers by key, decoding subscriptions.

    A payload that fails to decode is logged with its reason and handed to ``on_reject``;
    the handler is never called with it. Advertising ``status`` also advertises
    ``/diagnostics`` (published with every status and every DIAGNOSTICS_PERIOD_S); a node that
    advertises ``utility`` publishes the posterior's mean and spread with every status.
    """

    def __init__(self, rt: Runtime):
        self.rt = rt
        self._pubs: Dict[str, Any] = {}
        self.received = 0
        self.last_status: Optional[Status] = None

    def advertise(self, *keys: str) -> None:
        for key in keys + (('diagnostics',) if 'status' in keys else ()):
            topic, qos = TOPICS[key]
            self._pubs[key] = self.rt.create_publisher(topic, qos, TYPES.get(key, STRING))
        if 'status' in keys:
            self.rt.create_timer(DIAGNOSTICS_PERIOD_S, self._publish_diagnostics)

    def publish(self, key: str, msg: Any) -> None:
        if key in TYPES:
            self._pubs[key].publish(msg)
            return
        self._pubs[key].publish(msg if isinstance(msg, str) else encode(msg))
        if key == 'status' and isinstance(msg, Status):
            self.last_status = msg
            self._publish_diagnostics()
            if 'utility' in self._pubs:
                estimate = standard_msgs.utility_estimate(msg.w_mean, msg.w_spread)
                if estimate is not None:
                    self._pubs['utility'].publish(estimate)

    def count_refused_parameters(self, reject: Callable[..., Optional[Out]]) -> None:
        """
        Count each refused parameter set as ``parameter:refused`` (the core's ``reject``).

        The runtime has logged it, with the parameter's name, so it is counted, not logged again.
        """
        self.rt.add_on_refused_parameter(lambda name, reason: self.publish_all(
            reject('parameter', 'refused', reason, log=False)))

    def _publish_diagnostics(self) -> None:
        if self.last_status is not None:
            fqn = self.rt.resolve_topic_name('~')
            self._pubs['diagnostics'].publish(
                standard_msgs.diagnostics(self.last_status, fqn, self.rt.now()))

    def publish_all(self, out: Optional[Out]) -> None:
        for key, msg in out or []:
            self.publish(key, msg)
        core = getattr(self, 'core', None)   # every refusal is logged (rate-limited) once
        for line in core.take_refusal_log() if isinstance(core, RejectionCounter) else ():
            self.rt.logger.warning(line)

    def subscribe(self, key: str, cls: Optional[Type], handler: Callable[[Any], Optional[Out]],
                  on_reject: Optional[Callable[[str, str, str], Optional[Out]]] = None) -> None:
        """Decode ``key``'s payloads as ``cls`` (None: raw text) and call ``handler``."""
        topic, _ = TOPICS[key]

        def callback(data: str) -> None:
            self.received += 1
            if cls is None:
                self.publish_all(handler(data))
                return
            try:
                msg = decode(data, cls)
            except MessageError as exc:
                if on_reject is None:
                    self.rt.logger.warning(f'refused {topic}: {exc.reason}: {exc.detail}')
                else:
                    self.publish_all(on_reject(key, exc.reason,
                                               f'{exc.detail} (payload {data[:80]!r})'))
                return
            self.publish_all(handler(msg))

        self.rt.create_subscription(topic, callback, reader_qos(key))

    def close(self) -> None:
        """Release what the node holds (files, simulators) after spinning ends."""

    def exit_status(self, interrupted: bool) -> int:
        """
        Return the process's exit status once closed (interrupted: spinning ended on a signal).

        0 for a node (a stopped node ended cleanly); a tool a person ends with Ctrl-C may say so.
        """
        return 0


def _number(x: float) -> str:
    """Return a range end as a person writes it (2147483647, not 2.14748e+09)."""
    return str(int(x)) if float(x).is_integer() and abs(x) < 1e10 else f'{x:g}'


def node_help(name: str, node_cls: Callable[[Runtime], NodeShell],
              params: Dict[str, ParamSpec]) -> str:
    """Return a node's --help: its command line, what it does, and every parameter."""
    doc = (sys.modules[node_cls.__module__].__doc__ or '').strip()
    lines = [f'usage: pf-{name} [--transport {"|".join(TRANSPORTS)}] [--ros-args '
             '[--params-file FILE] [-p NAME:=VALUE] [-r FROM:=TO] ...]', '', doc, '',
             'parameters (-p NAME:=VALUE, or a --params-file as in config/):']
    for pname, spec in params.items():
        bits = [f'default {spec.default!r}']
        if spec.low is not None or spec.high is not None:
            low = '' if spec.low is None else _number(spec.low)
            high = '' if spec.high is None else _number(spec.high)
            bits.append(f'range [{low}, {high}]')
        if spec.additional_constraints():
            bits.append(spec.additional_constraints())
        if not spec.read_only:
            bits.append('may be set while running')
        lines.append(f'  {pname}: ' + '; '.join(bits))
        if spec.description:
            lines.append(textwrap.fill(spec.description, width=99, initial_indent=' ' * 6,
                                       subsequent_indent=' ' * 6))
    return '\n'.join(lines)


def run_node(name: str, node_cls: Callable[[Runtime], NodeShell],
             args: Optional[List[str]] = None,
             params: Optional[Dict[str, ParamSpec]] = None) -> int:
    """
    Run a node (the main() of every node): runtime from the command line, spin, shut down.

    ``-h``/``--help`` prints :func:`node_help` (params: the node's parameters) and starts
    nothing. A bad command line (an argument neither ROS nor ``--transport`` takes), parameter
    or parameter file ends the node with its reason on stderr and exit status 2, not a
    traceback.
    """
    argv = sys.argv[1:] if args is None else args
    try:
        rest = parse_args(argv).rest
        if rest and rest[0] in ('-h', '--help'):
            print(node_help(name, node_cls, params or {}))
            return 0
        if rest:
            raise ValueError(f'unknown argument {rest[0]!r} (pf-{name} --help lists what it '
                             'takes)')
        rt, ros = make_runtime(name, argv)
    except (ValueError, OSError) as exc:
        print(f'{name}: {exc}', file=sys.stderr)
        return 2
    install_signal_handlers(rt)
    try:
        node = node_cls(rt)
    except (ValueError, OSError) as exc:
        print(f'{name}: {exc}', file=sys.stderr)
        rt.shutdown()
        return 2
    rt.refuse_undeclared(ros.params)  # a -p typo is said and counted, not silently ignored
    interrupted = False
    try:
        rt.spin()
    except KeyboardInterrupt:
        interrupted = True
    finally:
        node.close()
        shutdown_or_leave(rt, 0)
    return node.exit_status(interrupted)


def declare(rt: Runtime, specs: Dict[str, ParamSpec]) -> Dict[str, Any]:
    """Declare every parameter with its default and descriptor; return the values."""
    return {name: rt.declare_parameter(name, spec.default, spec) for name, spec in specs.items()}


def stop_requested(rt: Runtime, msg: Any) -> bool:
    """Handle the ``stop`` command (for every node, or this one): end ``spin()``."""
    if msg.command == 'stop' and msg.target in ('', rt.node_name):
        rt.logger.info('stop command: shutting down')
        rt.request_shutdown()
        return True
    return False
