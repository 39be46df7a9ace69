"""Optimiser plugins, and the import graph: pf_ros never imports pf_sim_bridge."""
import ast
import pathlib
import subprocess
import sys

import numpy as np
import pytest

import pf_ros
from pf_ros.plugins import load_optimiser, PluginError, resolve


def _imports(path: pathlib.Path):
    tree = ast.parse(path.read_text())
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            yield from (a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom) and node.module:
            yield node.module


def test_pf_ros_source_never_imports_pf_sim_bridge():
    root = pathlib.Path(pf_ros.__file__).parent
    files = sorted(root.rglob('*.py'))
    assert len(files) > 10
    offenders = [(f.name, m) for f in files for m in _imports(f)
                 if m.split('.')[0] == 'pf_sim_bridge']
    assert offenders == []


def test_importing_the_learner_loads_no_world_until_a_plugin_is_asked_for():
    code = ('import sys, numpy as np; import pf_ros.loop, pf_ros.cmaes, pf_ros.lspi, '
            'pf_ros.plugins, pf_ros.learner_core; '
            'assert not any(m.startswith("pf_sim_bridge") for m in sys.modules); '
            'o = pf_ros.plugins.load_optimiser("cartpole_cmaes", np.random.default_rng(0)); '
            'print(o.dim, "pf_sim_bridge.cartpole" in sys.modules)')
    out = subprocess.run([sys.executable, '-P', '-c', code], capture_output=True, text=True,
                         timeout=120, cwd=pathlib.Path(pf_ros.__file__).parents[2] / 'tests')
    assert out.returncode == 0, out.stderr
    assert out.stdout.split()[-2:] == ['9', 'True']


def test_plugins_resolve_by_entry_point_and_by_dotted_path():
    rng = np.random.default_rng(0)
    opt = load_optimiser('bicycle_cmaes', rng, horizon=50, validate_horizon=100)
    assert opt.dim == 9 and opt.n_params == 205
    assert resolve('pf_sim_bridge.cartpole:learner_cmaes') is resolve('cartpole_cmaes')


def test_bad_plugin_names_give_clear_errors():
    with pytest.raises(PluginError, match='no optimiser'):
        resolve('no_such_optimiser')
    with pytest.raises(PluginError, match='cannot import'):
        resolve('no_such_module:factory')
    with pytest.raises(PluginError, match='has no'):
        resolve('pf_ros.plugins:nothing_here')
    with pytest.raises(PluginError, match='non-empty'):
        resolve('')
    with pytest.raises(PluginError, match='no dim'):
        load_optimiser('numpy:asarray', np.random.default_rng(0))
