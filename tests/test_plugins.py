"""Optimiser plugins, and the import graph: pf_ros never imports pf_sim_bridge."""
import ast
import pathlib
import subprocess
import sys
from types import SimpleNamespace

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
                         timeout=120, cwd=pathlib.Path(__file__).parent)  # not an install's
    assert out.returncode == 0, out.stderr
    assert out.stdout.split()[-2:] == ['9', 'True']


def test_plugins_resolve_by_entry_point_and_by_dotted_path():
    rng = np.random.default_rng(0)
    opt = load_optimiser('bicycle_cmaes', rng, horizon=50, validate_horizon=100)
    assert opt.dim == 6 and opt.n_params == 205  # the quadratic features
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


def _raising_factory(rng, **options):
    raise RuntimeError('the model file is missing')


def test_a_plugin_that_fails_to_build_or_load_is_refused_and_the_learner_waits(monkeypatch):
    from importlib import metadata
    from pf_ros.learner_core import LearnerConfig, LearnerCore
    with pytest.raises(PluginError, match='could not be built: RuntimeError: the model file'):
        load_optimiser(f'{__name__}:_raising_factory', np.random.default_rng(0))
    core = LearnerCore(LearnerConfig(task='toy', optimiser=f'{__name__}:_raising_factory'))
    assert [k for k, _ in core.begin()] == ['status'] and core.state == 'waiting_world'
    assert core.rejected == {'parameter:bad_optimiser': 1}
    missing = metadata.EntryPoint('toy_missing', 'toy_plugin_not_installed:factory',
                                  'pf_ros.optimisers')
    monkeypatch.setattr(metadata, 'entry_points', lambda group: [missing])
    with pytest.raises(PluginError, match="optimiser 'toy_missing' .* does not load"):
        resolve('toy_missing')


class _BrokenTask:
    """A task whose every run blows up."""

    def run(self, x, rng):
        return SimpleNamespace(ok=False, y=None)

    def close(self):
        pass


def test_the_humanoid_nominal_model_rolls_out_in_workers_and_marks_blow_ups():
    from pf_sim_bridge.humanoid.continuous import example_params, N_FEATURES
    from pf_sim_bridge.humanoid.model import HumanoidModel
    x = np.stack([example_params('rest'), example_params('raise_right')])
    model = HumanoidModel('reach', duration=0.4, processes=2)
    try:
        y = model.rollout(x, np.random.default_rng(0))
    finally:
        model.close()
    assert y.shape == (2, N_FEATURES) and np.all(np.isfinite(y))
    assert np.linalg.norm(y[0] - y[1]) > 0.01
    one = HumanoidModel('reach', duration=0.4, processes=1)
    try:
        one._task = _BrokenTask()
        assert np.all(np.isnan(one.rollout(x, np.random.default_rng(0))))
    finally:
        one.close()


def test_the_humanoid_plugin_is_named_by_its_task():
    opt = load_optimiser('nao_reach_cmaes', np.random.default_rng(0), duration=0.4,
                         processes=1)
    assert opt.dim == 23 and opt.n_params == 22
    opt.model.close()


@pytest.mark.parametrize('task', ['reach', 'wave', 'balance'])
def test_a_humanoid_task_file_gives_its_plugin_default_budget(task):
    # a query's latency is its rollouts: the shipped file and the plugin agree on the bound
    import inspect

    import yaml

    from pf_ros.runtime.params import load_params_file
    from pf_sim_bridge.humanoid.model import learner_cmaes
    root = pathlib.Path(__file__).resolve().parents[1]
    params = load_params_file(str(root / 'config' / f'nao_{task}.yaml'), 'learner')
    options = yaml.safe_load(params['optimiser_options'])
    assert params['optimiser'] == f'nao_{task}_cmaes'
    assert options['budget'] == inspect.signature(learner_cmaes).parameters['budget'].default


def test_the_humanoid_plugin_spends_at_most_its_budget_per_call():
    opt = load_optimiser('nao_reach_cmaes', np.random.default_rng(0), duration=0.2,
                         processes=1, budget=10, initial_random=4)
    try:
        opt.optimise(np.random.default_rng(1).normal(size=(3, 23)))
        for k in range(3):
            before = opt.rollouts_run
            opt.optimise(np.random.default_rng(2 + k).normal(size=(3, 23)))
            assert 0 < opt.rollouts_run - before <= 10
    finally:
        opt.model.close()
