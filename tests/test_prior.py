"""Priors over w: the diffusion-kernel smoothness bases and the posterior that learns them."""
import numpy as np
import pytest

from pf_ros.loop import PAPER_CONFIG, PFConfig, PFLoop
from pf_ros.mdp import TabularOptimiser
from pf_ros.noise import answer_likelihood
from pf_ros.posterior import Posterior
from pf_ros.prior import (AUTO, diffusion_bases, direction, feature_graph, goal_utilities,
                          PRIORS, REACH_FLOOR, REACH_FULL, reach_weighted_bases,
                          resolve_prior)
from pf_sim_bridge.experiment import tabular_optimiser
from pf_sim_bridge.gridworld import GridWorld


def _path(n):
    a = np.zeros((n, n))
    i = np.arange(n - 1)
    a[i, i + 1] = a[i + 1, i] = 1.0
    return a


def test_scale_zero_is_the_identity_and_kernels_have_unit_diagonal():
    b = diffusion_bases(_path(6), [0.0, 1.0, 4.0])
    assert b.shape == (3, 6, 6)
    np.testing.assert_allclose(b[0], np.eye(6), atol=1e-9)
    for bk in b[1:]:
        k = bk @ bk.T
        np.testing.assert_allclose(bk, bk.T, atol=1e-9)
        np.testing.assert_allclose(np.diag(k), 1.0, atol=1e-9)
        # correlation falls with distance along the path, and grows with the scale
        assert np.all(np.diff(k[0]) < 0)
    k1, k4 = (bk @ bk.T for bk in b[1:])
    assert k4[0, 3] > k1[0, 3] > 0


@pytest.mark.parametrize('bad', [np.ones((3, 4)), -_path(3), np.full((3, 3), np.nan)])
def test_bad_graphs_and_scales_are_refused(bad):
    with pytest.raises(ValueError):
        diffusion_bases(bad, [1.0])
    with pytest.raises(ValueError):
        diffusion_bases(_path(3), [-1.0])


def test_feature_graph_links_states_one_move_apart():
    t = np.zeros((2, 3, 3))
    t[0] = [[0, 1, 0], [0, 0.7, 0.3], [0, 0, 1]]   # 0 -> 1, 1 -> 2 sometimes
    t[1] = np.eye(3)
    g = feature_graph(t, np.eye(3))
    np.testing.assert_allclose(g, [[0, 1, 0], [1, 0, 0.3], [0, 0.3, 0]])
    # features that pool states carry the links over
    f = np.array([[1.0, 0.0], [1.0, 0.0], [0.0, 1.0]])
    np.testing.assert_allclose(feature_graph(t, f), [[0, 0.3], [0.3, 0]])


def test_posterior_over_w_and_smoothness_matches_brute_force():
    """Check the mixture prior over (v, basis) against importance sampling.

    Mixture prior over (v, basis): the sample posterior agrees with importance sampling of a
    million prior draws, for the mean of w and the probability of each basis.
    """
    dim, rng = 3, np.random.default_rng(4)
    bases = diffusion_bases(_path(dim), [0.0, 3.0])
    w_true = direction(np.array([0.2, 0.5, 1.0]))
    diffs = []
    for _ in range(10):
        d = rng.uniform(-1, 1, dim) / dim
        diffs.append(d if rng.random() < answer_likelihood(w_true @ d, 0.25) else -d)
    diffs = np.array(diffs)
    post = Posterior(dim, np.random.default_rng(8), n_samples=4000, prior='sphere',
                     bases=bases)
    for d in diffs:
        post.observe(d)
    post.rejuvenate()
    n = 1_000_000
    v = PRIORS['sphere'][0](rng, (n, dim))
    k = rng.integers(2, size=n)
    w = direction(np.einsum('nij,nj->ni', bases[k], v))
    logp = np.log(answer_likelihood(w @ diffs.T, 0.25, post.lapse)).sum(axis=1)
    p = np.exp(logp - logp.max())
    p /= p.sum()
    np.testing.assert_allclose(post.mean(), p @ w, atol=0.04)
    np.testing.assert_allclose(post.smoothness_posterior(), np.bincount(k, p, 2), atol=0.05)


