"""Runtime port and backends (rclpy, dds, local), chosen with ``--transport``."""
import os
import signal
import sys
import threading
from typing import Optional, Sequence, Tuple

from pf_ros.runtime import names
from pf_ros.runtime.params import parse_args, resolve_parameters, RosArgs
from pf_ros.runtime.port import (
    DEFAULT_QOS, latched, LATCHED_QOS, Publisher, QosProfile, Runtime,
)

__all__ = [
    'DEFAULT_QOS', 'LATCHED_QOS', 'latched', 'make_runtime', 'Publisher', 'QosProfile',
    'rclpy_available', 'Runtime', 'RosArgs', 'shutdown_or_leave', 'shutdown_within',
]


def rclpy_available() -> bool:
    """Return True when rclpy (and std_msgs, std_srvs) import."""
    try:
        import rclpy  # noqa: F401
        from std_msgs.msg import String  # noqa: F401
        from std_srvs.srv import Trigger  # noqa: F401
    except ImportError:
        return False
    return True


def make_runtime(node_name: str, argv: Optional[Sequence[str]] = None,
                 bus: object = None) -> Tuple[Runtime, RosArgs]:
    """
    Return the runtime a node's ``main`` asks for on its command line (and PF_TRANSPORT).

    ``auto`` takes rclpy when it imports, else dds. Returns the runtime and the parsed args
    (``rest`` holds what neither ROS nor ``--transport`` claimed).
    """
    ros = parse_args(argv)
    transport = ros.transport
    if transport == 'auto':
        transport = 'rclpy' if rclpy_available() else 'dds'
    name = names.node_name(ros.remaps, node_name)
    base_namespace = os.environ.get('PF_NAMESPACE', '/') or '/'
    namespace = names.node_namespace(ros.remaps, name, base_namespace)
    params = resolve_parameters(ros, name, namespace)  # also checks files: same errors
    if transport == 'rclpy':
        try:
            from pf_ros.runtime.rclpy_backend import RclpyRuntime
        except ImportError as exc:
            raise ValueError(f'--transport rclpy: ROS 2 does not import here ({exc}); source '
                             "ROS 2 Jazzy's setup.bash first, or use --transport dds") from None
        return RclpyRuntime(node_name, ros_args=ros.ros_args, parameters=params,
                            namespace=base_namespace), ros
    if transport == 'dds':
        from pf_ros.runtime.dds import DdsRuntime
        rt: Runtime = DdsRuntime(name, namespace, params, remaps=ros.remaps)
    else:
        from pf_ros.runtime.local import LocalRuntime
        rt = LocalRuntime(name, bus, namespace, params, remaps=ros.remaps)
    return rt, ros


def install_signal_handlers(rt: Runtime) -> None:
    """SIGINT/SIGTERM make ``rt.spin()`` return so ``main`` can shut down cleanly."""
    if rt.backend == 'rclpy':
        return  # rclpy.init installs its own handlers

    def handler(signum, frame):  # noqa: ANN001
        rt.request_shutdown()
        raise KeyboardInterrupt  # leave a long callback too; main() cleans up

    signal.signal(signal.SIGINT, handler)
    signal.signal(signal.SIGTERM, handler)


def shutdown_within(rt: Runtime, seconds: float = 5.0) -> bool:
    """
    Shut a runtime down, giving up after ``seconds``; return True when it finished.

    Cyclone DDS was seen once (under heavy load) to hang for good deleting a reader at exit. A
    process whose results are written must still exit: on False a caller flushes its output
    and leaves with os._exit.
    """
    closing = threading.Thread(target=rt.shutdown, name='shutdown', daemon=True)
    closing.start()
    closing.join(seconds)
    return not closing.is_alive()


def shutdown_or_leave(rt: Runtime, code: int, seconds: float = 5.0) -> None:
    """
    Shut a runtime down at the end of a process; if it hangs, say so and exit with ``code``.

    For a process whose state is already closed and durable (a node, the session monitor):
    it must exit when stopped, even when the middleware does not close (see shutdown_within).
    """
    if shutdown_within(rt, seconds):
        return
    rt.logger.warning(f'the middleware did not close within {seconds:g} s; leaving without it')
    sys.stdout.flush()
    sys.stderr.flush()
    os._exit(code)
