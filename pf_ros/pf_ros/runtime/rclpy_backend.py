"""The rclpy backend: the real ROS 2 client library (Jazzy API), kept thin.

rclpy parses ``--ros-args`` itself (``-p``, ``--params-file``, remaps) in ``rclpy.init``;
parameters are declared on the node with their defaults. Every call here is one of rclpy's
documented Jazzy calls: ``rclpy.init``, ``Node(...)``, ``create_publisher``,
``create_subscription``, ``create_service``, ``create_timer``, ``declare_parameter``,
``rclpy.spin_once``, ``destroy_node``, ``rclpy.try_shutdown``.
"""
from typing import Any, Callable, Dict, List, Optional

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import String
from std_srvs.srv import Trigger

from pf_ros.runtime.port import (
    coerce, DEFAULT_QOS, Publisher, QosProfile, Runtime, Timer, TriggerCallback,
)


def to_rclpy_qos(profile: QosProfile) -> QoSProfile:
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST, depth=max(1, profile.depth),
        reliability=(ReliabilityPolicy.RELIABLE if profile.reliable
                     else ReliabilityPolicy.BEST_EFFORT),
        durability=(DurabilityPolicy.TRANSIENT_LOCAL if profile.transient_local
                    else DurabilityPolicy.VOLATILE))


class _RclpyPub(Publisher):
    def __init__(self, pub: Any, topic: str):
        self._pub = pub
        self.topic = topic

    def publish(self, data: str) -> None:
        if not rclpy.ok():  # shutting down (SIGINT/SIGTERM): a late callback's output is moot
            return
        msg = String()
        msg.data = data
        self._pub.publish(msg)

    def matched(self) -> int:
        return self._pub.get_subscription_count()


class _RclpyTimer(Timer):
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
                 parameters: Optional[Dict] = None):
        if not rclpy.ok():
            rclpy.init(args=['pf'] + list(ros_args or []))
        self.node = Node(node_name)
        super().__init__(self.node.get_name(), self.node.get_namespace(), parameters)
        self.logger = self.node.get_logger()

    def declare_parameter(self, name: str, default: Any) -> Any:
        value = self.node.declare_parameter(name, default).value
        if name in self._overrides:  # only the non-ROS overrides given to the constructor
            value = self._overrides[name]
        if default is not None and value is not None:
            value = coerce(value, default, name)
        self._params[name] = value
        return value

    def create_publisher(self, topic: str, qos: QosProfile = DEFAULT_QOS) -> Publisher:
        return _RclpyPub(self.node.create_publisher(String, topic, to_rclpy_qos(qos)), topic)

    def create_subscription(self, topic: str, callback: Callable[[str], None],
                            qos: QosProfile = DEFAULT_QOS) -> Any:
        return self.node.create_subscription(
            String, topic, lambda msg: self._guarded(callback, msg.data), to_rclpy_qos(qos))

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
