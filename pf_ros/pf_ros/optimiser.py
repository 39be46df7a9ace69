"""
The optimiser protocol: what the learner needs from a world's policy optimiser, and its checks.

pycma-like, the optimiser never owns an evaluation: ``optimise(W)`` takes utility weights
(K, D) and returns K policies, each optimal (or as good as it can find) for <w_k, y>, with
their expected features ybar (K, D). The learner calls it through :func:`optimise`, which
checks what comes back, so a plugin's mistake is said where it is made, not three calls later
as a bare numpy error. Optional, where an optimiser can offer them (PFLoop uses each when
present): ``feature_graph()`` -> (D, D) adjacency of the features (a prior smooth over it),
a settable ``pool_slips``, ``exact = True`` (each policy the optimum of its class on the model:
selection ``auto``), ``expected_features(policy)`` (the features of a demonstrated policy under
the model as it has learned since), ``check_transitions`` / ``observe_transitions`` (the
demonstrations' moves refine the model), ``time_shares`` / ``horizon_shares`` (features that
are shares of time; reach weighting).
"""
from typing import Any, Protocol, Tuple

import numpy as np


class LinearOptimiser(Protocol):
    """The protocol (see the module): dim, and optimise(W) -> (K policies, ybar (K, D))."""

    dim: int

    def optimise(self, w: np.ndarray) -> Tuple[Any, np.ndarray]:
        ...


class OptimiserError(RuntimeError):
    """An optimiser returned what the protocol does not allow (a plugin's bug)."""


def check_utilities(w: Any, dim: int) -> np.ndarray:
    """Return utility weights as a finite (K >= 1, dim) array, or ValueError saying why not."""
    try:
        w = np.asarray(w, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f'utilities are not numbers: {exc}') from None
    if w.ndim == 1:
        w = w[None, :]
    if w.ndim != 2 or w.shape[1] != dim or len(w) == 0:
        raise ValueError(f'utilities must have shape (K, {dim}), got {w.shape}')
    if not np.all(np.isfinite(w)):
        raise ValueError('utilities contain NaN or infinite values')
    return w


def optimise(optimiser: LinearOptimiser, w: np.ndarray) -> Tuple[Any, np.ndarray]:
    """
    Return what the optimiser gives for utilities w, checked: a policy, a finite ybar each.

    OptimiserError names the optimiser and what it returned otherwise.
    """
    w = np.atleast_2d(w)  # the optimiser checks what it takes (check_utilities)
    policies, ybar = optimiser.optimise(w)
    name = type(optimiser).__name__
    ybar = np.asarray(ybar, dtype=float)
    if ybar.shape != (len(w), optimiser.dim):
        raise OptimiserError(f'{name}.optimise returned ybar of shape {ybar.shape} for '
                             f'{len(w)} utilities; expected {(len(w), optimiser.dim)}')
    if len(policies) != len(w):
        raise OptimiserError(f'{name}.optimise returned {len(policies)} policies for '
                             f'{len(w)} utilities')
    if not np.all(np.isfinite(ybar)):
        raise OptimiserError(f'{name}.optimise returned expected features that are not '
                             'finite')
    return policies, ybar
