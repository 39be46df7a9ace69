"""The optimiser protocol's checks: a plugin's mistake is said where it is made."""
import numpy as np
import pytest

from pf_ros.loop import InvalidFeatures, PFConfig, PFLoop
from pf_ros.mdp import TabularOptimiser
from pf_ros.optimiser import check_utilities, optimise, OptimiserError


class Toy:
    """A 3-feature optimiser whose outputs a test can spoil."""

    dim = 3

    def __init__(self, spoil=None):
        self.spoil = spoil

    def optimise(self, w):
        policies, ybar = [np.array(row) for row in w], np.tanh(np.asarray(w))
        if self.spoil == 'wide':
            ybar = np.hstack([ybar, ybar[:, :1]])
        elif self.spoil == 'flat':
            ybar = ybar[0]
        elif self.spoil == 'short':
            policies, ybar = policies[:1], ybar[:1]
        elif self.spoil == 'nan':
            ybar = ybar * np.nan
        return policies, ybar


@pytest.mark.parametrize('spoil, says', [
    ('wide', r'Toy.optimise returned ybar of shape \(2, 4\) for 2 utilities; expected \(2, 3\)'),
    ('flat', r'ybar of shape \(3,\)'),
    ('short', r'ybar of shape \(1, 3\) for 2 utilities'),
    ('nan', 'not finite'),
])
def test_what_an_optimiser_returns_is_checked(spoil, says):
    w = np.eye(3)[:2]
    policies, ybar = optimise(Toy(), w)
    assert len(policies) == 2 and ybar.shape == (2, 3)
    with pytest.raises(OptimiserError, match=says):
        optimise(Toy(spoil), w)


def test_a_loop_on_a_spoilt_optimiser_says_so_at_once():
    with pytest.raises(OptimiserError, match='Toy.optimise returned ybar'):
        PFLoop(Toy('wide'), PFConfig(n_samples=50, smoothness=()),
               np.random.default_rng(0)).propose()


@pytest.mark.parametrize('w, says', [
    (np.ones((2, 4)), r'shape \(K, 3\), got \(2, 4\)'),
    (np.ones((2, 3, 3)), r'got \(2, 3, 3\)'),
    (np.zeros((0, 3)), r'got \(0, 3\)'),
    (np.full((1, 3), np.nan), 'NaN or infinite'),
    ([['a', 'b', 'c']], 'not numbers'),
])
def test_every_optimiser_refuses_utilities_it_cannot_take(w, says):
    with pytest.raises(ValueError, match=says):
        check_utilities(w, 3)
    p = np.full((2, 3, 3), 1 / 3)
    with pytest.raises(ValueError, match=says):
        TabularOptimiser(p, np.eye(3), 0, 0.9, 5).optimise(w)


def test_complex_features_and_impossible_settings_are_refused():
    loop = PFLoop(Toy(), PFConfig(n_samples=50, smoothness=()), np.random.default_rng(0))
    pending = loop.propose()
    with pytest.raises(InvalidFeatures, match='complex'):
        loop.on_demonstration(pending.policy_id, np.ones(3) + 1j)
    assert loop.pending == pending and not loop.archive.demos
    for name in ('restarts', 'max_steps'):
        with pytest.raises(ValueError, match=f'{name} must be an integer >= 1, got 0'):
            PFConfig(**{name: 0})
