"""
The runtime port: what a node shell needs from a middleware, whatever the backend.

Payloads are the ``data`` of ``std_msgs/msg/String`` (text) by default, in which the shells
encode and decode the suite's JSON messages; other common_interfaces types (``msg_type``,
e.g. ``sensor_msgs/msg/JointState``) travel as dicts shaped like the ROS message. Callbacks
run on the thread that spins. An exception raised by a callback is logged and swallowed by
the backend, so bad input never kills a node.
"""
import abc
from collections.abc import Sequence
from dataclasses import dataclass
import logging
import sys
import time
import traceback
from typing import Any, Callable, Dict, Iterable, List, Optional, Sequence as Seq, Tuple

from pf_ros.runtime import names, parameters
from pf_ros.runtime.parameters import ParamSpec

TriggerCallback = Callable[[], Tuple[bool, str]]
#: Parameters every rclpy node has without declaring them: given on a command line, never a typo.
STANDARD_PARAMETERS = ('use_sim_time', 'start_type_description_service')
#: the default message type: the JSON protocol's carrier
STRING = 'std_msgs/msg/String'
#: the other types a node may publish (each backend knows them)
MESSAGE_TYPES = (STRING, 'std_msgs/msg/Float64MultiArray', 'sensor_msgs/msg/JointState',
                 'diagnostic_msgs/msg/DiagnosticArray')


@dataclass(frozen=True)
class QosProfile:
    """
    The QoS subset we use: reliability, durability and history depth (KEEP_LAST).

    ``keep_all``: KEEP_ALL. A reader keeps at most ``depth`` samples waiting to be taken; a
    reliable writer then waits for room instead of overwriting samples not yet read, so a
    flood is slowed down, never silently thinned out. A KEEP_ALL writer never replaces a
    sample not yet acknowledged (a burst from one writer arrives whole).
    """

    reliable: bool = True
    transient_local: bool = False
    depth: int = 10
    keep_all: bool = False


#: rclpy's ``create_publisher(msg, topic, 10)``: RELIABLE, VOLATILE, KEEP_LAST 10.
DEFAULT_QOS = QosProfile()
#: Latched state: RELIABLE, TRANSIENT_LOCAL, KEEP_LAST 1.
LATCHED_QOS = QosProfile(transient_local=True, depth=1)


def latched(depth: int) -> QosProfile:
    """Transient-local profile keeping ``depth`` samples for late joiners."""
    return QosProfile(transient_local=True, depth=depth)


class Logger:
    """Minimal ROS-like logger (info/warning/error/debug) writing to stderr."""

    def __init__(self, name: str):
        self._log = logging.getLogger(name)
        if not logging.getLogger().handlers:
            logging.basicConfig(stream=sys.stderr, level=logging.INFO,
                                format='[%(levelname)s] [%(created).3f] [%(name)s]: '
                                       '%(message)s')

    def debug(self, msg: str) -> None:
        self._log.debug(msg)

    def info(self, msg: str) -> None:
        self._log.info(msg)

    def warning(self, msg: str) -> None:
        self._log.warning(msg)

    warn = warning

    def error(self, msg: str) -> None:
        self._log.error(msg)


class Publisher(abc.ABC):
    """Publishes text on one topic."""

    topic: str

    @abc.abstractmethod
    def publish(self, data: Any) -> None:
        """Send ``data``: text for std_msgs/String, a message dict for the other types."""

    def matched(self) -> int:
        """Return the number of matched subscriptions (-1 when the backend cannot tell)."""
        return -1


class Timer:
    """A periodic callback; ``cancel()`` stops it."""

    def __init__(self, period_s: float, callback: Callable[[], None], now: float):
        self.period_s = period_s
        self.callback = callback
        self.next_due = now + period_s
        self.cancelled = False

    def cancel(self) -> None:
        self.cancelled = True


