"""Query selection: EUS, EUS_NL, the PF sequence (the paper's Proposition 2), IDS and KG*."""
import itertools

import numpy as np
import pytest

from pf_ros.noise import answer_likelihood
from pf_ros.posterior import Posterior
from pf_ros.query import DRAW_MIN_WIN, drawn_candidates, eus, eus_nl, information_ratio
from pf_ros.query import knowledge_gradient, query_sequences, resolve_selection, select_query
from pf_sim_bridge.experiment import tabular_optimiser
from pf_sim_bridge.gridworld import GridWorld


def _posterior_with_answers(seed, prior='sphere'):
    world = GridWorld()
    rng = np.random.default_rng(seed)
    opt = tabular_optimiser(world, rng)
    post = Posterior(world.n_states, rng, n_samples=1500, prior=prior)
    _, ybar = opt.optimise(post.draw(8))
    for i in range(6):
        d = ybar[i + 1] - ybar[i]
        post.observe(d if rng.random() < 0.5 else -d)
    return post, opt, ybar


def test_eus_and_eus_nl_by_hand():
    post = Posterior(2, np.random.default_rng(0), n_samples=500, competence=0.5)
    y, y_best = np.array([[0.8, 0.2]]), np.array([0.3, 0.7])
    u, ub = post.samples @ y[0], post.samples @ y_best
    w = post.weights
    assert eus(post, y, y_best)[0] == pytest.approx(w @ np.maximum(u, ub))
    p = answer_likelihood(u - ub, 0.5, post.lapse)
    assert eus_nl(post, y, y_best)[0] == pytest.approx(w @ (p * u + (1 - p) * ub))
    # noise can only lose utility against the noise-free selection
    assert eus_nl(post, y, y_best)[0] <= eus(post, y, y_best)[0] + 1e-12


@pytest.mark.parametrize('seed,prior', [(0, 'sphere'), (1, 'sphere'), (2, 'heavy_tailed'),
                                        (3, 'heavy_tailed')])
def test_proposition_2_eus_nl_does_not_decrease_along_the_sequence(seed, prior):
    post, opt, ybar = _posterior_with_answers(seed, prior)
    _, _, _, traces = query_sequences(post, ybar[0], opt, post.draw(10), max_steps=8,
                                      stop_without_gain=False)
    steps = 0
    for trace in traces:
        assert len(trace) == 9
        assert np.all(np.diff(trace) >= -1e-9), trace
        steps += np.sum(np.diff(trace) > 1e-9)
    assert steps > 0  # the sequences do move


def test_select_query_keeps_the_best_restart_and_skips_the_best_so_far():
    post, opt, ybar = _posterior_with_answers(4)
    choice = select_query(post, ybar[0], opt, restarts=6)
    assert choice.value == pytest.approx(max(max(t) for t in choice.traces))
    np.testing.assert_allclose(opt.expected_features(choice.policy), choice.ybar)
    again = select_query(post, ybar[0], opt, restarts=6, exclude=[choice.ybar])
    assert not np.allclose(again.ybar, choice.ybar)


def _entropy(p):
    return -(p * np.log(p) + (1 - p) * np.log(1 - p))


def test_information_ratio_by_hand():
    post = Posterior(2, np.random.default_rng(1), n_samples=500, competence=0.5)
    y, y_best = np.array([[0.8, 0.2], [0.1, 0.9], [0.5, 0.5]]), np.array([0.3, 0.7])
    u, ub = post.samples @ y.T, post.samples @ y_best
    w = post.weights
    p = answer_likelihood(u - ub[:, None], 0.5, post.lapse)
    shortfall = w @ np.maximum(u.max(axis=1), ub) - eus_nl(post, y, y_best)
    information = _entropy(w @ p) - w @ _entropy(p)
    np.testing.assert_allclose(information_ratio(post, y, y_best, power=2.0),
                               shortfall ** 2 / information)
    assert np.all(shortfall >= 0) and np.all(information > 0)


def test_information_ratio_passes_over_a_pair_only_the_noise_decides():
    """A near copy of the best so far wins on EUS_NL but tells nothing; IDS asks elsewhere."""
    post = Posterior(2, np.random.default_rng(2), n_samples=2000, competence=0.25)
    y_best = np.array([0.6, 0.4])
    post.observe(y_best - np.array([0.2, 0.8]))  # "y_best beats a run that stayed at 1"
    copy, other = y_best + 1e-6, np.array([0.35, 0.65])
    y = np.vstack([copy, other])
    assert np.argmax(eus_nl(post, y, y_best)) == 0
    assert np.argmin(information_ratio(post, y, y_best)) == 1