def _path_moves(n=4):
    """Return a model of n states on a path: action 0 moves on (holding at the end), 1 stays."""
    t = np.zeros((2, n, n))
    for s in range(n):
        t[0, s, min(s + 1, n - 1)] = 1.0
        t[1, s, s] = 1.0
    return t


def test_loop_builds_bases_from_the_optimisers_graph_only_when_asked():
    opt = TabularOptimiser(_path_moves(), np.eye(4), 0, 0.9, 5)
    loop = PFLoop(opt, PFConfig(smoothness=(0.0, 2.0), n_samples=50, reach_weighted=False),
                  np.random.default_rng(0))
    np.testing.assert_allclose(loop.posterior.bases, diffusion_bases(_path(4), [0.0, 2.0]))
    assert PFLoop(opt, PFConfig(smoothness=(), n_samples=50, reach_weighted=False)
                  ).posterior.bases is None


@pytest.mark.parametrize('scales', [(0.0, float('inf')), (1e300,), (-1.0,), (float('nan'),)])
def test_smoothness_scales_beyond_the_kernels_range_are_refused(scales):
    with pytest.raises(ValueError, match=r'smoothness scales must be numbers in \[0, 10000\]'):
        PFConfig(smoothness=scales)


def test_auto_prior_is_skewed_for_time_shares_and_heavy_tailed_elsewhere():
    """The default prior follows the world's features: shares of time, or anything else."""
    assert PFConfig().prior == AUTO
    assert resolve_prior(AUTO, True) == 'skewed' and resolve_prior(AUTO, False) == 'heavy_tailed'
    assert resolve_prior('sphere', True) == 'sphere'
    p = np.full((2, 3, 3), 1.0 / 3)
    shares = TabularOptimiser(p, np.eye(3), 0, 0.9, 5)
    assert shares.time_shares
    assert PFLoop(shares, PFConfig(n_samples=50)).posterior.prior == 'skewed'
    bumps = TabularOptimiser(p, np.eye(3) * 0.5, 0, 0.9, 5)   # features that are not shares
    assert not bumps.time_shares
    assert PFLoop(bumps, PFConfig(n_samples=50)).posterior.prior == 'heavy_tailed'
    assert PFLoop(shares, PFConfig(n_samples=50, prior='sphere')).posterior.prior == 'sphere'


def test_the_belief_is_centred_only_where_the_features_are_shares_of_time():
    """Adding a constant to w changes no answer only when the features sum to one."""
    p = np.full((2, 3, 3), 1.0 / 3)
    shares = TabularOptimiser(p, np.eye(3), 0, 0.9, 5)
    bumps = TabularOptimiser(p, np.eye(3) * 0.5, 0, 0.9, 5)
    centred = PFLoop(shares, PFConfig(n_samples=50)).posterior
    assert centred.centred
    np.testing.assert_allclose(centred.samples.sum(axis=1), 0.0, atol=1e-9)
    assert not PFLoop(bumps, PFConfig(n_samples=50)).posterior.centred
    assert not PFLoop(shares, PFConfig(n_samples=50, centred=False)).posterior.centred
    assert not PAPER_CONFIG.centred


def test_goals_are_every_connected_region_and_every_graded_goal_each_kind_alike():
    """On a path of 4 states: regions of 1-3 states (all 4 alike wants nothing), 2 decays."""
    atoms, log_prior = goal_utilities(_path(4))
    np.testing.assert_allclose(np.linalg.norm(atoms, axis=1), 1.0)
    assert np.exp(log_prior).sum() == pytest.approx(1.0)
    regions = [tuple(np.flatnonzero(a > 1e-12)) for a in atoms if np.ptp(a[a > 1e-12]) < 1e-12]
    assert sorted(regions) == sorted([(0,), (1,), (2,), (3,), (0, 1), (1, 2), (2, 3),
                                      (0, 1, 2), (1, 2, 3)])
    assert (0, 2) not in regions  # not connected
    graded = direction(np.array([1.0, 0.5, 0.25, 0.125]))
    assert np.any(np.all(np.isclose(atoms, graded), axis=1))
    # five kinds (region sizes 1, 2, 3 and the two decays), each a fifth of the prior
    pair = np.isclose(atoms, direction(np.array([1.0, 1.0, 0.0, 0.0]))).all(axis=1)
    assert np.exp(log_prior[pair]).item() == pytest.approx(1 / 5 / 3)
    single = np.isclose(atoms, np.eye(4)[0]).all(axis=1)
    assert np.exp(log_prior[single]).item() == pytest.approx(1 / 5 / 4)
    with pytest.raises(ValueError):
        goal_utilities(-_path(3))


