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


#: Entries per block of answer_log_likelihood: a block's temporaries stay in the cache.
LOG_LIKELIHOOD_BLOCK = 1 << 15


def answer_log_likelihood(z: np.ndarray, competence: ArrayLike, lapse: float = 0.0) -> np.ndarray:
    """
    Sum over the last axis of log answer_likelihood(z, competence, lapse), for z (N, n) -> (N,).

    The same operations in the same order as answer_likelihood, so the same numbers to the bit,
    done in place over blocks of rows: a posterior's MCMC step evaluates millions of these,
    and that way they cost a third of the time.
    """
    z = np.asarray(z, dtype=float)
    m = np.broadcast_to(np.asarray(competence, dtype=float), z.shape)
    if np.any(m <= 0):
        raise ValueError('competence M must be positive')
    out = np.empty(z.shape[0])
    rows = max(1, LOG_LIKELIHOOD_BLOCK // max(z.shape[1], 1))
    for i in range(0, z.shape[0], rows):
        zb = z[i:i + rows]
        r = np.abs(zb)
        r /= m[i:i + rows]
        np.clip(r, 0.0, 1.0, out=r)
        ramp = np.zeros_like(r)
        np.log(r, out=ramp, where=r > 0)
        np.subtract(1.0, ramp, out=ramp)
        ramp *= r
        p = np.sign(zb)
        p *= 0.5
        p *= ramp
        p += 0.5
        p *= 1.0 - lapse
        p += lapse * 0.5
        np.log(p, out=p)
        out[i:i + rows] = p.sum(axis=1)
    return out


class ScriptedUser:
    """An emulated user of competence M_E who judges demonstrations by a hidden utility."""

    def __init__(self, competence: float, rng: np.random.Generator):
        if not competence > 0:
            raise ValueError(f'competence M_E must be positive, got {competence!r}')
        self.competence = float(competence)
        self.rng = rng
        self.answers = 0
        self.errors = 0

    def prefers_new(self, u_new: float, u_best: float) -> bool:
        """
        Answer "is the new demonstration better than the best so far?" from true utilities.

        An error is an answer for the one with strictly lower true utility; ties (gaps below
        TIE_TOLERANCE, i.e. equal up to rounding) are coin flips and never count as errors.
        """
        gap = float(u_new) - float(u_best)
        if abs(gap) < TIE_TOLERANCE:
            gap = 0.0
        answer = bool(self.rng.random() < preference_probability(gap, self.competence))
        self.answers += 1
        if gap != 0.0 and answer != (gap > 0):
            self.errors += 1
        return answer

    @property
    def error_rate(self) -> float:
        """Fraction of answers so far that picked the strictly worse demonstration."""
        return self.errors / self.answers if self.answers else 0.0
