"""Fixtures shared by the test modules."""
import importlib.util
import os

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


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
