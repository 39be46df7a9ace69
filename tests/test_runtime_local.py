"""The runtime port on the local backend, and backend choice (rclpy only where it imports)."""
import json
import signal
import subprocess
import sys
import threading
import time

import pytest

from pf_ros.runtime import latched, LATCHED_QOS, make_runtime, rclpy_available, shutdown_within
from pf_ros.runtime.local import LocalBus, LocalRuntime, spin_all


def test_delivery_is_asynchronous_and_latched_replays():
    bus = LocalBus()
    a, b = LocalRuntime('a', bus), LocalRuntime('b', bus)
    got = []
    b.create_subscription('/t', got.append)
    pub = a.create_publisher('/t')
    pub.publish('x')
    assert got == [] and b.pending() == 1  # like DDS: the callback runs when b spins
    b.spin_once()
    assert got == ['x']
    lp = a.create_publisher('/l', latched(2))
    for text in ('1', '2', '3'):
        lp.publish(text)
    late = []
    b.create_subscription('/l', late.append, LATCHED_QOS)  # depth 1 reader: the last one
    deep = []
    b.create_subscription('/l', deep.append, latched(5))
    b.spin_once()
    assert late == ['3'] and deep == ['2', '3']
    volatile = []
    b.create_subscription('/t', volatile.append)  # volatile: no history
    b.spin_once()
    assert volatile == []


def test_callback_exceptions_are_logged_not_fatal():
    bus = LocalBus()
    rt = LocalRuntime('n', bus)
    seen = []

    def bad(data):
        seen.append(data)
        raise RuntimeError('boom')

    rt.create_subscription('/t', bad)
    pub = LocalRuntime('p', bus).create_publisher('/t')
    pub.publish('1')
    pub.publish('2')
    rt.spin_once()
    assert seen == ['1', '2'] and rt.callback_errors == 2 and rt.ok()


def test_timers_services_and_names():
    bus = LocalBus()
    rt = LocalRuntime('n', bus, namespace='/robot')
    ticks = []
    rt.create_timer(0.01, lambda: ticks.append(1))
    assert spin_all([rt], lambda: len(ticks) >= 3, timeout_s=5)
    assert rt.create_service('~/reset', lambda: (True, 'done'))
    assert bus.call('/robot/n/reset') == (True, 'done') and bus.call('/nope') is None
    assert rt.resolve_topic_name('pf/x') == '/robot/pf/x'
    assert rt.resolve_topic_name('/pf/x') == '/pf/x'
    rt.request_shutdown()
    assert not rt.ok() and rt.spin(until=lambda: False) is False


def test_auto_transport_takes_rclpy_only_where_it_imports(monkeypatch):
    monkeypatch.delenv('PF_TRANSPORT', raising=False)
    pytest.importorskip('cyclonedds')
    rt, ros = make_runtime('probe_auto', [])
    try:
        assert rt.backend == ('rclpy' if rclpy_available() else 'dds')
    finally:
        rt.shutdown()


def test_rclpy_backend_for_real():
    """Runs only where ROS 2 Jazzy's rclpy imports (skipped on machines without ROS)."""
    if not rclpy_available():
        pytest.skip('rclpy (ROS 2) is not installed here')
    from pf_ros.runtime.rclpy_backend import RclpyRuntime
    rt = RclpyRuntime('pf_rclpy_probe', ros_args=['--ros-args', '-p', 'seed:=5'])
    try:
        assert rt.declare_parameter('seed', 0) == 5
        got = []
        rt.create_subscription('/pf/rclpy_probe', got.append, LATCHED_QOS)
        pub = rt.create_publisher('/pf/rclpy_probe', LATCHED_QOS)
        pub.publish('hello')
        assert rt.spin(until=lambda: got, timeout_s=10) and got == ['hello']
        assert rt.create_service('/pf_rclpy_probe/reset', lambda: (True, 'ok'))
    finally:
        rt.shutdown()


def test_rclpy_parameters_descriptors_and_live_set():
    """Runs only where rclpy imports: descriptors, strict overrides, live and read-only sets."""
    if not rclpy_available():
        pytest.skip('rclpy (ROS 2) is not installed here')
    from pf_ros.runtime.parameters import ParamSpec
    from pf_ros.runtime.rclpy_backend import RclpyRuntime
    # the overrides as make_runtime hands them: rclpy's command line and our reading of it
    rt = RclpyRuntime('pf_rclpy_params', ros_args=['--ros-args', '-p', 'fixed:=3'],
                      parameters={'fixed': 3})
    try:
        assert rt.declare_parameter('fixed', 1, ParamSpec(1, 'start-up only')) == 3
        rt.declare_parameter('live', 0.5, ParamSpec(0.5, 'live', read_only=False, low=0.0,
                                                    high=1.0))
        seen = []
        rt.add_on_set_parameter(lambda n, v: seen.append((n, v)))
        assert rt.set_parameter('live', 0.75) == (True, '') and seen == [('live', 0.75)]
        refused = []
        rt.add_on_refused_parameter(lambda n, why: refused.append(n))
        ok, why = rt.set_parameter('fixed', 4)
        assert not ok and rt.get_parameter('fixed') == 3
        # rclpy refuses read-only, mistyped and out-of-range values from the descriptor before
        # any on-set callback: each is still logged and counted, once, as on the other backends
        assert not rt.set_parameter('live', 1)[0] and not rt.set_parameter('live', 2.0)[0]
        assert refused == ['fixed', 'live', 'live'] and rt.get_parameter('live') == 0.75
        rt.declare_parameter('mode', 'a', ParamSpec('a', 'choice', read_only=False,
                                                    choices=('a', 'b')))
        ok, why = rt.set_parameter('mode', 'c')
        assert not ok and 'not one of' in why and refused[-1] == 'mode' and len(refused) == 4
        d = rt.node.describe_parameter('live')
        assert d.description == 'live' and d.floating_point_range[0].to_value == 1.0
        # an atomic set the node refuses part way: rclpy keeps none of it, nor does the node
        from rclpy.parameter import Parameter
        rt.declare_parameter('other', 0.5, ParamSpec(0.5, 'live', read_only=False, low=0.0,
                                                     high=1.0))
        rt.add_on_set_parameter(lambda n, v: 'not 0' if (n, v) == ('other', 0.0) else None)
        seen.clear()
        result = rt.node.set_parameters_atomically(
            [Parameter('live', value=0.25), Parameter('other', value=0.0)])
        assert not result.successful and result.reason == 'not 0'
        assert rt.get_parameter('live') == 0.75 and rt.node.get_parameter('live').value == 0.75
        assert seen == [('live', 0.25), ('other', 0.0), ('live', 0.75)]  # then set back
        with pytest.raises(ValueError, match='expected a double'):
            RclpyRuntime('pf_rclpy_bad', parameters={'x': 1}).declare_parameter('x', 0.5)
    finally:
        rt.shutdown()


