"""The paper's gridworld: 25 states, 5 actions, a slippery floor and a hidden target region.

This is the reference implementation of the discrete-world protocol the executor runs and the
benchmarks score: n_states, n_actions, start, gamma, horizon, features, w_star, step,
random_triplets, demonstrate, true_utility, policy_value, random_policy_value, optimal_value.
"""
from typing import Iterable, Optional, Tuple

import numpy as np

from pf_ros.mdp import discounted_features, expected_features, occupancy, policy_iteration

#: Action names in index order.
ACTIONS = ('up', 'down', 'left', 'right', 'stay')
_MOVES = ((-1, 0), (1, 0), (0, -1), (0, 1), (0, 0))


def check_policy(policy: np.ndarray, n_states: int, n_actions: int) -> np.ndarray:
    """A tabular policy as an int array (S,), or ValueError naming what is wrong."""
    arr = np.asarray(policy)
    if arr.shape != (n_states,):
        raise ValueError(f'policy must have shape ({n_states},), got {arr.shape}')
    if not np.issubdtype(arr.dtype, np.integer):
        if not np.all(np.isfinite(arr)) or np.any(arr != np.round(arr)):
            raise ValueError('policy must hold integer action indices')
    arr = arr.astype(int)
    if np.any((arr < 0) | (arr >= n_actions)):
        raise ValueError(f'policy actions must lie in [0, {n_actions})')
    return arr


class GridWorld:
    """A size x size grid; moves succeed with probability 1 - slip, a move into a wall fails."""

    n_actions = len(ACTIONS)

    def __init__(self, size: int = 5, slip: float = 0.5, gamma: float = 0.95,
                 horizon: int = 300, start: Tuple[int, int] = (0, 0),
                 target: Optional[Iterable[Tuple[int, int]]] = None,
                 off_target: float = -0.1):
        self.size = size
        self.n_states = size * size
        self.slip = slip
        self.gamma = gamma
        self.horizon = horizon
        self.start = self.index(*start)
        if target is None:  # the 2 x 2 block in the far corner
            target = [(r, c) for r in (size - 2, size - 1) for c in (size - 2, size - 1)]
        self.target = sorted(self.index(r, c) for r, c in target)
        self.features = np.eye(self.n_states)
        w = np.full(self.n_states, off_target)
        w[self.target] = 1.0
        self.w_star = w / np.linalg.norm(w)
        self.transitions = self._true_transitions()
        self._optimal_value: Optional[float] = None

    def index(self, row: int, col: int) -> int:
        """State index of a grid cell."""
        return row * self.size + col

    def _true_transitions(self) -> np.ndarray:
        p = np.zeros((self.n_actions, self.n_states, self.n_states))
        for s in range(self.n_states):
            r, c = divmod(s, self.size)
            for a, (dr, dc) in enumerate(_MOVES):
                r2, c2 = r + dr, c + dc
                if (dr, dc) == (0, 0) or not (0 <= r2 < self.size and 0 <= c2 < self.size):
                    p[a, s, s] = 1.0
                else:
                    p[a, s, self.index(r2, c2)] = 1.0 - self.slip
                    p[a, s, s] += self.slip
        return p

    def step(self, state: int, action: int, rng: np.random.Generator) -> int:
        """One stochastic transition of the true world."""
        return int(rng.choice(self.n_states, p=self.transitions[action, state]))

    def random_triplets(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """n (s, a, s') triplets from uniformly random states and actions."""
        s = rng.integers(self.n_states, size=n)
        a = rng.integers(self.n_actions, size=n)
        cum = np.cumsum(self.transitions[a, s], axis=1)
        s2 = (rng.random((n, 1)) < cum).argmax(axis=1)
        return np.stack([s, a, s2], axis=1)

    def rollout(self, policy: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """The states visited over the horizon by a tabular policy from the start."""
        policy = check_policy(policy, self.n_states, self.n_actions)
        cum = np.cumsum(self.transitions[policy, np.arange(self.n_states)], axis=1)
        draws = rng.random(self.horizon)
        states = np.empty(self.horizon, dtype=int)
        s = self.start
        for t in range(self.horizon):
            states[t] = s
            s = int(np.searchsorted(cum[s], draws[t], side='right'))
        return states

    def demonstrate(self, policy: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Features of one executed run: discounted time in each state, summing to 1."""
        return discounted_features(self.rollout(policy, rng), self.features, self.gamma)

    def true_utility(self, y: np.ndarray) -> float:
        """The hidden utility <w*, y> a scripted user judges by."""
        return float(self.w_star @ y)

    def policy_value(self, policy: np.ndarray) -> float:
        """Exact expected true utility of a tabular policy in the true world."""
        policy = check_policy(policy, self.n_states, self.n_actions)
        return self.true_utility(expected_features(
            self.transitions, policy, self.start, self.features, self.gamma, self.horizon))

    def random_policy_value(self) -> float:
        """Expected true utility of the uniformly random policy (0 on the normalised scale)."""
        mu = occupancy(self.transitions.mean(axis=0), self.start, self.gamma, self.horizon)
        return self.true_utility(mu @ self.features)

    def optimal_value(self) -> float:
        """Expected true utility of the optimal policy (1 on the normalised scale)."""
        if self._optimal_value is None:
            best = policy_iteration(self.transitions, self.features @ self.w_star, self.gamma)
            self._optimal_value = self.policy_value(best)
        return self._optimal_value
