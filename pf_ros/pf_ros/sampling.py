"""Random draws shared by the learner and the worlds: categorical rows and resampling."""
from typing import Optional

import numpy as np
from scipy.special import softmax


def draw_rows(rng: Optional[np.random.Generator], probs: np.ndarray,
              uniform: Optional[np.ndarray] = None) -> np.ndarray:
    """One index per row of probabilities (N, K), by inverse CDF (uniform (N,) if given)."""
    probs = np.atleast_2d(probs)
    u = rng.random(len(probs)) if uniform is None else np.asarray(uniform, dtype=float)
    cum = np.cumsum(probs, axis=1)
    idx = (u[:, None] * cum[:, -1:] >= cum).sum(axis=1)
    return np.minimum(idx, probs.shape[1] - 1)


def draw_log(rng: np.random.Generator, log_p: np.ndarray) -> np.ndarray:
    """One index per row of unnormalised log-probabilities (N, K)."""
    return draw_rows(rng, softmax(log_p, axis=1))


def systematic_resample(rng: np.random.Generator, weights: np.ndarray) -> np.ndarray:
    """Return indices of a systematic resample of normalised weights (low variance)."""
    n = len(weights)
    positions = (rng.random() + np.arange(n)) / n
    idx = np.searchsorted(np.cumsum(weights), positions)
    return np.minimum(idx, n - 1)