class Runtime(abc.ABC):
    """One node's view of the middleware."""

    backend = 'abstract'

    def __init__(self, node_name: str, namespace: str = '/',
                 parameters: Optional[Dict[str, Any]] = None,
                 remaps: Seq[names.RemapRule] = ()):
        self.node_name = names.validate_node_name(node_name)
        self.namespace = names.validate_namespace(namespace or '/')
        self.remaps = list(remaps)
        self._overrides: Dict[str, Any] = dict(parameters or {})
        self._params: Dict[str, Any] = {}
        self._specs: Dict[str, ParamSpec] = {}
        self._on_set: List[Callable[[str, Any], Optional[str]]] = []
        self._on_refused: List[Callable[[str, str], None]] = []
        self._timers: List[Timer] = []
        self._stopped = False
        self.logger = Logger(node_name)
        self.callback_errors = 0

    # parameters -----------------------------------------------------------------------
    def declare_parameter(self, name: str, default: Any, spec: Optional[ParamSpec] = None) -> Any:
        """
        Declare a parameter with its default and descriptor; return its value.

        An override (``-p``, parameter file) wins; a value of the wrong type, out of range or
        not among the choices raises ValueError with the reason, as rclpy refuses it.
        """
        spec = spec if spec is not None else ParamSpec(default)
        value = parameters.check(name, self._overrides.get(name, default), spec)
        self._specs[name] = spec
        self._params[name] = value
        return value

    def get_parameter(self, name: str) -> Any:
        return self._params[name]

    def parameters(self) -> Dict[str, Any]:
        """All declared parameters and their values."""
        return dict(self._params)

    def describe_parameter(self, name: str) -> ParamSpec:
        """Return the descriptor a parameter was declared with (KeyError when undeclared)."""
        return self._specs[name]

    def add_on_set_parameter(self, callback: Callable[[str, Any], Optional[str]]) -> None:
        """``callback(name, value)`` applies a live change, or returns why it refuses it."""
        self._on_set.append(callback)

    def set_parameter(self, name: str, value: Any) -> Tuple[bool, str]:
        """
        Change a parameter while the node runs (``ros2 param set``): (success, reason).

        A refusal is logged and handed to the ``add_on_refused_parameter`` callbacks.
        """
        reason = self._apply(name, value)
        if reason:
            return self._refuse(name, reason)
        self.logger.info(f'parameter {name} set to {self._params[name]!r}')
        return True, ''

    def set_parameters_atomically(self, values: Seq[Tuple[str, Any]]) -> Tuple[bool, str]:
        """
        Change several parameters, all or none: (success, reason).

        Every value is checked first, then each applied in turn (the node's live-change
        callbacks); when a callback refuses one, those applied before it are set back to
        their values, so the node never keeps half of a set it was told failed.
        """
        for name, value in values:
            reason, _ = self._check(name, value)
            if reason:
                return self._refuse(name, reason)
        before = {name: self._params.get(name) for name, _ in values}
        done: List[str] = []
        for name, value in values:
            reason = self._apply(name, value)
            if reason:
                for applied in reversed(done):
                    self._apply(applied, before[applied])  # it held before: taken back
                return self._refuse(name, reason)
            done.append(name)
        for name in dict.fromkeys(done):  # logged once the whole set holds
            self.logger.info(f'parameter {name} set to {self._params[name]!r}')
        return True, ''

    def refuse_undeclared(self, given: Iterable[str]) -> List[str]:
        """
        Refuse (log and count, as a refused set) each given parameter the node never declared.

        For the command line's ``-p`` names once the node is built: a typo there would
        otherwise change nothing, silently. Returns the refused names.
        """
        unknown = sorted(set(given) - set(self._specs) - set(STANDARD_PARAMETERS))
        for name in unknown:
            self._refuse(name, f'{self.node_name} has no such parameter (a typo?), so it changes '
                               f'nothing; its parameters: {", ".join(sorted(self._specs))}')
        return unknown

    def add_on_refused_parameter(self, callback: Callable[[str, str], None]) -> None:
        """``callback(name, reason)`` for every refused set (the node counts them)."""
        self._on_refused.append(callback)

    def _refuse(self, name: str, reason: str) -> Tuple[bool, str]:
        """Log a refused set and hand it to the ``add_on_refused_parameter`` callbacks."""
        self.logger.warning(f'refused to set parameter {name}: {reason}')
        for callback in self._on_refused:
            callback(name, reason)
        return False, reason

    def _check(self, name: str, value: Any) -> Tuple[str, Any]:
        """Return why a live change is refused ('' when it may be applied) and the value."""
        spec = self._specs.get(name)
        if spec is None:
            return f'parameter {name} is not declared', value
        if spec.read_only:
            return f'parameter {name} is read-only: it is used at start-up only', value
        try:
            return '', parameters.check(name, value, spec)
        except ValueError as exc:
            return str(exc), value

    def _apply(self, name: str, value: Any) -> str:
        """Check and apply a live change; return why it is refused ('' when applied)."""
        reason, value = self._check(name, value)
        if reason:
            return reason
        for callback in self._on_set:
            reason = callback(name, value)
            if reason:
                return reason
        self._params[name] = value
        return ''

    # names --------------------------------------------------------------------------
    def resolve_topic_name(self, name: str) -> str:
        """Return the fully qualified topic name after expansion and remapping (as rcl does)."""
        return names.resolve(name, self.remaps, self.node_name, self.namespace)

    def resolve_service_name(self, name: str) -> str:
        """Return the fully qualified service name after expansion and remapping (as rcl does)."""
        return names.resolve(name, self.remaps, self.node_name, self.namespace, service=True)

    # endpoints ------------------------------------------------------------------------
    @abc.abstractmethod
    def create_publisher(self, topic: str, qos: QosProfile = DEFAULT_QOS,
                         msg_type: str = STRING) -> Publisher:
        """Return a publisher of ``msg_type`` (one of MESSAGE_TYPES) on ``topic``."""

    @abc.abstractmethod
    def create_subscription(self, topic: str, callback: Callable[[Any], None],
                            qos: QosProfile = DEFAULT_QOS, msg_type: str = STRING) -> Any:
        """Call ``callback(data)`` for every message on ``topic`` (text, or a dict)."""

    def create_service(self, name: str, callback: TriggerCallback) -> bool:
        """Offer a std_srvs/Trigger service; False when the backend has none."""
        return False

    def create_timer(self, period_s: float, callback: Callable[[], None]) -> Timer:
        timer = Timer(period_s, callback, time.monotonic())
        self._timers.append(timer)
        return timer

    # execution ------------------------------------------------------------------------
    def now(self) -> float:
        """Wall-clock seconds."""
        return time.time()

    def ok(self) -> bool:
        return not self._stopped

    def request_shutdown(self) -> None:
        """Make ``spin()`` return (safe from a callback or a signal handler)."""
        self._stopped = True

    def _run_timers(self) -> float:
        """Fire due timers; return seconds until the next one (inf when none)."""
        now = time.monotonic()
        nxt = float('inf')
        for timer in list(self._timers):
            if timer.cancelled:
                self._timers.remove(timer)
                continue
            if now >= timer.next_due:
                timer.next_due = max(timer.next_due + timer.period_s, now)
                self._guarded(timer.callback)
            nxt = min(nxt, timer.next_due - time.monotonic())
        return max(nxt, 0.0)

    def _guarded(self, fn: Callable[..., None], *args: Any) -> None:
        """Run a callback; log and count any exception instead of propagating it."""
        try:
            fn(*args)
        except Exception:  # noqa: B902 - a node must survive its callbacks
            self.callback_errors += 1
            self.logger.error('callback failed:\n' + traceback.format_exc(limit=4))

    @abc.abstractmethod
    def spin_once(self, timeout_s: float = 0.1) -> None:
        """Process what is ready (waiting up to ``timeout_s``)."""

    def spin(self, until: Optional[Callable[[], bool]] = None,
             timeout_s: Optional[float] = None) -> bool:
        """Spin until shutdown, ``until()`` is true, or ``timeout_s``; return ``until()``."""
        deadline = None if timeout_s is None else time.monotonic() + timeout_s
        while self.ok():
            if until is not None and until():
                return True
            if deadline is not None and time.monotonic() >= deadline:
                break
            step = 0.1 if deadline is None else max(0.0, min(0.1, deadline - time.monotonic()))
            self.spin_once(step)
        return bool(until()) if until is not None else False

    @abc.abstractmethod
    def shutdown(self) -> None:
        """Release the middleware resources."""


def coerce(value: Any, default: Any, name: str = '') -> Any:
    """Convert an override to the type of its default (as ROS would reject a mismatch)."""
    if isinstance(default, bool):
        if isinstance(value, str):
            low = value.strip().lower()
            if low in ('true', '1', 'yes', 'on'):
                return True
            if low in ('false', '0', 'no', 'off'):
                return False
            raise ValueError(f'parameter {name}: expected a bool, got {value!r}')
        return bool(value)
    if isinstance(default, int):
        if isinstance(value, float) and value.is_integer():
            return int(value)
        if isinstance(value, (str, bool)) or not isinstance(value, int):
            raise ValueError(f'parameter {name}: expected an integer, got {value!r}')
        return value
    if isinstance(default, float):
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise ValueError(f'parameter {name}: expected a number, got {value!r}')
        return float(value)
    if isinstance(default, str):
        return str(value)
    if isinstance(default, list):
        if isinstance(value, (str, bytes)) or not isinstance(value, Sequence):
            raise ValueError(f'parameter {name}: expected a list, got {value!r}')
        return list(value)
    return value
