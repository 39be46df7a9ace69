"""Priors over w: the diffusion-kernel smoothness bases and the posterior that learns them."""
import numpy as np
import pytest

from pf_ros.loop import PAPER_CONFIG, PFConfig, PFLoop
from pf_ros.mdp import TabularOptimiser
from pf_ros.noise import answer_likelihood
from pf_ros.posterior import Posterior
from pf_ros.prior import (AUTO, diffusion_bases, direction, feature_graph, PRIORS,
                          resolve_prior)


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


def test_loop_builds_bases_from_the_optimisers_graph_only_when_asked():
    t = np.zeros((2, 4, 4))
    for s in range(4):
        t[0, s, min(s + 1, 3)] = 1.0
        t[1, s, s] = 1.0
    opt = TabularOptimiser(t, np.eye(4), 0, 0.9, 5)
    loop = PFLoop(opt, PFConfig(smoothness=(0.0, 2.0), n_samples=50), np.random.default_rng(0))
    np.testing.assert_allclose(loop.posterior.bases, diffusion_bases(_path(4), [0.0, 2.0]))
    assert PFLoop(opt, PFConfig(smoothness=(), n_samples=50)).posterior.bases is None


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
