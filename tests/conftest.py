"""Fixtures shared by the test modules."""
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
