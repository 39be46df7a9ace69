"""
What a world gives the executor and the benchmarks: the result of one demonstration.

A world runs a policy and returns a :class:`Demo`: the features y the learner sees, the hidden
true utility a scripted user judges it by (on that user's [0, 1] or <w*, y> scale), and, for
discrete worlds, the (s, a, s') moves the run made, which refine the learner's model. Worlds
also score policies exactly for the benchmarks: ``policy_value``, ``random_policy_value`` and
``optimal_value`` (the optimum under the learner's policy class).
"""
from dataclasses import dataclass, field

import numpy as np


def no_triplets() -> np.ndarray:
    """Return an empty (0, 3) array of (s, a, s') moves."""
    return np.zeros((0, 3), dtype=int)


@dataclass
class Demo:
    """One executed demonstration."""

    y: np.ndarray
    utility: float
    triplets: np.ndarray = field(default_factory=no_triplets)
    error: str = ''


def run_triplets(states: np.ndarray, actions: np.ndarray) -> np.ndarray:
    """Return the moves (s_t, a_t, s_{t+1}) of a run that visited states and took actions."""
    states = np.asarray(states, dtype=int)
    actions = np.asarray(actions, dtype=int)[:len(states) - 1]
    return np.stack([states[:len(actions)], actions, states[1:len(actions) + 1]], axis=1)