def test_information_ratio_with_m_a_learned_counts_what_the_answer_says_of_w_only():
    """Every sample's w is the same: the answer can only tell how noisy the user is."""
    post = Posterior(2, np.random.default_rng(3), n_samples=1000, competence=None)
    post.samples[:] = [0.8, 0.6]
    post.observe(np.array([0.3, -0.3]))  # the M_A samples now carry their own weights
    y, y_best = np.array([[0.6, 0.4], [0.2, 0.8]]), np.array([0.4, 0.6])
    u, ub = post.samples @ y.T, post.samples @ y_best
    w = post.weights
    p = answer_likelihood(u - ub[:, None], post.competences[:, None], post.lapse)
    joint = _entropy(w @ p) - w @ _entropy(p)
    assert np.all(joint > 1e-3)  # about (w, M_A), the answer would say something
    ratio = information_ratio(post, y, y_best, power=1.0)
    shortfall = w @ np.maximum(u.max(axis=1), ub) - eus_nl(post, y, y_best)
    # about w nothing: the ratio's information is at its floor
    np.testing.assert_allclose(ratio, np.maximum(shortfall, 1e-12) / 1e-12, rtol=1e-6)


def test_information_ratio_with_m_a_learned_by_hand():
    rng = np.random.default_rng(4)
    post = Posterior(2, rng, n_samples=800, competence=None)
    for d in ([0.4, -0.4], [0.1, -0.1], [-0.2, 0.2]):
        post.observe(np.array(d))
    y, y_best = np.array([[0.8, 0.2], [0.1, 0.9]]), np.array([0.3, 0.7])
    grid = post.competence_grid
    z = post.samples @ post.diffs.T  # (N, answers)
    like = np.stack([np.prod(answer_likelihood(z, m, post.lapse), axis=1) for m in grid], 1)
    given_w = like / like.sum(axis=1, keepdims=True)
    np.testing.assert_allclose(post.competence_given_w(), given_w)
    gap = post.samples @ y.T - (post.samples @ y_best)[:, None]
    p_w = np.einsum('nkm,nm->nk', answer_likelihood(gap[:, :, None], grid, post.lapse),
                    given_w)
    w = post.weights
    information = _entropy(w @ p_w) - w @ _entropy(p_w)
    u, ub = post.samples @ y.T, post.samples @ y_best
    shortfall = w @ np.maximum(u.max(axis=1), ub) - eus_nl(post, y, y_best)
    np.testing.assert_allclose(information_ratio(post, y, y_best, power=2.0),
                               shortfall ** 2 / information)


def test_select_query_ids_ranks_the_sequences_points_by_the_ratio():
    post, opt, ybar = _posterior_with_answers(5)
    rng_state = post.rng.bit_generator.state
    choice = select_query(post, ybar[0], opt, restarts=4, selection='ids')
    post.rng.bit_generator.state = rng_state  # the same sequences again
    _, points, _, _ = query_sequences(post, ybar[0], opt, post.draw(4), 10)
    ratio = information_ratio(post, points, ybar[0])
    far = ~np.all(np.isclose(points, ybar[0], rtol=0, atol=1e-9), axis=1)
    np.testing.assert_allclose(choice.ybar, points[far][np.argmin(ratio[far])])
    assert choice.value == pytest.approx(eus_nl(post, choice.ybar[None], ybar[0])[0])
    with pytest.raises(ValueError, match='selection'):
        select_query(post, ybar[0], opt, restarts=4, selection='greedy')


class _Finite:
    """The argmax over a fixed set of demonstrations (exact unless told otherwise)."""

    def __init__(self, points, exact=True):
        self.points = np.asarray(points, dtype=float)
        self.dim = self.points.shape[1]
        self.exact = exact

    def optimise(self, w):
        best = np.argmax(np.atleast_2d(w) @ self.points.T, axis=1)
        return list(best), self.points[best]


def test_auto_selection_is_ids_where_the_optimiser_is_exact_and_eus_nl_elsewhere():
    """The near-copy case of the test above, through select_query: `auto` follows `exact`."""
    post = Posterior(2, np.random.default_rng(0), n_samples=2000, competence=1.0)
    y_best = np.array([0.6, 0.4])
    post.observe(y_best - np.array([0.2, 0.8]))
    points = np.vstack([y_best + 1e-6, [0.35, 0.65]])
    chosen = {}
    for exact in (True, False):
        opt = _Finite(points, exact)
        assert resolve_selection('auto', opt) == ('ids' if exact else 'eus_nl')
        chosen[exact] = select_query(post, y_best, opt, restarts=32, selection='auto').policy
    assert chosen == {True: 1, False: 0}
    assert resolve_selection('eus_nl', _Finite(points)) == 'eus_nl'
    with pytest.raises(ValueError, match='selection'):
        resolve_selection('greedy', _Finite(points))


