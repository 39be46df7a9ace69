"""The noise model: closed form against Monte Carlo over delta, and the scripted user."""
import numpy as np
import pytest

from pf_ros.noise import answer_likelihood, preference_probability, ScriptedUser


@pytest.mark.parametrize('competence', [0.25, 0.5, 1.0])
def test_closed_form_matches_monte_carlo_over_delta(competence):
    rng = np.random.default_rng(0)
    delta = rng.uniform(0.0, competence, size=400_000)
    for z in np.linspace(-1.2 * competence, 1.2 * competence, 13):
        mc = np.mean(np.clip(0.5 * (1.0 + z / delta), 0.0, 1.0))
        assert preference_probability(z, competence) == pytest.approx(mc, abs=3e-3)


def test_limits_symmetry_and_monotonicity():
    z = np.linspace(-2, 2, 401)
    p = preference_probability(z, 0.5)
    assert p[0] == 0.0 and p[-1] == 1.0
    assert preference_probability(0.0, 0.5) == 0.5
    np.testing.assert_allclose(p + p[::-1], 1.0, atol=1e-12)
    assert np.all(np.diff(p) >= 0)


def test_lapse_keeps_likelihood_positive_and_bad_competence_is_refused():
    assert answer_likelihood(-5.0, 0.25, lapse=0.02) == pytest.approx(0.01)
    with pytest.raises(ValueError):
        preference_probability(0.1, 0.0)
    with pytest.raises(ValueError):
        ScriptedUser(-1.0, np.random.default_rng())


def test_scripted_user_error_rate_follows_competence():
    rng = np.random.default_rng(1)
    gaps = rng.uniform(-1, 1, 20_000)
    rates = []
    for competence in (0.1, 1.0):
        user = ScriptedUser(competence, np.random.default_rng(2))
        for g in gaps:
            user.prefers_new(g, 0.0)
        expected = np.mean(np.where(gaps > 0, 1 - preference_probability(gaps, competence),
                                    preference_probability(gaps, competence)))
        assert user.error_rate == pytest.approx(expected, abs=0.01)
        rates.append(user.error_rate)
    assert rates[0] < rates[1]


def test_ties_are_coin_flips_and_never_errors():
    user = ScriptedUser(0.25, np.random.default_rng(3))
    answers = [user.prefers_new(0.3, 0.3 + 1e-13) for _ in range(2000)]
    assert user.errors == 0
    assert 0.45 < np.mean(answers) < 0.55


def test_a_user_who_says_ties_calls_equal_runs_a_tie_and_judges_the_rest():
    plain = ScriptedUser(0.25, np.random.default_rng(4))
    assert {plain.answer(0.3, 0.3) for _ in range(200)} == {'new', 'best'}  # coin flips
    user = ScriptedUser(0.25, np.random.default_rng(4), says_ties=True)
    assert [user.answer(0.3, 0.3 + 1e-13) for _ in range(50)] == ['tie'] * 50
    assert user.answer(0.9, 0.1) == 'new' and user.answer(0.1, 0.9) == 'best'  # gap >= M
    assert (user.answers, user.errors) == (52, 0)
