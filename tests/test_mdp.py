"""Discrete worlds: transition estimation, backward induction, expected features."""
import itertools

import numpy as np
import pytest

from pf_ros.loop import PAPER_CONFIG, PFConfig, PFLoop
from pf_ros.mdp import (count_transitions, discounted_features, estimate_transitions,
                        expected_features, policy_iteration, policy_occupancy, pool_slips,
                        TabularOptimiser, transitions_from_counts)
from pf_sim_bridge.gridworld import GridWorld


def test_estimated_model_converges_and_unseen_pairs_stay_put():
    world = GridWorld()
    rng = np.random.default_rng(0)
    model = estimate_transitions(world.random_triplets(200_000, rng), 25, 5)
    assert np.abs(model - world.transitions).max() < 0.03
    sparse = estimate_transitions(np.array([[0, 3, 1]]), 25, 5)
    assert sparse[3, 0, 1] == 1.0 and sparse[1, 7, 7] == 1.0
    np.testing.assert_allclose(sparse.sum(axis=2), 1.0)


@pytest.mark.parametrize('bad', [np.array([[0, 9, 1]]), np.array([[0, 1]]),
                                 np.array([[0.5, 1, 1]]), np.array([[30, 1, 1]])])
def test_bad_triplets_are_refused(bad):
    with pytest.raises(ValueError):
        estimate_transitions(bad, 25, 5)


def test_expected_features_by_linear_solve_match_rollouts():
    world = GridWorld(horizon=60)  # runs of 60 steps, so that 3,000 of them take seconds
    rng = np.random.default_rng(1)
    policy = rng.integers(5, size=25)
    exact = expected_features(world.transitions, policy, world.start, world.features,
                              world.gamma, world.horizon)
    assert exact.sum() == pytest.approx(1.0)
    mc = np.mean([world.demonstrate(policy, rng) for _ in range(3000)], axis=0)
    assert np.abs(mc - exact).max() < 0.01


def test_finite_horizon_occupancy_equals_direct_sum():
    world = GridWorld()
    policy = np.full(25, 3)
    p_pi = world.transitions[policy, np.arange(25)]
    d, acc = np.eye(25)[0], np.zeros(25)
    for t in range(7):
        acc += world.gamma ** t * d
        d = d @ p_pi
    direct = acc / acc.sum()
    np.testing.assert_allclose(
        expected_features(world.transitions, policy, 0, np.eye(25), world.gamma, 7), direct)
    states = [0, 1, 1, 2]
    y = discounted_features(states, np.eye(25), 0.5)
    np.testing.assert_allclose(y[:3], np.array([1, 0.5 + 0.25, 0.125]) / 1.875)


def test_policy_iteration_is_optimal_and_batched():
    world = GridWorld()
    rng = np.random.default_rng(2)
    rewards = rng.standard_normal((6, 25))
    batch = policy_iteration(world.transitions, rewards, world.gamma)
    for k in range(6):
        single = policy_iteration(world.transitions, rewards[k], world.gamma)
        np.testing.assert_array_equal(single, batch[k])
        value = expected_features(world.transitions, single, 0, np.eye(25),
                                  world.gamma) @ rewards[k]
        for _ in range(50):  # no random deterministic policy does better
            other = rng.integers(5, size=25)
            assert value >= expected_features(world.transitions, other, 0, np.eye(25),
                                              world.gamma) @ rewards[k] - 1e-12


def test_optimiser_reaches_the_target_for_the_true_utility():
    world = GridWorld()
    opt = TabularOptimiser(world.transitions, world.features, world.start, world.gamma,
                           world.horizon)
    policy, ybar = opt.optimise(world.w_star[None, :])
    assert ybar.shape == (1, 25)
    assert ybar[0, world.target].sum() > 0.4
    assert world.policy_value(policy[0]) == pytest.approx(world.optimal_value())
    assert world.random_policy_value() < world.optimal_value()


def _random_model(rng, n_states, n_actions):
    p = rng.random((n_actions, n_states, n_states)) ** 3
    return p / p.sum(axis=2, keepdims=True)


@pytest.mark.parametrize('seed', range(4))
def test_backward_induction_is_the_optimum_over_all_time_dependent_policies(seed):
    """Brute force over every table (T, S) on small worlds with a horizon."""
    rng = np.random.default_rng(seed)
    n_states, n_actions, horizon, gamma = 3, 2, 4, 0.8
    model = _random_model(rng, n_states, n_actions)
    feats = rng.standard_normal((n_states, 2))
    opt = TabularOptimiser(model, feats, 0, gamma, horizon)
    w = rng.standard_normal((5, 2))
    tables, ybar = opt.optimise(w)
    assert tables.shape == (5, horizon - 1, n_states)
    rows = np.array(list(itertools.product(range(n_actions), repeat=n_states)))
    every = rows[np.array(list(itertools.product(range(len(rows)), repeat=horizon - 1)))]
    values = opt.expected_features(every) @ w.T                       # (policies, 5)
    np.testing.assert_allclose((ybar * w).sum(axis=1), values.max(axis=0), atol=1e-12)
    stationary = opt.expected_features(rows[:, None, :]) @ w.T
    assert np.all(stationary.max(axis=0) <= values.max(axis=0) + 1e-12)


