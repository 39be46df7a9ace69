"""CMA-ES behind the LinearOptimiser protocol, on a toy linear-Gaussian model."""
import warnings

import numpy as np
import pytest

from pf_ros.cmaes import CMAESConfig, CMAESOptimiser, RolloutWarning
from pf_ros.loop import PFConfig, PFLoop


class LinearGaussian:
    """y = A x + noise on the box [-1, 1]^n: the optimum of <w, A x> is x = sign(A^T w)."""

    def __init__(self, n_params=4, dim=3, noise=0.01, seed=0, nan_where=None):
        self.n_params, self.dim, self.noise = n_params, dim, noise
        self.a = np.random.default_rng(seed).standard_normal((dim, n_params)) / n_params
        self.bounds = (-np.ones(n_params), np.ones(n_params))
        self.nan_where = nan_where
        self.calls = 0

    def rollout(self, x, rng):
        self.calls += 1
        y = x @ self.a.T + self.noise * rng.standard_normal((len(x), self.dim))
        if self.nan_where is not None:
            y[self.nan_where(x)] = np.nan
        return y


def optimum(model, w):
    return np.sign(model.a.T @ w)


def test_finds_the_known_optimum_of_each_utility():
    model = LinearGaussian()
    opt = CMAESOptimiser(model, np.random.default_rng(1), CMAESConfig(budget=1200))
    w = np.random.default_rng(2).standard_normal((3, model.dim))
    xs, ybar = opt.optimise(w)
    assert len(xs) == 3 and ybar.shape == (3, model.dim)
    for k in range(3):
        best = w[k] @ model.a @ optimum(model, w[k])
        assert w[k] @ model.a @ xs[k] >= 0.95 * best
        np.testing.assert_allclose(ybar[k], model.a @ xs[k], atol=0.05)


def test_budget_is_a_bound_and_the_archive_answers_a_repeated_utility():
    model = LinearGaussian()
    opt = CMAESOptimiser(model, np.random.default_rng(0), CMAESConfig(budget=200, repeats=2))
    w = np.array([[1.0, 0.0, 0.0]])
    opt.optimise(w)
    assert 0 < opt.rollouts_run <= 200
    run, saved = opt.rollouts_run, opt.rollouts_saved_by_archive
    xs, _ = opt.optimise(w)  # same utility: re-scored from the archive, no rollout
    assert opt.rollouts_run == run and opt.rollouts_saved_by_archive >= saved + 200 - 2
    assert len(opt.archive) > 10


def test_a_new_utility_warm_starts_from_the_best_archived_point():
    model = LinearGaussian(noise=0.0)
    opt = CMAESOptimiser(model, np.random.default_rng(0), CMAESConfig(budget=1000))
    w = np.array([0.3, -1.0, 0.5])
    opt.optimise(w[None])
    first = opt.rollouts_run
    # a utility close to the first: its best archived point is already near-optimal, so
    # the search stops early (patience) and the rest of the budget is counted as saved
    opt.optimise((w + 1e-3)[None])
    assert opt.rollouts_run - first < 1000
    assert opt.rollouts_saved_by_archive > 0


def test_nan_rollouts_are_dropped_counted_and_never_poison_the_search():
    model = LinearGaussian(noise=0.0, nan_where=lambda x: x[:, 0] > 0.5)
    opt = CMAESOptimiser(model, np.random.default_rng(0), CMAESConfig(budget=1200))
    w = np.array([[1.0, 1.0, 1.0]])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter('always')
        xs, ybar = opt.optimise(w)
    assert opt.rollouts_dropped > 0
    assert any(issubclass(c.category, RolloutWarning) for c in caught)
    assert np.all(np.isfinite(ybar)) and np.all(np.isfinite(opt.archive.y))
    assert xs[0][0] <= 0.5  # never a point whose rollout blew up
    target = optimum(model, w[0])
    target[0] = min(target[0], 0.5)  # the best valid point
    assert w[0] @ model.a @ xs[0] >= w[0] @ model.a @ target - 0.05


