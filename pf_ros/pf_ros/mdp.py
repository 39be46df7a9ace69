"""Discrete worlds on the learner's side: an estimated transition model and its optimiser.

A tabular policy maps each state to an action. Its demonstration features are the discounted
time spent in each state, mapped through per-state features and scaled so the visitation
weights sum to 1; utilities linear in those features are rewards linear in the state features,
so policy iteration on the estimated model finds the policy optimal for any w.
"""
from typing import Optional, Tuple, Union

import numpy as np

from pf_ros.prior import feature_graph


def estimate_transitions(triplets: np.ndarray, n_states: int, n_actions: int,
                         prior_strength: float = 0.0) -> np.ndarray:
    """Transition model P[a, s, s'] from (s, a, s') triplets: maximum likelihood by default.

    A (state, action) pair never tried behaves like the state's other actions taken together
    (its successors pooled); a state never seen stays put. `prior_strength` > 0 adds that many
    pseudo-counts of the pooled successors to every pair (a Dirichlet prior, empirical Bayes),
    which steadies pairs seen only a few times but biases every move toward the others: on the
    gridworld with 1,000 triplets it costs more than it gains, hence the default of 0.
    """
    triplets = np.asarray(triplets)
    if triplets.ndim != 2 or triplets.shape[1] != 3:
        raise ValueError(f'triplets must have shape (n, 3), got {triplets.shape}')
    if not np.issubdtype(triplets.dtype, np.integer):
        if not np.all(np.isfinite(triplets)) or np.any(triplets != np.round(triplets)):
            raise ValueError('triplets must hold integer (s, a, s\') indices')
        triplets = triplets.astype(int)
    s, a, s2 = triplets.T
    if np.any((s < 0) | (s >= n_states) | (s2 < 0) | (s2 >= n_states)):
        raise ValueError(f'triplet state out of range [0, {n_states})')
    if np.any((a < 0) | (a >= n_actions)):
        raise ValueError(f'triplet action out of range [0, {n_actions})')
    counts = np.zeros((n_actions, n_states, n_states))
    np.add.at(counts, (a, s, s2), 1.0)
    pooled = counts.sum(axis=0)
    never = pooled.sum(axis=1) == 0
    pooled[never] = np.eye(n_states)[never]
    pooled /= pooled.sum(axis=1, keepdims=True)
    counts += max(float(prior_strength), 1e-12) * pooled[None]
    return counts / counts.sum(axis=2, keepdims=True)


def policy_matrix(transitions: np.ndarray, policy: np.ndarray) -> np.ndarray:
    """State-to-state matrices P_pi[s, s'] for one policy (S,) or a batch (K, S)."""
    policy = np.asarray(policy, dtype=int)
    states = np.arange(transitions.shape[1])
    return transitions[policy, states]


def _start_distribution(start: Union[int, np.ndarray], n_states: int) -> np.ndarray:
    if np.ndim(start) == 0:
        d0 = np.zeros(n_states)
        d0[int(start)] = 1.0
        return d0
    return np.asarray(start, dtype=float)


def occupancy(p_pi: np.ndarray, start: Union[int, np.ndarray], gamma: float,
              horizon: Optional[int] = None) -> np.ndarray:
    """Discounted state visitation over `horizon` steps (None: infinite), summing to 1.

    Solved exactly: sum_{t<H} gamma^t d_t = (I - gamma P^T)^-1 (I - (gamma P^T)^H) d_0.
    Works on one matrix (S, S) or a batch (K, S, S).
    """
    n = p_pi.shape[-1]
    d0 = _start_distribution(start, n)
    a = gamma * np.swapaxes(p_pi, -1, -2)
    rhs = np.broadcast_to(d0, p_pi.shape[:-1]).copy()
    scale = 1.0 - gamma
    if horizon is not None:
        rhs = rhs - np.einsum('...ij,...j->...i', np.linalg.matrix_power(a, int(horizon)), d0)
        scale /= 1.0 - gamma ** int(horizon)
    mu = np.linalg.solve(np.eye(n) - a, rhs[..., None])[..., 0]
    return scale * mu


def expected_features(transitions: np.ndarray, policy: np.ndarray,
                      start: Union[int, np.ndarray], features: np.ndarray, gamma: float,
                      horizon: Optional[int] = None) -> np.ndarray:
    """E[Phi(policy)] under a model: occupancy mapped through state features (S, D)."""
    return occupancy(policy_matrix(transitions, policy), start, gamma, horizon) @ features


def discounted_features(states: np.ndarray, features: np.ndarray, gamma: float) -> np.ndarray:
    """Features of one observed run: discounted visits of its states, weights summing to 1."""
    states = np.asarray(states, dtype=int)
    disc = gamma ** np.arange(len(states))
    return (disc / disc.sum()) @ features[states]


def policy_iteration(transitions: np.ndarray, reward: np.ndarray, gamma: float,
                     max_iter: int = 200) -> np.ndarray:
    """Optimal stationary policies for state rewards (S,) or a batch of rewards (K, S).

    Batched: all K problems iterate in lockstep with batched linear solves. Ties keep the
    current action, so the result is deterministic.
    """
    reward = np.asarray(reward, dtype=float)
    single = reward.ndim == 1
    r = np.atleast_2d(reward)
    k, n = r.shape
    policy = np.argmax(r[:, None, :] + gamma * np.einsum('asj,kj->kas', transitions, r), axis=1)
    eye = np.eye(n)
    for _ in range(max_iter):
        p_pi = policy_matrix(transitions, policy)
        v = np.linalg.solve(eye - gamma * p_pi, r[..., None])[..., 0]
        q = r[:, None, :] + gamma * np.einsum('asj,kj->kas', transitions, v)
        current = np.take_along_axis(q, policy[:, None, :], axis=1)[:, 0]
        best = np.argmax(q, axis=1)
        improve = np.take_along_axis(q, best[:, None, :], axis=1)[:, 0] > current + 1e-12
        if not improve.any():
            break
        policy = np.where(improve, best, policy)
    return policy[0] if single else policy


class TabularOptimiser:
    """The PF inner optimiser for a discrete world: argmax_x <w, E[Phi(x)]> on a model."""

    def __init__(self, transitions: np.ndarray, features: np.ndarray,
                 start: Union[int, np.ndarray], gamma: float, horizon: Optional[int] = None):
        self.transitions = np.asarray(transitions, dtype=float)
        self.features = np.asarray(features, dtype=float)
        self.start = start
        self.gamma = float(gamma)
        self.horizon = horizon
        self.dim = self.features.shape[1]

    def expected_features(self, policy: np.ndarray) -> np.ndarray:
        """E[Phi(x)] for one policy (S,) or a batch (K, S) under the model."""
        return expected_features(self.transitions, policy, self.start, self.features,
                                 self.gamma, self.horizon)

    def feature_graph(self) -> np.ndarray:
        """Adjacency between features from the model (for a prior smooth over the states)."""
        return feature_graph(self.transitions, self.features)

    def optimise(self, w: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """Policies optimal for utility weights w (D,) or (K, D), with their expected features."""
        policy = policy_iteration(self.transitions, np.asarray(w) @ self.features.T, self.gamma)
        return policy, self.expected_features(policy)
