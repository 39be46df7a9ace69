"""The paper's cartpole and bicycle, LSPI, and their optimisers (short runs)."""
import numpy as np
import pytest

from pf_ros.lspi import greedy_actions, LSPIOptimiser
from pf_sim_bridge import bicycle, cartpole
from pf_sim_bridge.experiment import queries_to_success, run_scripted_session


def test_lstd_features_of_a_two_state_chain_are_exact():
    # state 0 -> state 1 -> terminal; one action, indicator basis: mu(0) = phi(0) + g phi(1)
    basis = np.array([[1.0, 0.0], [0.0, 1.0]])
    opt = LSPIOptimiser(basis, np.zeros(2, int), np.array([[0.0, 1.0], [0.0, 0.0]]),
                        np.array([False, True]), np.eye(2), basis[:1], 1, 0.9)
    _, ybar = opt.optimise(np.array([[1.0, 0.0]]))
    np.testing.assert_allclose(ybar[0], 0.1 * np.array([1.0, 0.9]), atol=1e-5)


def test_lspi_prefers_the_action_that_reaches_the_rewarded_state():
    # from state 0, action 1 reaches state 1 (rewarded), action 0 stays in 0
    basis = np.eye(2)
    s = np.array([0, 0, 1, 1])
    a = np.array([0, 1, 0, 1])
    s2 = np.array([0, 1, 1, 1])
    opt = LSPIOptimiser(basis[s], a, basis[s2], np.zeros(4, bool), basis[s], basis[:1], 2, 0.9)
    policies, ybar = opt.optimise(np.array([[0.0, 1.0], [1.0, 0.0]]))
    assert greedy_actions(policies[0], basis[:1], 2)[0, 0] == 1
    assert greedy_actions(policies[1], basis[:1], 2)[0, 0] == 0
    assert ybar[0, 1] > 0.8 and ybar[1, 0] > 0.99


def test_cartpole_dynamics_fall_without_control_and_features_lie_in_the_unit_ball():
    world = cartpole.CartPole(n_steps=300)
    rng = np.random.default_rng(0)
    idle = np.array([0.0, 0.0, 0.0])   # never pushes
    run = world.run(idle, rng)
    assert run.steps_balanced < 50 and run.utility == run.steps_balanced / 300
    good = np.array([0.6, 0.5, 0.0])   # pushes toward the lean
    assert world.run(good, rng).utility == 1.0
    assert np.linalg.norm(run.y) <= 1.0
    assert 0.0 < world.random_policy_value() < 0.05 and world.optimal_value() == 1.0


def test_cartpole_refuses_bad_policies():
    world = cartpole.CartPole(n_steps=10)
    rng = np.random.default_rng(0)
    for bad in (np.zeros(4), np.array([np.nan, 0, 0]), np.array([2.0, 0, 0]), 'abc'):
        with pytest.raises(ValueError):
            world.run(bad, rng)


def test_cartpole_lspi_balances_for_the_upright_utility():
    world = cartpole.CartPole(n_steps=500)
    opt = cartpole.lspi_optimiser(world, np.random.default_rng(0), n_triplets=10000)
    w = np.zeros((1, 9))
    w[0, 4] = 1.0  # the bump at the upright rest state
    policies, ybar = opt.optimise(w)
    assert world.policy_value(policies[0]) == 1.0 and ybar[0, 4] > 0


def test_cartpole_cmaes_features_match_demonstrations():
    world = cartpole.CartPole(n_steps=300)
    rng = np.random.default_rng(0)
    opt = cartpole.cmaes_optimiser(world, rng)
    w = np.zeros((1, 9))
    w[0, 4] = 1.0
    policies, ybar = opt.optimise(w)
    demo = np.mean([world.run(policies[0], rng).y for _ in range(8)], axis=0)
    assert world.policy_value(policies[0]) == 1.0
    np.testing.assert_allclose(ybar[0], demo, atol=0.03)


def test_bicycle_network_size_and_a_fall_without_control():
    world = bicycle.Bicycle(n_steps=2000)
    assert bicycle.N_PARAMS == 205
    run = world.run(np.zeros(bicycle.N_PARAMS), np.random.default_rng(0))
    assert 50 < run.steps < 1000 and 0.0 < run.utility < run.steps / 2000
    assert np.linalg.norm(run.y) <= 1.0
    with pytest.raises(ValueError, match='205'):
        world.run(np.zeros(10), np.random.default_rng(0))
    with pytest.raises(ValueError, match='NaN'):
        world.run(np.full(bicycle.N_PARAMS, np.nan), np.random.default_rng(0))