def test_rclpy_standard_message_types_round_trip():
    """Runs only where rclpy imports: the common_interfaces types as the port's dicts."""
    if not rclpy_available():
        pytest.skip('rclpy (ROS 2) is not installed here')
    from pf_ros import standard_msgs as S
    from pf_ros.runtime.rclpy_backend import RclpyRuntime
    rt = RclpyRuntime('pf_rclpy_types')
    sent = {
        S.JOINT_STATE: S.joint_state(['a', 'b'], [0.1, 0.2], [0.0, 1.0], 12.5),
        S.FLOAT64_MULTI_ARRAY: S.utility_estimate([1.0, 2.0], [0.1, 0.2]),
        S.DIAGNOSTIC_ARRAY: {'header': S.header(1.0), 'status': [{
            'level': S.WARN, 'name': '/n', 'message': 'm', 'hardware_id': 'h',
            'values': [{'key': 'k', 'value': 'v'}]}]},
    }
    got = {}
    try:
        for i, (msg_type, data) in enumerate(sent.items()):
            topic = f'/pf/rclpy_types_{i}'
            rt.create_subscription(topic, lambda m, t=msg_type: got.__setitem__(t, m),
                                   LATCHED_QOS, msg_type)
            pub = rt.create_publisher(topic, LATCHED_QOS, msg_type)
            pub.publish(data)
            pub.publish(data)  # the dict is left as it was: it can be sent again
        assert rt.spin(until=lambda: len(got) == len(sent), timeout_s=10)
        assert json.loads(json.dumps(got)) == json.loads(json.dumps(sent))
    finally:
        rt.shutdown()


def test_shutdown_within_gives_up_on_a_hung_middleware_and_reports_it():
    """A runtime whose shutdown never returns is left behind after the time given."""
    release = threading.Event()

    class Hung:

        def shutdown(self):
            release.wait(30)

    class Quick:

        closed = False

        def shutdown(self):
            Quick.closed = True

    start = time.monotonic()
    assert shutdown_within(Hung(), 0.2) is False
    assert time.monotonic() - start < 5
    release.set()
    assert shutdown_within(Quick(), 5.0) is True and Quick.closed


def test_a_node_whose_middleware_hangs_at_exit_still_exits(tmp_path):
    """run_node leaves (status 0, a warning) when the runtime's shutdown never returns."""
    script = tmp_path / 'hung_node.py'
    script.write_text(
        'import threading, sys\n'
        'from pf_ros.graph import run_node\n'
        'from pf_ros.runtime.local import LocalRuntime\n'
        'LocalRuntime.shutdown = lambda self: threading.Event().wait(600)\n'
        'class Node:\n'
        '    def __init__(self, rt):\n'
        '        rt.request_shutdown()\n'
        '    def close(self):\n'
        '        print("node closed", flush=True)\n'
        "sys.exit(run_node('hung', Node, ['--transport', 'local']))\n")
    start = time.monotonic()
    proc = subprocess.run([sys.executable, str(script)], capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert 'node closed' in proc.stdout
    assert 'did not close within 5 s' in proc.stdout + proc.stderr
    assert time.monotonic() - start < 30


@pytest.mark.parametrize('says, expected', [(False, 0), (True, 130)])
def test_run_node_exits_with_the_status_the_node_gives_an_interrupt(tmp_path, says, expected):
    """A node ended by SIGINT exits 0, unless it says otherwise (a terminal session: 130)."""
    script = tmp_path / 'node.py'
    script.write_text(
        'import sys\n'
        'from pf_ros.graph import NodeShell, run_node\n'
        'class Node(NodeShell):\n'
        '    def __init__(self, rt):\n'
        '        super().__init__(rt)\n'
        '        print("spinning", flush=True)\n'
        '    def exit_status(self, interrupted):\n'
        f'        return 130 if interrupted and {says} else 0\n'
        "sys.exit(run_node('n', Node, ['--transport', 'local']))\n")
    proc = subprocess.Popen([sys.executable, str(script)], stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == 'spinning'
        time.sleep(0.2)
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=30) == expected
    finally:
        proc.kill()
