"""Fixtures shared by the test modules."""
import contextlib
import importlib.util
import os

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
LOOPBACK = 'file://' + os.path.join(ROOT, 'config', 'cyclonedds_loopback.xml')


@pytest.fixture
def script():
    """Load a module of scripts/ by name (the benchmarks are scripts, not a package)."""
    def load(name):
        spec = importlib.util.spec_from_file_location(
            name, os.path.join(ROOT, 'scripts', f'{name}.py'))
        module = importlib.util.module_from_spec(spec)
        spec.loader.exec_module(module)
        return module
    return load


@pytest.fixture(scope='module')
def robot():
    """One simulated humanoid (DIRECT mode) per test module."""
    from pf_sim_bridge.humanoid.robot import Humanoid
    r = Humanoid()
    yield r
    r.close()


@pytest.fixture
def dds_domain(monkeypatch):
    """
    Give the test a ROS_DOMAIN_ID no process here uses (claimed) and loopback DDS.

    Both are set in os.environ (for the test's own participants and the processes it starts);
    the domain is the value. A random domain could meet another run's nodes (a second CI job,
    a lingering process) and their messages would count in this test's figures.
    """
    from pf_ros.domain import free_domain, release
    domain = free_domain(os.getpid())
    monkeypatch.setenv('ROS_DOMAIN_ID', str(domain))
    monkeypatch.setenv('CYCLONEDDS_URI', LOOPBACK)
    yield str(domain)
    release(domain)


@pytest.fixture
def rclpy_context():
    """
    Give a factory of rclpy contexts on a ROS command line (``with f('-r', 'x:=y') as ctx``).

    Skips the test where ROS 2 Jazzy's rclpy does not import; rcl's refusal of the command
    line raises on entering, as ``rclpy.init`` does.
    """
    from pf_ros.runtime import rclpy_available
    if not rclpy_available():
        pytest.skip('rclpy (ROS 2) is not installed here')
    import rclpy

    @contextlib.contextmanager
    def context(*ros_args: str):
        ctx = rclpy.Context()
        rclpy.init(args=['pf_test', '--ros-args', *ros_args], context=ctx)
        try:
            yield ctx
        finally:
            rclpy.shutdown(context=ctx)
    return context
