"""scripts/bench_continuous.py: its world options reach the worlds and plugins."""
import importlib.util
import os

import numpy as np
import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _bench():
    spec = importlib.util.spec_from_file_location(
        'bench_continuous', os.path.join(ROOT, 'scripts', 'bench_continuous.py'))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_bicycle_features_and_humanoid_budget_options_reach_the_world_and_plugin():
    bench = _bench()
    for features, dim in (('bumps', 9), ('quadratic', 6)):
        factory, optimisers, _ = bench._world('bicycle', bicycle_features=features)
        world = factory()
        assert world.dim == dim and optimisers['cmaes'](world, np.random.default_rng(0)).dim == dim
    factory, optimisers, _ = bench._world('nao_reach', model_budget=10)
    world = factory()
    try:
        opt = optimisers['cmaes'](world, np.random.default_rng(0))
        assert opt.config.budget == 10
        opt.close()
    finally:
        world.close()


def test_an_unknown_feature_set_is_refused():
    with pytest.raises(SystemExit) as exc:
        _bench().main(['--bicycle-features', 'cubic', '--worlds', 'bicycle'])
    assert exc.value.code == 2