def test_knowledge_gradient_against_every_sequence_of_answers():
    """KG* by brute force: every sequence of m answers, not the count of "y" answers."""
    rng = np.random.default_rng(3)
    points = rng.dirichlet(np.ones(3), size=6)
    post = Posterior.over(rng.normal(size=(5, 3)), rng, competence=0.5)
    post.observe(points[1] - points[0])
    opt, y_best = _Finite(points), points[0]
    now = float(np.max(points @ post.mean()))
    expected = []
    for y in points[1:]:
        p = answer_likelihood(post.samples @ (y - y_best), 0.5, post.lapse)
        per_answer = []
        for m in (1, 2, 3):
            value = 0.0
            for answers in itertools.product((True, False), repeat=m):
                joint = post.weights * np.prod([p if a else 1 - p for a in answers], axis=0)
                mean = joint @ post.samples / joint.sum()
                value += joint.sum() * float(mean @ points[np.argmax(points @ mean)])
            per_answer.append((value - now) / m)
        expected.append(max(per_answer))
    np.testing.assert_allclose(knowledge_gradient(post, points[1:], y_best, opt, (1, 2, 3)),
                               expected, atol=1e-12)
    assert max(expected) > 1e-3  # some question can move this recommendation


def test_kg_asks_what_could_change_the_recommendation():
    """
    KG* asks about the run whose answer could change the recommendation.

    The belief leans to feature 0 and recommends the run that stays there (the best so far).
    A near copy of it can change nothing; a run to feature 1 can.
    """
    stay0, stay1 = np.array([1.0, 0.0]), np.array([0.0, 1.0])
    copy = stay0 + np.array([-1e-6, 1e-6])
    post = Posterior.over(np.vstack([stay0, stay1]), np.random.default_rng(0),
                          log_prior=np.log([0.6, 0.4]), competence=0.25)
    opt = _Finite(np.vstack([stay0, stay1, copy]))
    gain = knowledge_gradient(post, np.vstack([copy, stay1]), stay0, opt)
    assert gain[0] <= 1e-9 < gain[1]
    choice = select_query(post, stay0, opt, restarts=4, selection='kg', exclude=[stay0])
    np.testing.assert_allclose(choice.ybar, stay1)


def test_drawn_candidates_keep_the_draws_optima_that_may_beat_the_best_so_far():
    post = Posterior(3, np.random.default_rng(3), n_samples=3000, competence=0.25)
    post.observe(np.array([0.5, -0.5, 0.0]))  # "state 0 beats state 1"
    points = np.eye(3)
    opt = _Finite(points)
    y_best = points[0]
    win = post.weights @ (post.samples @ points.T > (post.samples @ y_best)[:, None])
    assert win[0] == 0 and win[1] < DRAW_MIN_WIN <= win[2]  # a sure loser, a rival
    state = post.rng.bit_generator.state
    policies, ybar = drawn_candidates(post, y_best, opt, 64)
    post.rng.bit_generator.state = state
    drawn = np.argmax(post.draw(64) @ points.T, axis=1)
    assert policies == [int(i) for i in drawn if i == 2]  # each kept draw's own optimum
    np.testing.assert_array_equal(ybar, points[policies])
    assert len(policies) > 0


def test_select_query_with_draws_ranks_them_with_the_sequences_points():
    post, opt, ybar = _posterior_with_answers(6)
    y_best = ybar[0]
    state = post.rng.bit_generator.state
    choice = select_query(post, y_best, opt, restarts=2, selection='ids', draws=48)
    post.rng.bit_generator.state = state
    _, points, _, _ = query_sequences(post, y_best, opt, post.draw(2), 10)
    _, more = drawn_candidates(post, y_best, opt, 48)
    points = np.vstack([points, more])
    ratio = information_ratio(post, points, y_best)
    far = ~np.all(np.isclose(points, y_best, rtol=0, atol=1e-9), axis=1)
    np.testing.assert_allclose(choice.ybar, points[far][np.argmin(ratio[far])])
    # EUS_NL keeps the paper's candidates: no draws are made
    post.rng.bit_generator.state = state
    plain = select_query(post, y_best, opt, restarts=2, selection='eus_nl')
    after_plain = post.rng.bit_generator.state
    post.rng.bit_generator.state = state
    drawn = select_query(post, y_best, opt, restarts=2, selection='eus_nl', draws=48)
    assert post.rng.bit_generator.state == after_plain
    np.testing.assert_array_equal(plain.ybar, drawn.ybar)
