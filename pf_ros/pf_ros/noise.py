"""
The user's noise model: competence M and the probability of preferring one demonstration.

The user prefers y to y' with a probability that ramps linearly in the utility gap
z = <w, y - y'> over an indifference width delta; with delta uniform on [0, M] this integrates
to the closed form of PF (Akrour et al. 2014). Smaller M means a more competent user.
"""
from typing import Union

import numpy as np

ArrayLike = Union[float, np.ndarray]

#: Utility gaps smaller than this are rounding noise between equally good demonstrations.
TIE_TOLERANCE = 1e-9


def preference_probability(z: ArrayLike, competence: ArrayLike) -> np.ndarray:
    """
    P(y > y' | w) for utility gaps z under competence M (broadcasts over both).

    1 for z >= M, 0 for z <= -M, else 1/2 + z/(2M) (1 + ln(M/|z|)), 1/2 at z = 0.
    """
    z = np.asarray(z, dtype=float)
    m = np.asarray(competence, dtype=float)
    if np.any(m <= 0):
        raise ValueError('competence M must be positive')
    r = np.clip(np.abs(z) / m, 0.0, 1.0)
    with np.errstate(divide='ignore', invalid='ignore'):
        ramp = np.where(r > 0, r * (1.0 - np.log(np.where(r > 0, r, 1.0))), 0.0)
    return 0.5 + 0.5 * np.sign(z) * ramp


def answer_likelihood(z: ArrayLike, competence: ArrayLike, lapse: float = 0.0) -> np.ndarray:
    """
    Likelihood of an observed answer "winner beats loser" with gap z = <w, winner - loser>.

    A lapse rate mixes in a uniformly random answer, so that one mistaken answer from a user
    noisier than assumed cannot make the posterior empty.
    """
    return lapse * 0.5 + (1.0 - lapse) * preference_probability(z, competence)


def answer_log_likelihood(z: np.ndarray, competence: ArrayLike, lapse: float = 0.0) -> np.ndarray:
    """Log-likelihood of a whole archive of answers per sample: z (N, n) summed to (N,)."""
    return np.log(answer_likelihood(z, competence, lapse)).sum(axis=-1)


def utility_gap(u_new: float, u_best: float) -> float:
    """Return u_new - u_best, 0 where the two are equal up to rounding (TIE_TOLERANCE)."""
    gap = float(u_new) - float(u_best)
    return 0.0 if abs(gap) < TIE_TOLERANCE else gap


class ScriptedUser:
    """An emulated user of competence M_E who judges demonstrations by a hidden utility."""

    def __init__(self, competence: float, rng: np.random.Generator, says_ties: bool = False):
        """says_ties: answer 'tie' between demonstrations of equal utility (see answer)."""
        if not competence > 0:
            raise ValueError(f'competence M_E must be positive, got {competence!r}')
        self.competence = float(competence)
        self.rng = rng
        self.says_ties = bool(says_ties)
        self.answers = 0
        self.errors = 0

    def prefers_new(self, u_new: float, u_best: float) -> bool:
        """
        Answer "is the new demonstration better than the best so far?" from true utilities.

        An error is an answer for the one with strictly lower true utility; ties (gaps below
        TIE_TOLERANCE, i.e. equal up to rounding) are coin flips and never count as errors.
        """
        gap = utility_gap(u_new, u_best)
        answer = bool(self.rng.random() < preference_probability(gap, self.competence))
        self.answers += 1
        if gap != 0.0 and answer != (gap > 0):
            self.errors += 1
        return answer

    def answer(self, u_new: float, u_best: float) -> str:
        """
        Answer a query as a word: 'new' or 'best' (prefers_new), or 'tie'.

        With says_ties, demonstrations equal in utility (a gap below TIE_TOLERANCE) are called
        a tie instead of a coin flip: a person who can say "the same" does.
        """
        if self.says_ties and utility_gap(u_new, u_best) == 0.0:
            self.answers += 1
            return 'tie'
        return 'new' if self.prefers_new(u_new, u_best) else 'best'

    @property
    def error_rate(self) -> float:
        """Fraction of answers so far that picked the strictly worse demonstration."""
        return self.errors / self.answers if self.answers else 0.0
