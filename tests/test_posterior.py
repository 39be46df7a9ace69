"""The posterior over w: agreement with brute-force grid posteriors on D = 2 and D = 3."""
import numpy as np
import pytest

from pf_ros.noise import answer_likelihood
from pf_ros.posterior import Posterior, PRIORS
from pf_ros.prior import diffusion_bases


def _grid(dim):
    if dim == 2:
        theta = np.linspace(0, 2 * np.pi, 20_000, endpoint=False)
        return np.stack([np.cos(theta), np.sin(theta)], axis=1)
    n = 200_000  # Fibonacci sphere: near-uniform points on S^2
    i = np.arange(n) + 0.5
    z = 1 - 2 * i / n
    phi = np.pi * (1 + 5 ** 0.5) * i
    r = np.sqrt(1 - z * z)
    return np.stack([r * np.cos(phi), r * np.sin(phi), z], axis=1)


def _answers(dim, rng, w_true, n, competence, scale=1.0):
    diffs = []
    for _ in range(n):
        d = rng.uniform(-1, 1, dim) * scale / dim
        z = w_true @ d
        p = answer_likelihood(z, competence)
        diffs.append(d if rng.random() < p else -d)
    return np.array(diffs)


@pytest.mark.parametrize('dim,n_answers,competence', [(2, 8, 0.25), (3, 12, 0.25),
                                                      (3, 25, 0.5)])
def test_mean_and_credible_mass_match_grid(dim, n_answers, competence):
    rng = np.random.default_rng(dim * 100 + n_answers)
    w_true = rng.standard_normal(dim)
    w_true /= np.linalg.norm(w_true)
    diffs = _answers(dim, rng, w_true, n_answers, competence)
    post = Posterior(dim, np.random.default_rng(7), n_samples=4000, competence=competence,
                     prior='sphere')
    for d in diffs:
        post.observe(d)
    grid = _grid(dim)
    logp = np.log(answer_likelihood(grid @ diffs.T, competence, post.lapse)).sum(axis=1)
    p = np.exp(logp - logp.max())
    p /= p.sum()
    grid_mean = p @ grid
    np.testing.assert_allclose(post.mean(), grid_mean, atol=0.04)
    # credible mass of the half-space around the grid's mean direction, and of a cap
    direction = grid_mean / np.linalg.norm(grid_mean)
    for cos in (0.0, 0.9):
        grid_mass = p[grid @ direction > cos].sum()
        sample_mass = post.weights[post.samples @ direction > cos].sum()
        assert sample_mass == pytest.approx(grid_mass, abs=0.04)


def _direction_mass(grid, prior='heavy_tailed', step=20):
    """Prior mass of each grid direction under a latent law (integrated along rays)."""
    radii = np.linspace(1e-3, 60, 6000)
    log_prior = PRIORS[prior][1]
    dens = np.array([np.trapezoid(np.exp(log_prior(radii[:, None] * g)) * radii ** (len(g) - 1),
                                  radii) for g in grid[::step]])
    mass = np.repeat(dens, step)
    return mass / mass.sum()


@pytest.mark.parametrize('prior,w_true', [('heavy_tailed', (0.6, 0.8)),
                                          ('skewed', (0.6, 0.8)), ('skewed', (-0.8, 0.6))])
def test_latent_prior_matches_its_grid_posterior(prior, w_true):
    dim, rng = 2, np.random.default_rng(11)
    diffs = _answers(dim, rng, np.array(w_true), 6, 0.25)
    post = Posterior(dim, np.random.default_rng(3), n_samples=4000, prior=prior)
    for d in diffs:
        post.observe(d)
    grid = _grid(dim)
    logp = np.log(answer_likelihood(grid @ diffs.T, 0.25, post.lapse)).sum(axis=1)
    p = _direction_mass(grid, prior) * np.exp(logp - logp.max())
    p /= p.sum()
    np.testing.assert_allclose(post.mean(), p @ grid, atol=0.05)


@pytest.mark.parametrize('name', sorted(PRIORS))
def test_each_latent_sampler_draws_its_density(name):
    """A latent law's sampler and its log density are one law (the MCMC needs both)."""
    sampler, log_density = PRIORS[name]
    v = sampler(np.random.default_rng(5), (200_000, 1))[:, 0]
    edges = np.linspace(-4, 4, 17)
    x = np.linspace(-4, 4, 8001)
    dens = np.exp(log_density(x[:, None]))
    cdf = np.concatenate([[0.0], np.cumsum((dens[1:] + dens[:-1]) / 2 * np.diff(x))])
    ratio = np.interp(edges, x, cdf)
    ratio = np.diff(ratio) / np.diff(ratio).sum()   # shapes compared inside [-4, 4]
    hist = np.histogram(v, edges)[0]
    np.testing.assert_allclose(hist / hist.sum(), ratio, atol=0.004)


