"""
LSPI with vector-valued LSTD: policies optimal for any linear utility from one batch of samples.

Lagoudakis & Parr (2003): Q(s, a) = psi(s, a) . q with psi(s, a) the state basis b(s) placed in
the block of action a. LSTD evaluates a policy pi from samples (s, a, s', terminal):

    A = sum psi(s, a) (psi(s, a) - gamma psi(s', pi(s')))^T,    Theta = A^-1 sum psi(s, a) phi(s)^T

Theta (n_basis x D) maps a utility w to the Q-weights of pi under reward <w, phi(s)>, so one
solve evaluates pi for every w, and psi(s0, pi(s0)) Theta is the policy's discounted feature
expectation from s0 (the "LSTD features" of the paper). LSPI alternates greedy improvement
and LSTD. A policy is its Q-weights q (n_actions * n_basis,): pi(s) = argmax_a b(s) . q_a.
"""
from collections import OrderedDict
from typing import List, Optional, Tuple

import numpy as np

from pf_ros.optimiser import check_utilities


def greedy_actions(q: np.ndarray, basis: np.ndarray, n_actions: int) -> np.ndarray:
    """argmax_a b(s) . q_a for Q-weights q (K, n_actions * n_b) and a basis (N, n_b) -> (K, N)."""
    q = np.atleast_2d(q)
    q = q.reshape(len(q), n_actions, -1)
    return np.stack([np.argmax(basis @ qk.T, axis=1) for qk in q])


class LSPIOptimiser:
    """
    A LinearOptimiser over Q-greedy policies, from samples of a world with state features.

    basis, next_basis: b(s), b(s') (N, n_b); actions (N,); features phi(s) (N, D), the
    per-step features whose discounted sum a demonstration reports (scaled as the world
    scales them); terminal (N,) marks s' where the demonstration ends (features 0 after);
    start_basis (M, n_b): b(s0) for start states, whose mean ybar is reported, times
    (1 - gamma) so that it matches the world's normalised discounted features.
    parameterisation names the policies (their Q-weights) in a Candidate.
    """

    def __init__(self, basis: np.ndarray, actions: np.ndarray, next_basis: np.ndarray,
                 terminal: np.ndarray, features: np.ndarray, start_basis: np.ndarray,
                 n_actions: int, gamma: float, max_iter: int = 20, ridge: float = 1e-6,
                 parameterisation: str = ''):
        basis, next_basis = np.asarray(basis, float), np.asarray(next_basis, float)
        actions = np.asarray(actions, dtype=int)
        n, n_b = basis.shape
        if next_basis.shape != (n, n_b) or actions.shape != (n,) or len(features) != n:
            raise ValueError('samples must share their length N and basis width')
        if np.any((actions < 0) | (actions >= n_actions)):
            raise ValueError(f'actions must lie in [0, {n_actions})')
        if not 0.0 < gamma < 1.0:
            raise ValueError(f'gamma must lie in (0, 1), got {gamma}')
        self.n_actions, self.n_basis, self.gamma = int(n_actions), n_b, float(gamma)
        self.max_iter, self.ridge = int(max_iter), float(ridge)
        self.parameterisation = str(parameterisation)
        self.dim = int(np.shape(features)[1])
        self.next_basis = next_basis
        self.alive = ~np.asarray(terminal, dtype=bool)
        self.start_basis = np.atleast_2d(np.asarray(start_basis, dtype=float))
        features = np.asarray(features, dtype=float)
        # samples grouped by action: psi(s, a) is b(s) in block a, so every product below is
        # a set of (n_b x N_a) @ (N_a x n_b) blocks
        self._groups = [np.nonzero(actions == a)[0] for a in range(n_actions)]
        self._basis_t = [np.ascontiguousarray(basis[g].T) for g in self._groups]
        self.gram = np.zeros((n_actions * n_b, n_actions * n_b))
        self.rhs = np.zeros((n_actions * n_b, self.dim))
        for a, (g, bt) in enumerate(zip(self._groups, self._basis_t)):
            self.gram[a * n_b:(a + 1) * n_b, a * n_b:(a + 1) * n_b] = bt @ basis[g]
            self.rhs[a * n_b:(a + 1) * n_b] = bt @ features[g]
        self.iterations: List[int] = []
        self.cache_size, self.solves = 256, 0
        self._cache: 'OrderedDict[bytes, np.ndarray]' = OrderedDict()
        self._theta_random: Optional[np.ndarray] = None

    def lstd(self, q: np.ndarray) -> np.ndarray:
        """Theta (n_actions * n_b, D) of the Q-greedy policy with weights q."""
        return self._lstd_of(greedy_actions(q, self.next_basis, self.n_actions)[0])

    def _lstd_of(self, nxt: np.ndarray) -> np.ndarray:
        """
        Return Theta of the policy taking actions nxt in the samples' s', cached.

        The utilities of one query often lead to the same few policies, and Theta does not
        depend on w.
        """
        key = nxt.astype(np.int8).tobytes()
        theta = self._cache.pop(key, None)
        if theta is None:
            theta = self._solve(np.eye(self.n_actions)[nxt])
            self.solves += 1
        self._cache[key] = theta
        while len(self._cache) > self.cache_size:
            self._cache.popitem(last=False)
        return theta

    def _solve(self, next_policy: np.ndarray) -> np.ndarray:
        """Theta for action probabilities in each sample's s' (N, n_actions)."""
        n_b = self.n_basis
        cross = np.zeros_like(self.gram)
        weights = next_policy * self.alive[:, None]
        for a, (g, bt) in enumerate(zip(self._groups, self._basis_t)):
            nb = self.next_basis[g]
            for a2 in range(self.n_actions):
                cross[a * n_b:(a + 1) * n_b, a2 * n_b:(a2 + 1) * n_b] = (
                    bt @ (nb * weights[g, a2:a2 + 1]))
        a = self.gram - self.gamma * cross + self.ridge * np.eye(len(self.gram))
        return np.linalg.solve(a, self.rhs)

    def optimise(self, w: np.ndarray) -> Tuple[List[np.ndarray], np.ndarray]:
        """Q-weights of the LSPI policy for each utility (K, D), and its ybar (K, D)."""
        w = check_utilities(w, self.dim)
        policies, ybar = [], []
        for wk in w:
            q, theta = self._lspi(wk)
            policies.append(q)
            ybar.append(self.expected_features(q, theta))
        return policies, np.array(ybar)

    def expected_features(self, q: np.ndarray, theta: np.ndarray = None) -> np.ndarray:
        """(1 - gamma) psi(s0, pi(s0)) Theta, averaged over the start states."""
        theta = self.lstd(q) if theta is None else theta
        a0 = greedy_actions(q, self.start_basis, self.n_actions)[0]
        t = theta.reshape(self.n_actions, self.n_basis, -1)[a0]       # (M, n_b, D)
        return (1.0 - self.gamma) * np.einsum('mb,mbd->d', self.start_basis, t) / len(a0)

    def _lspi(self, w: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        # the first evaluation is of the uniformly random policy (no greedy choice yet)
        if self._theta_random is None:
            self._theta_random = self._solve(
                np.full((len(self.alive), self.n_actions), 1.0 / self.n_actions))
        q = self._theta_random @ w
        acts = greedy_actions(q, self.next_basis, self.n_actions)[0]
        for it in range(self.max_iter):
            theta = self._lstd_of(acts)
            q = theta @ w
            new = greedy_actions(q, self.next_basis, self.n_actions)[0]
            if np.array_equal(new, acts):
                break
            acts = new
        self.iterations.append(it + 1)
        return q, theta