def test_exploding_features_count_as_dropped():
    model = LinearGaussian(noise=0.0)
    base = model.rollout

    def exploding(x, rng):
        y = base(x, rng)
        y[x[:, 1] > 0] *= 1e9
        return y
    model.rollout = exploding
    opt = CMAESOptimiser(model, np.random.default_rng(0), CMAESConfig(budget=200))
    with pytest.warns(RolloutWarning):
        opt.optimise(np.ones((1, 3)))
    assert opt.rollouts_dropped > 0 and np.all(np.abs(opt.archive.y) < 10)


def test_bad_utilities_and_bad_model_output_give_clear_errors():
    model = LinearGaussian()
    opt = CMAESOptimiser(model, np.random.default_rng(0), CMAESConfig(budget=50))
    with pytest.raises(ValueError, match='NaN'):
        opt.optimise(np.array([[np.nan, 0.0, 1.0]]))
    with pytest.raises(ValueError, match='shape'):
        opt.optimise(np.ones((2, 5)))
    model.rollout = lambda x, rng: np.zeros((len(x), 2))
    with pytest.raises(ValueError, match='returned shape'):
        CMAESOptimiser(model, np.random.default_rng(0)).optimise(np.ones((1, 3)))
    with pytest.raises(ValueError):
        CMAESConfig(budget=1)


def test_archive_memory_stays_bounded():
    model = LinearGaussian()
    opt = CMAESOptimiser(model, np.random.default_rng(0),
                         CMAESConfig(budget=300, archive_size=100))
    for k in range(6):
        opt.optimise(np.random.default_rng(k).standard_normal((2, 3)))
    assert len(opt.archive) <= 100


def test_pf_loop_runs_unchanged_on_the_cmaes_optimiser():
    model = LinearGaussian()
    opt = CMAESOptimiser(model, np.random.default_rng(0), CMAESConfig(budget=100))
    loop = PFLoop(opt, PFConfig(n_samples=200, restarts=2, max_steps=3),
                  np.random.default_rng(0))
    rng = np.random.default_rng(1)
    cand = loop.propose()
    loop.on_demonstration(cand.policy_id, model.rollout(cand.policy[None], rng)[0])
    cand = loop.propose()
    query = loop.on_demonstration(cand.policy_id, model.rollout(cand.policy[None], rng)[0])
    nxt = loop.on_answer(query.query_id, 'new')
    assert nxt.policy.shape == (model.n_params,) and np.all(np.abs(nxt.policy) <= 1.0)


def test_an_initial_design_spreads_the_first_archive_over_the_box():
    model = LinearGaussian(noise=0.0)
    w = np.array([[1.0, -0.5, 0.2]])
    plain = CMAESOptimiser(model, np.random.default_rng(0), CMAESConfig(budget=4, popsize=2))
    seeded = CMAESOptimiser(model, np.random.default_rng(0),
                            CMAESConfig(budget=4, popsize=2, initial_random=30))
    _, y_plain = plain.optimise(w)
    _, y_seeded = seeded.optimise(w)
    assert seeded.rollouts_run == plain.rollouts_run + 30  # the design is outside the budget
    assert len(seeded.archive) == len(plain.archive) + 30
    x = seeded.archive.x
    assert np.all(np.abs(x) <= 1.0) and np.ptp(x, axis=0).min() > 1.0  # spread over the box
    assert (y_seeded @ w[0])[0] > (y_plain @ w[0])[0]  # a tiny budget from x0 alone does worse
    seeded.optimise(w * np.array([1.0, 1.0, -1.0]))
    assert seeded.rollouts_run <= plain.rollouts_run + 30 + 4  # only once, on the first call
    with pytest.raises(ValueError):
        CMAESConfig(initial_random=-1)