def test_skewed_prior_wants_things_more_than_it_avoids_them():
    """Under 'skewed' a large positive weight is common, a large negative one rare."""
    v = PRIORS['skewed'][0](np.random.default_rng(6), (100_000,))
    assert np.mean(v > 3) > 0.08 and np.mean(v < -3) < 0.002


@pytest.mark.parametrize('w_true', [(0.6, 0.8), (1.0, 0.02)])
def test_mixture_prior_matches_its_grid_posterior(w_true):
    """The mixture's mean and the weight of each component are those of the exact posterior."""
    dim, rng = 2, np.random.default_rng(12)
    diffs = _answers(dim, rng, np.array(w_true) / np.linalg.norm(w_true), 10, 0.25)
    post = Posterior(dim, np.random.default_rng(4), n_samples=6000, prior='mixture')
    assert post.components == ('sphere', 'heavy_tailed')
    for d in diffs:
        post.observe(d)
    grid = _grid(dim)
    like = np.exp(np.log(answer_likelihood(grid @ diffs.T, 0.25, post.lapse)).sum(axis=1))
    joint = np.stack([np.full(len(grid), 1.0 / len(grid)), _direction_mass(grid)])
    joint = 0.5 * joint * like
    np.testing.assert_allclose(post.component_posterior(), joint.sum(axis=1) / joint.sum(),
                               atol=0.05)
    np.testing.assert_allclose(post.mean(), joint.sum(axis=0) @ grid / joint.sum(), atol=0.05)


def test_resampling_keeps_each_components_mass():
    """Rejuvenation resamples within each prior component, so the model evidence survives it."""
    post = Posterior(4, np.random.default_rng(2), n_samples=1000, prior='mixture')
    rng = np.random.default_rng(0)
    for _ in range(15):
        post.observe(rng.uniform(-1, 1, 4) * np.array([1.0, 0.1, 0.1, 0.1]))
    mass = post.component_posterior()
    assert 0.01 < mass[0] < 0.99
    post.rejuvenate(steps=0)
    np.testing.assert_allclose(post.component_posterior(), mass, atol=1e-9)
    for k in range(2):  # equal weights within a component after resampling
        assert np.ptp(post.log_weights[post.component == k]) < 1e-9
    assert post.step_size.shape == (2,)


def test_learned_competence_tracks_the_user():
    dim = 5
    estimates = []
    for competence in (0.1, 1.0):
        rng = np.random.default_rng(5)
        w_true = rng.standard_normal(dim)
        w_true /= np.linalg.norm(w_true)
        post = Posterior(dim, np.random.default_rng(9), n_samples=2000, competence=None)
        for d in _answers(dim, rng, w_true, 80, competence, scale=3.0):
            post.observe(d)
        grid, probs = post.competence_posterior()
        assert probs.sum() == pytest.approx(1.0)
        estimates.append(post.competence_mean())
    assert estimates[0] < 0.35 < estimates[1]


def test_memory_is_bounded_and_bad_gaps_change_nothing():
    post = Posterior(4, np.random.default_rng(0), n_samples=500)
    rng = np.random.default_rng(1)
    for _ in range(300):
        post.observe(rng.uniform(-0.3, 0.3, 4))
    assert post.samples.shape == (500, 4) and post.diffs.shape == (300, 4)
    np.testing.assert_allclose(np.linalg.norm(post.samples, axis=1), 1.0)
    before = post.samples.copy(), post.diffs.copy()
    for bad in (np.array([np.nan, 0, 0, 0]), np.zeros(3)):
        with pytest.raises(ValueError):
            post.observe(bad)
    np.testing.assert_array_equal(before[0], post.samples)
    np.testing.assert_array_equal(before[1], post.diffs)


def test_rejuvenation_work_is_bounded_as_the_archive_grows():
    post = Posterior(25, np.random.default_rng(0), n_samples=500, mcmc_budget=5e6)
    plans = []
    for n in (1, 50, 400, 4000, 40000):
        post.diffs = np.zeros((n, 25))
        plans.append(post.rejuvenation_plan())
    steps = [s for s, _ in plans]
    assert steps[0] == post.mcmc_steps and steps == sorted(steps, reverse=True)
    assert [m for _, m in plans[:4]] == [500] * 4  # every sample moves while one move fits
    for n, (s, movers) in zip((1, 50, 400, 4000, 40000), plans):
        assert s >= 1 and movers >= 1 and movers * n * s <= 5e6
    assert plans[3] == (2, 500) and plans[4] == (1, 125)  # past one move: 125 of 500 move
    assert post.rejuvenation_steps() == steps[-1]
    with pytest.raises(ValueError):
        Posterior(3, np.random.default_rng(0), mcmc_budget=0)


