"""
The rclpy backend: the real ROS 2 client library (Jazzy API), kept thin.

rclpy parses ``--ros-args`` itself (``-p``, ``--params-file``, remaps) in ``rclpy.init``;
parameters are declared on the node with their defaults and ``ParameterDescriptor``s, and
``ros2 param set`` reaches the node's live-change callbacks through
``add_on_set_parameters_callback``. Before rclpy sees an override, the same checks as on the
dds backend run on it (our own reading of the same command line and files), so a bad
parameter ends start-up with the same reason and exit status 2; rclpy's own refusals
(``ParameterException``, ``NameValidationException``, ``RCLError``) become ValueErrors too.
Every call here is one of rclpy's documented Jazzy calls: ``rclpy.init``, ``Node(...)``,
``create_publisher``, ``create_subscription``, ``create_service``, ``create_timer``,
``declare_parameter``, ``add_pre_set_parameters_callback``,
``add_on_set_parameters_callback``, ``set_parameters``,
``rclpy.spin_once``, ``destroy_node``, ``rclpy.try_shutdown``; messages other than String
through ``rosidl_runtime_py`` (``get_message``, ``set_message_fields``,
``message_to_ordereddict``).
"""
import copy
from typing import Any, Callable, Dict, List, Optional

from rcl_interfaces.msg import (
    FloatingPointRange, IntegerRange, ParameterDescriptor, SetParametersResult,
)
import rclpy
from rclpy.exceptions import NameValidationException, ParameterException
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosidl_runtime_py.convert import message_to_ordereddict
from rosidl_runtime_py.set_message import set_message_fields
from rosidl_runtime_py.utilities import get_message
from std_msgs.msg import String
from std_srvs.srv import Trigger

from pf_ros.runtime import parameters
from pf_ros.runtime.parameters import DOUBLE, INTEGER, ParamSpec
from pf_ros.runtime.port import (
    DEFAULT_QOS, Publisher, QosProfile, Runtime, STRING, Timer, TriggerCallback,
)


def for_rclpy(data: Any) -> Any:
    """
    Adapt a port message dict to rosidl Python.

    A ROS ``byte`` (DiagnosticStatus.level) is a 1-byte ``bytes`` there, an integer on the dds
    wire and in the port's dicts.
    """
    if isinstance(data, dict) and 'status' in data and 'header' in data:
        return dict(data, status=[dict(s, level=bytes([int(s['level'])]))
                                  for s in data['status']])
    return data


def from_rclpy(data: Dict[str, Any]) -> Dict[str, Any]:
    """
    Adapt a received message (``message_to_ordereddict``) to the port's dicts.

    The inverse of :func:`for_rclpy`: a DiagnosticStatus level arrives as a 1-character string.
    """
    if 'status' in data and 'header' in data:
        data['status'] = [dict(s, level=ord(s['level'])) if isinstance(s['level'], (str, bytes))
                          else s for s in data['status']]
    return data


def descriptor(name: str, spec: ParamSpec) -> ParameterDescriptor:
    """Return the rcl_interfaces ParameterDescriptor of a spec."""
    d = ParameterDescriptor(name=name, type=spec.param_type, description=spec.description,
                            additional_constraints=spec.additional_constraints(),
                            read_only=spec.read_only)
    if spec.param_type == DOUBLE and spec.low is not None and spec.high is not None:
        d.floating_point_range = [FloatingPointRange(from_value=float(spec.low),
                                                     to_value=float(spec.high), step=0.0)]
    if spec.param_type == INTEGER and spec.low is not None and spec.high is not None:
        d.integer_range = [IntegerRange(from_value=int(spec.low), to_value=int(spec.high),
                                        step=1)]
    return d


def to_rclpy_qos(profile: QosProfile) -> QoSProfile:
    return QoSProfile(
        history=HistoryPolicy.KEEP_ALL if profile.keep_all else HistoryPolicy.KEEP_LAST,
        depth=max(1, profile.depth),
        reliability=(ReliabilityPolicy.RELIABLE if profile.reliable
                     else ReliabilityPolicy.BEST_EFFORT),
        durability=(DurabilityPolicy.TRANSIENT_LOCAL if profile.transient_local
                    else DurabilityPolicy.VOLATILE))


class _RclpyPub(Publisher):
    """An rclpy publisher of one topic."""

    def __init__(self, pub: Any, topic: str, cls: type = String):
        self._pub = pub
        self.topic = topic
        self.cls = cls

    def publish(self, data: Any) -> None:
        if not rclpy.ok():  # shutting down (SIGINT/SIGTERM): a late callback's output is moot
            return
        msg = self.cls()
        if self.cls is String:
            msg.data = data
        else:
            # set_message_fields puts the messages it builds into the lists it is handed
            set_message_fields(msg, for_rclpy(copy.deepcopy(data)))
        self._pub.publish(msg)

    def matched(self) -> int:
        return self._pub.get_subscription_count()


class _RclpyTimer(Timer):
    """An rclpy timer behind the port's Timer."""

    def __init__(self, timer: Any, period_s: float, callback: Callable[[], None]):
        super().__init__(period_s, callback, 0.0)
        self._timer = timer

    def cancel(self) -> None:
        super().cancel()
        self._timer.cancel()