def test_loop_puts_goals_in_the_prior_only_with_a_graph_and_shares_of_time():
    t = _path_moves()
    shares = TabularOptimiser(t, np.eye(4), 0, 0.9, 5)
    post = PFLoop(shares, PFConfig(n_samples=50, goals=0.3)).posterior
    atoms, _ = goal_utilities(shares.feature_graph())
    assert post.fixed.sum() == len(atoms) and post.n_samples == 50 + len(atoms)
    assert post.component_posterior()[-1] == pytest.approx(0.3)
    assert post.component_names[-1] == 'atoms'
    np.testing.assert_allclose(post.samples[post.fixed].sum(axis=1), 0.0, atol=1e-9)  # centred
    learned = PFLoop(shares, PFConfig(n_samples=50, competence=None, goals=0.3)).posterior
    assert learned.fixed.sum() == len(atoms) * len(learned.competence_grid)
    assert not PFLoop(shares, PFConfig(n_samples=50)).posterior.fixed.any()  # off by default
    bumps = TabularOptimiser(t, np.eye(4) * 0.5, 0, 0.9, 5)   # features that are not shares
    assert not PFLoop(bumps, PFConfig(n_samples=50, goals=0.3)).posterior.fixed.any()
    assert PAPER_CONFIG.goals == 0.0
    for bad in (1.0, -0.1, True):
        with pytest.raises(ValueError):
            PFConfig(goals=bad)


def test_reach_weighting_scales_the_latent_of_states_held_less_than_half_the_run():
    reach = np.array([0.9, 0.5, 0.25, 0.01, 0.0])
    c = np.array([1.0, 1.0, REACH_FULL / 0.25, REACH_FULL / REACH_FLOOR, 1.0])
    assert np.allclose(reach_weighted_bases(reach), np.diag(c)[None])
    b = diffusion_bases(_path(5), [0.0, 2.0])
    scaled = reach_weighted_bases(reach, b)
    assert scaled.shape == (2, 5, 5)
    assert np.allclose(scaled, b @ np.diag(c))  # the latent is scaled, then spread
    assert reach_weighted_bases(np.array([1.0, 0.6, 0.5]), b) is b  # nothing to make up for
    assert reach_weighted_bases(np.array([1.0, 0.6, 0.5])) is None
    with pytest.raises(ValueError, match='reach'):
        reach_weighted_bases(np.array([0.5, np.nan]))


def test_reach_weighting_sends_the_prior_draws_optima_farther_where_the_horizon_is_short():
    """
    Prior draws' optima go farther along a short path, and the gridworld is barely scaled.

    The path's far end is reached only at the last step: unscaled, most prior draws' optima
    stop near the start; scaled by the horizon shares, farther on average. On the gridworld
    (a horizon of 300 steps, far longer than any route) every state can be held for most of the
    run, so nothing is scaled: the discount, the user's own preference for sooner, is not made
    up for.
    """
    n = 12
    path = TabularOptimiser(_path_moves(n), np.eye(n), 0, 0.95, n)
    far = {}
    for on in (False, True):
        loop = PFLoop(path, PFConfig(reach_weighted=on, n_samples=1000),
                      np.random.default_rng(1))
        _, ybar = path.optimise(loop.posterior.samples)
        far[on] = np.mean([np.flatnonzero(y > 1e-9).max() for y in ybar])  # where runs stop
    assert far[True] > far[False] + 0.5, far
    grid = tabular_optimiser(GridWorld(), np.random.default_rng(0))
    assert np.all(grid.horizon_shares() > 0.9)
    loop = PFLoop(grid, PFConfig(reach_weighted=True, n_samples=50), np.random.default_rng(1))
    plain = PFLoop(grid, PFConfig(reach_weighted=False, n_samples=50), np.random.default_rng(1))
    np.testing.assert_array_equal(loop.posterior.samples, plain.posterior.samples)