def test_a_long_archive_moves_a_subset_and_the_rest_keep_their_resampled_values():
    """Past one move's cost, a rejuvenation moves some samples only, within its budget."""
    rng = np.random.default_rng(3)
    post = Posterior(4, rng, n_samples=200, mcmc_budget=2e4)
    w = np.array([1.0, -0.5, 0.2, 0.0])
    for _ in range(400):
        y = rng.standard_normal((2, 4))
        post.diffs = np.vstack([post.diffs, (y[0] - y[1]) * np.sign(w @ (y[0] - y[1]))])
    steps, movers = post.rejuvenation_plan()
    assert steps == 1 and movers == 50
    calls = []
    real = post.log_likelihood
    post.log_likelihood = lambda s, m: calls.append(len(s)) or real(s, m)
    post.log_weights = rng.standard_normal(200)
    post.rejuvenate()
    assert calls == [movers, movers]  # the movers' current and proposed w, nothing more
    resampled = {tuple(np.round(row, 12)) for row in post.samples}
    assert len(resampled) > 1 and np.allclose(post.log_weights, 0.0)
    assert np.all(np.isfinite(post.log_likelihood(post.samples, post.competences)))


def test_mixture_smooths_only_its_heavy_tailed_component():
    """In a mixture the sphere samples stay on the identity basis; the others learn theirs."""
    dim = 6
    chain = np.diag(np.ones(dim - 1), 1)
    bases = diffusion_bases(chain + chain.T, (0.0, 4.0))
    post = Posterior(dim, np.random.default_rng(5), n_samples=1000, prior='mixture',
                     bases=bases)
    rng = np.random.default_rng(1)
    for _ in range(12):
        post.observe(rng.uniform(-1, 1, dim))
    post.rejuvenate()
    sphere = post.component == post.components.index('sphere')
    assert np.all(post.b_index[sphere] == 0)
    assert np.any(post.b_index[~sphere] == 1)


def test_a_fixed_support_is_the_exact_posterior_and_never_moves():
    rng = np.random.default_rng(3)
    hyps = rng.standard_normal((5, 4))
    log_prior = np.log([0.4, 0.3, 0.1, 0.1, 0.1])
    post = Posterior.over(hyps, np.random.default_rng(0), log_prior, competence=None,
                          competence_grid=(0.1, 0.5), lapse=0.02)
    unit = hyps / np.linalg.norm(hyps, axis=1, keepdims=True)
    gaps = 0.3 * rng.standard_normal((60, 4))  # enough to collapse the ESS many times over
    for gap in gaps:
        post.observe(gap)
    np.testing.assert_array_equal(post.samples, np.repeat(unit, 2, axis=0))
    joint = np.array([[np.exp(lp) * 0.5 * np.prod(answer_likelihood(gaps @ w, m, 0.02))
                       for m in (0.1, 0.5)] for w, lp in zip(unit, log_prior)])
    joint /= joint.sum()
    np.testing.assert_allclose(post.weights, joint.ravel(), rtol=1e-6, atol=1e-12)
    np.testing.assert_allclose(post.competence_posterior()[1], joint.sum(axis=0), rtol=1e-6)
    post.rebuild(np.zeros((0, 4)))  # back to the prior, not to uniform weights
    np.testing.assert_allclose(post.weights, np.repeat(np.exp(log_prior) / 2, 2))


def test_a_fixed_support_rejects_what_is_not_a_family():
    rng = np.random.default_rng(0)
    with pytest.raises(ValueError):
        Posterior.over(np.zeros((0, 3)), rng)
    with pytest.raises(ValueError):
        Posterior.over(np.array([[1.0, 0.0], [0.0, 0.0]]), rng)
    with pytest.raises(ValueError):
        Posterior.over(np.eye(2), rng, log_prior=np.array([0.0]))
    with pytest.raises(ValueError):
        Posterior.over(np.eye(2), rng, log_prior=np.full(2, -np.inf))
    one = Posterior.over(np.array([[0.0, 2.0]]), rng)  # one hypothesis is a point belief
    one.observe(np.array([0.3, -0.2]))
    np.testing.assert_allclose(one.mean(), [0.0, 1.0])


def test_a_family_with_a_sphere_share_weighs_both_parts_by_their_evidence():
    rng = np.random.default_rng(2)
    hyps = np.eye(3)
    post = Posterior.over(hyps, rng, np.log([0.5, 0.25, 0.25]), sphere_share=0.25,
                          n_samples=400)
    assert post.weights[post.fixed].sum() == pytest.approx(0.75)
    np.testing.assert_allclose(post.weights[post.fixed], [0.375, 0.1875, 0.1875])
    for _ in range(20):  # feature 0 keeps beating feature 1: the atom e_0 explains it best
        post.observe(np.array([1.0, -1.0, 0.0]))
    assert post.weights[post.fixed][0] > 0.75
    with pytest.raises(ValueError, match='sphere_share'):
        Posterior.over(hyps, rng, sphere_share=1.0)


