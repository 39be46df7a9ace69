"""scripts/bench_continuous.py: its world options reach the worlds and plugins."""
import numpy as np
import pytest


def test_bicycle_features_and_humanoid_budget_options_reach_the_world_and_plugin(script):
    bench = script('bench_continuous')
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


def test_an_unknown_feature_set_is_refused(script):
    with pytest.raises(SystemExit) as exc:
        script('bench_continuous').main(['--bicycle-features', 'cubic', '--worlds', 'bicycle'])
    assert exc.value.code == 2
