"""Fixtures shared by the test modules."""
import pytest


@pytest.fixture(scope='module')
def robot():
    """One simulated humanoid (DIRECT mode) per test module."""
    from pf_sim_bridge.humanoid.robot import Humanoid
    r = Humanoid()
    yield r
    r.close()