def test_a_centred_posterior_lives_where_answers_see_and_matches_its_grid_posterior():
    """Time-share gaps sum to zero: the centred belief is the posterior on the plane's circle."""
    rng = np.random.default_rng(3)
    w_true = np.array([0.8, -0.2, -0.6])
    w_true /= np.linalg.norm(w_true)
    gaps = _answers(3, rng, w_true, 15, 0.25)
    gaps -= gaps.mean(axis=1, keepdims=True)  # shares of time: every gap sums to zero
    post = Posterior(3, np.random.default_rng(4), n_samples=4000, prior='sphere',
                     centred=True)
    for gap in gaps:
        post.observe(gap)
    post.rejuvenate()
    np.testing.assert_allclose(post.samples.sum(axis=1), 0.0, atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(post.samples, axis=1), 1.0)
    e1 = np.array([1.0, -1.0, 0.0]) / np.sqrt(2)
    e2 = np.array([1.0, 1.0, -2.0]) / np.sqrt(6)
    theta = np.linspace(0, 2 * np.pi, 20_000, endpoint=False)
    circle = np.outer(np.cos(theta), e1) + np.outer(np.sin(theta), e2)
    like = np.prod(answer_likelihood(circle @ gaps.T, 0.25, post.lapse), axis=1)
    np.testing.assert_allclose(post.mean(), like @ circle / like.sum(), atol=0.05)
    plain = Posterior(3, np.random.default_rng(4), n_samples=4000, prior='sphere')
    assert np.abs(plain.samples.sum(axis=1)).mean() > 0.3  # uncentred: the constant stays


def test_centring_holds_through_every_move_of_a_smooth_skewed_belief():
    dim = 6
    chain = np.diag(np.ones(dim - 1), 1)
    post = Posterior(dim, np.random.default_rng(2), n_samples=500, prior='skewed',
                     bases=diffusion_bases(chain + chain.T, (0.0, 4.0, 16.0)), centred=True)
    rng = np.random.default_rng(0)
    for _ in range(10):
        gap = rng.uniform(-1, 1, dim)
        post.observe(gap - gap.mean())
    post.rejuvenate()  # Metropolis moves of v and Gibbs draws of the basis
    assert np.any(post.b_index > 0)
    np.testing.assert_allclose(post.samples.sum(axis=1), 0.0, atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(post.samples, axis=1), 1.0)


def test_atoms_are_weighed_exactly_against_the_sampled_law_and_never_move():
    """Bayesian model averaging: the atoms' mass is their share of the evidence (a grid)."""
    rng = np.random.default_rng(11)
    atoms = np.array([[1.0, 0.2], [-0.3, 1.0], [0.5, -1.0]])
    atoms /= np.linalg.norm(atoms, axis=1, keepdims=True)
    log_prior = np.log([0.5, 0.3, 0.2])
    post = Posterior(2, np.random.default_rng(1), n_samples=4000, competence=0.25,
                     prior='sphere', atoms=(atoms, log_prior), atom_share=0.3)
    assert post.component_names == ('sphere', 'atoms')
    w_true = atoms[1]
    diffs = _answers(2, rng, w_true, 30, 0.25, scale=2.0)  # enough to rejuvenate many times
    for d in diffs:
        post.observe(d)
    np.testing.assert_allclose(post.samples[post.fixed], atoms)
    like = lambda w: np.prod(answer_likelihood(w @ diffs.T, 0.25, post.lapse), axis=-1)  # noqa
    grid = _grid(2)
    z_sampled, z_atoms = like(grid).mean(), like(atoms) @ np.exp(log_prior)
    atom_mass = 0.3 * z_atoms / (0.3 * z_atoms + 0.7 * z_sampled)
    assert post.component_posterior()[1] == pytest.approx(atom_mass, abs=0.03)
    within = post.weights[post.fixed] / post.weights[post.fixed].sum()
    exact = like(atoms) * np.exp(log_prior)
    np.testing.assert_allclose(within, exact / exact.sum(), rtol=1e-6)
    post.rebuild(np.zeros((0, 2)))  # back to the prior: the atoms' share and their weights
    np.testing.assert_allclose(post.weights[post.fixed], 0.3 * np.exp(log_prior))
    with pytest.raises(ValueError):
        Posterior(2, np.random.default_rng(0), atoms=(atoms, log_prior), atom_share=1.0)
    with pytest.raises(ValueError):
        Posterior(2, np.random.default_rng(0), atoms=(np.zeros((1, 2)), None))