@pytest.mark.parametrize('seed', range(3))
def test_horizon_shares_are_the_longest_undiscounted_stay_over_all_policies(seed):
    """Brute force: for each state, the most of the horizon any time-dependent table spends."""
    rng = np.random.default_rng(seed)
    n_states, n_actions, horizon = 3, 2, 4
    model = _random_model(rng, n_states, n_actions)
    opt = TabularOptimiser(model, np.eye(n_states), 0, 0.8, horizon)
    rows = np.array(list(itertools.product(range(n_actions), repeat=n_states)))
    every = rows[np.array(list(itertools.product(range(len(rows)), repeat=horizon - 1)))]
    undiscounted = policy_occupancy(model, every, 0, 1.0, horizon)     # (policies, S)
    np.testing.assert_allclose(opt.horizon_shares(), undiscounted.max(axis=0), atol=1e-12)
    chain = TabularOptimiser(np.stack([np.eye(3)[[1, 2, 2]], np.eye(3)]), np.eye(3), 0, 0.5, 4)
    np.testing.assert_allclose(chain.horizon_shares(), [1.0, 0.75, 0.5])  # no discount
    assert np.all(TabularOptimiser(model, np.eye(3), 0, 0.8).horizon_shares() == 1.0)


def test_time_dependent_expected_features_match_rollouts():
    world = GridWorld(horizon=12)
    rng = np.random.default_rng(5)
    table = rng.integers(5, size=(11, 25))
    exact = expected_features(world.transitions, table, world.start, world.features,
                              world.gamma, world.horizon)
    mc = np.mean([world.demonstrate(table, rng) for _ in range(4000)], axis=0)
    assert np.abs(mc - exact).max() < 0.01
    run = world.run(table, rng)
    assert run.triplets.shape == (11, 3) and run.utility == pytest.approx(world.w_star @ run.y)
    np.testing.assert_array_equal(run.triplets[:, 1], table[np.arange(11), run.triplets[:, 0]])


def test_demonstrated_moves_refine_the_model():
    world = GridWorld()
    rng = np.random.default_rng(6)
    opt = TabularOptimiser.from_triplets(world.random_triplets(200, rng), 25, 5, world.features,
                                         world.start, world.gamma, world.horizon)
    before = np.abs(opt.transitions - world.transitions).max(axis=2)
    table = opt.optimise(world.w_star[None])[0][0]
    for _ in range(20):
        opt.observe_transitions(world.run(table, rng).triplets)
    after = np.abs(opt.transitions - world.transitions).max(axis=2)
    visited = opt.counts.sum(axis=2) > 100
    assert visited.any() and after[visited].mean() < before[visited].mean()
    with pytest.raises(ValueError):
        opt.observe_transitions([[0, 9, 1]])


def test_pooled_slips_make_the_gridworld_model_from_1000_triplets_closer_to_the_truth():
    world = GridWorld()
    for seed in range(5):
        counts = count_transitions(world.random_triplets(1000, np.random.default_rng(seed)),
                                   25, 5)
        error = {}
        for name, c in (('ml', counts), ('pooled', pool_slips(counts))):
            error[name] = np.abs(transitions_from_counts(c) - world.transitions).sum(axis=2)
        assert error['pooled'].mean() < 0.6 * error['ml'].mean()
        np.testing.assert_allclose(pool_slips(counts).sum(axis=2), counts.sum(axis=2))


def test_a_move_seen_to_slip_by_chance_borrows_its_actions_rate_and_walls_stay_walls():
    counts = np.zeros((2, 21, 21))
    for s in range(20):  # action 0 moves s -> s + 1 half the time, from every state
        counts[0, s, s], counts[0, s, s + 1] = 4, 4
    counts[0, 0, 0], counts[0, 0, 1] = 9, 1  # but from 0 it was seen to move once in ten
    counts[0, 20, 20] = 8  # a wall: never moves
    counts[1] = np.eye(21) * 5  # a hold action: never moves
    model = transitions_from_counts(pool_slips(counts))
    assert transitions_from_counts(counts)[0, 0, 1] == pytest.approx(0.1)
    assert 0.4 < model[0, 0, 1] < 0.5 and model[0, 20, 20] == 1.0
    np.testing.assert_allclose(model[0, 5, 5:7], [0.5, 0.5], atol=0.03)
    np.testing.assert_allclose(model[1], np.eye(21), atol=1e-9)


def test_pairs_whose_slip_rates_truly_differ_keep_their_own():
    counts = np.zeros((1, 8, 8))
    for s in range(7):  # half the states slip 10% of the time, half 90%, well measured
        slip = 0.1 if s % 2 else 0.9
        counts[0, s, s], counts[0, s, s + 1] = 400 * slip, 400 * (1 - slip)
    model = transitions_from_counts(pool_slips(counts))
    own = transitions_from_counts(counts)
    assert np.abs(model - own).max() < 0.01


def test_the_loop_sets_how_a_tabular_model_estimates_its_moves():
    world = GridWorld()
    triplets = world.random_triplets(1000, np.random.default_rng(3))
    made = [TabularOptimiser.from_triplets(triplets, 25, 5, world.features, world.start,
                                           world.gamma, world.horizon) for _ in range(2)]
    ml = made[0].transitions.copy()
    assert not made[0].pool_slips  # the optimiser alone is maximum likelihood
    PFLoop(made[0], PFConfig(), np.random.default_rng(0))
    PFLoop(made[1], PAPER_CONFIG, np.random.default_rng(0))
    assert made[0].pool_slips and not np.allclose(made[0].transitions, ml)
    np.testing.assert_allclose(made[1].transitions, ml)
    np.testing.assert_allclose(made[0].transitions,
                               transitions_from_counts(pool_slips(made[0].counts)))