def test_bicycle_quadratic_features_hold_the_true_utility_linearly():
    # 1 - (omega / 12 deg)^2 per step ridden, averaged over the demonstration: y_1 - y_3
    world = bicycle.Bicycle(n_steps=1500)
    assert world.dim == 6 == bicycle.FEATURE_SETS['quadratic']
    x = np.random.default_rng(3).normal(0, 0.5, (6, bicycle.N_PARAMS))
    runs = [world.run(p, np.random.default_rng(i)) for i, p in enumerate(x)]
    assert len({r.steps for r in runs}) > 1  # rides of different lengths
    for run in runs:
        assert run.y[0] == pytest.approx(run.steps / 1500)
        assert run.y[0] - run.y[2] == pytest.approx(run.utility, abs=1e-12)
        assert np.all(np.abs(run.y) <= 1.0)


def test_bicycle_bump_features_kept_as_an_option():
    bumps = bicycle.Bicycle(n_steps=300, features='bumps')
    quad = bicycle.Bicycle(n_steps=300)
    assert bumps.dim == 9
    x = np.random.default_rng(4).normal(0, 0.5, bicycle.N_PARAMS)
    a, b = bumps.run(x, np.random.default_rng(0)), quad.run(x, np.random.default_rng(0))
    assert a.steps == b.steps and a.utility == b.utility  # the same ride, other features
    assert a.y.shape == (9,) and np.linalg.norm(a.y) <= 1.0
    opt = bicycle.learner_cmaes(np.random.default_rng(0), horizon=50, validate_horizon=60,
                                features='bumps')
    assert opt.dim == 9
    with pytest.raises(ValueError, match='features'):
        bicycle.Bicycle(features='cubic')


def test_bicycle_batched_simulation_equals_one_by_one(monkeypatch):
    monkeypatch.setattr(bicycle, 'NOISE', 0.0)  # the same ride whatever the noise stream
    world = bicycle.Bicycle(n_steps=400)
    x = np.random.default_rng(1).normal(0, 0.5, (3, bicycle.N_PARAMS))
    feat, up, steps = world.simulate(x, np.random.default_rng(5))
    for i in range(3):
        f1, u1, s1 = world.simulate(x[i:i + 1], np.random.default_rng(9))
        np.testing.assert_allclose(f1[0], feat[i])
        assert s1[0] == steps[i] and u1[0] == pytest.approx(up[i])


def test_bicycle_nan_states_end_a_ride_as_a_fall():
    world = bicycle.Bicycle(n_steps=100)

    def broken(idx, states):
        return np.full((len(idx), 2), np.nan)
    feat, up, steps = world.simulate(2, np.random.default_rng(0), controller=broken)
    assert np.all(np.isfinite(feat)) and np.all(steps == 0) and np.all(up == 0)


def test_cartpole_session_reaches_the_optimum_with_lspi():
    world = cartpole.CartPole(n_steps=600)
    from pf_ros.loop import PFConfig

    def make(w, rng):
        return cartpole.lspi_optimiser(w, rng, n_triplets=8000)
    result = run_scripted_session(world, 0.25, PFConfig(n_samples=300, restarts=2), 3, 0,
                                  make_optimiser=make)
    assert len(result.normalised) == 3
    assert result.queries_to_success == queries_to_success(result.normalised)
    assert max(result.normalised) >= 0.95


def test_lspi_reuses_the_evaluation_of_a_policy_it_has_met():
    world = cartpole.CartPole(n_steps=10)
    opt = cartpole.lspi_optimiser(world, np.random.default_rng(0), n_triplets=3000)
    w = np.random.default_rng(1).standard_normal((2, 9))
    first = opt.optimise(w)
    solves = opt.solves
    again = opt.optimise(w)
    assert opt.solves == solves > 0
    np.testing.assert_allclose(first[1], again[1])
    opt.cache_size = 0   # without the cache: the same answer, computed again
    fresh = opt.optimise(w)
    assert opt.solves > solves
    np.testing.assert_allclose(first[1], fresh[1])