class RclpyRuntime(Runtime):
    """A node of the real ROS 2 graph."""

    backend = 'rclpy'

    def __init__(self, node_name: str, ros_args: Optional[List[str]] = None,
                 parameters: Optional[Dict] = None, namespace: str = ''):
        """
        ``parameters``: the overrides as we read them from the same command line.

        ``namespace`` is the node's namespace before remapping (``PF_NAMESPACE``); rcl
        applies ``-r __ns:=`` and ``-r __node:=`` itself.
        """
        try:
            if not rclpy.ok():
                rclpy.init(args=['pf'] + list(ros_args or []))
            self.node = Node(node_name, namespace=namespace)
        except (NameValidationException, RuntimeError) as exc:  # RCLError is a RuntimeError
            raise ValueError(f'rclpy refused the command line: {exc}') from None
        super().__init__(self.node.get_name(), self.node.get_namespace(), parameters)
        self.logger = self.node.get_logger()
        self._callback_added = False
        self._refused: Dict[str, str] = {}

    def declare_parameter(self, name: str, default: Any, spec: Optional[ParamSpec] = None) -> Any:
        spec = spec if spec is not None else ParamSpec(default)
        if name in self._overrides:  # the same refusal, in the same words, as on dds
            parameters.check(name, self._overrides[name], spec)
        try:
            value = self.node.declare_parameter(name, default, descriptor(name, spec)).value
        except ParameterException as exc:
            raise ValueError(str(exc)) from None
        value = parameters.check(name, value, spec)
        self._specs[name] = spec
        self._params[name] = value
        return value

    def add_on_set_parameter(self, callback: Callable[[str, Any], Optional[str]]) -> None:
        super().add_on_set_parameter(callback)
        if not self._callback_added:
            self.node.add_pre_set_parameters_callback(self._before_set_parameters)
            self.node.add_on_set_parameters_callback(self._on_set_parameters)
            self._callback_added = True

    def _before_set_parameters(self, params: List[Parameter]) -> List[Parameter]:
        """
        Refuse, log and count a bad set before rclpy's own checks (its pre-set callback).

        rclpy refuses a read-only, mistyped or out-of-range value from its descriptors before
        any on-set callback runs, so without this such a refusal would be neither logged nor
        counted (``parameter:refused``) as on the other backends. The list is not changed:
        rclpy still refuses, with its own reason.
        """
        self._refused = {}
        for p in params:
            if p.name in self._specs:
                reason, _ = self._check(p.name, p.value)
                if reason:
                    self._refuse(p.name, reason)
                    self._refused[p.name] = reason
        return params

    def _on_set_parameters(self, params: List[Parameter]) -> SetParametersResult:
        """
        Run our checks and the node's live changes (rclpy's on-set callback), all or none.

        rclpy keeps none of a list this refuses, so neither does the node (an atomic set).
        """
        wanted = [p for p in params if p.name in self._specs]  # else being declared
        for p in wanted:
            if p.name in self._refused:  # already logged and counted before rclpy's checks
                return SetParametersResult(successful=False, reason=self._refused[p.name])
        ok, reason = self.set_parameters_atomically([(p.name, p.value) for p in wanted])
        return SetParametersResult(successful=ok, reason=reason)

    def set_parameter(self, name: str, value: Any) -> tuple:
        result = self.node.set_parameters([Parameter(name, value=value)])[0]
        return bool(result.successful), result.reason

    def create_publisher(self, topic: str, qos: QosProfile = DEFAULT_QOS,
                         msg_type: str = STRING) -> Publisher:
        cls = get_message(msg_type)
        return _RclpyPub(self.node.create_publisher(cls, topic, to_rclpy_qos(qos)), topic, cls)

    def create_subscription(self, topic: str, callback: Callable[[Any], None],
                            qos: QosProfile = DEFAULT_QOS, msg_type: str = STRING) -> Any:
        cls = get_message(msg_type)
        if cls is String:
            def on_msg(msg: Any) -> None:
                self._guarded(callback, msg.data)
        else:
            def on_msg(msg: Any) -> None:
                self._guarded(callback, from_rclpy(message_to_ordereddict(msg)))
        return self.node.create_subscription(cls, topic, on_msg, to_rclpy_qos(qos))

    def create_service(self, name: str, callback: TriggerCallback) -> bool:
        def handle(request: Any, response: Any) -> Any:
            try:
                response.success, response.message = callback()
            except Exception as exc:  # noqa: B902 - report, do not die
                response.success, response.message = False, f'error: {exc}'
            return response

        self.node.create_service(Trigger, name, handle)
        return True

    def create_timer(self, period_s: float, callback: Callable[[], None]) -> Timer:
        timer = self.node.create_timer(period_s, lambda: self._guarded(callback))
        return _RclpyTimer(timer, period_s, callback)

    def spin_once(self, timeout_s: float = 0.1) -> None:
        try:
            rclpy.spin_once(self.node, timeout_sec=timeout_s)
        except ExternalShutdownException:
            self.request_shutdown()

    def ok(self) -> bool:
        return super().ok() and rclpy.ok()

    def shutdown(self) -> None:
        self._stopped = True
        self.node.destroy_node()
        rclpy.try_shutdown()
