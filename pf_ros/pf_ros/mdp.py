"""
Discrete worlds on the learner's side: a transition model from counts, and its optimiser.

A demonstration of a discrete world visits states s_0 .. s_{H-1} (H = the world's horizon);
its features are the discounted time in each state, mapped through per-state features and
scaled so the visitation weights sum to 1. A utility <w, y> is then a state reward
r = F w summed with discounts over a finite horizon, so the optimal policy depends on time:
the policy class here is deterministic Markov policies over time, a table (T, S) of actions
where row t is used at step t (rows past the last repeat it; T = 1 is a stationary policy).
Backward induction gives the exact optimum of that class (which is also optimal among all
history-dependent policies) for any w, on the model, for the world's horizon and discount.
"""
from typing import List, Optional, Sequence, Tuple, Union

import numpy as np

from pf_ros.optimiser import check_utilities
from pf_ros.prior import feature_graph


class InvalidPolicyError(ValueError):
    """A policy does not fit the world (shape, range, or non-integer entries)."""


class PolicyShapeError(InvalidPolicyError):
    """A policy has the wrong number of states or steps."""


def check_policy(policy, n_states: int, n_actions: int) -> np.ndarray:
    """
    Return a tabular policy as an int table (T, S); a stationary (S,) becomes (1, S).

    Raises InvalidPolicyError naming what is wrong, before any world is touched.
    """
    arr = np.asarray(policy)
    if arr.dtype == object or not (np.issubdtype(arr.dtype, np.number) or arr.dtype == bool):
        raise InvalidPolicyError(f'policy must be numeric action indices, got dtype {arr.dtype}')
    if arr.ndim == 1:
        arr = arr[None, :]
    if arr.ndim != 2 or arr.shape[1] != n_states or arr.shape[0] < 1:
        raise PolicyShapeError(f'policy must have shape ({n_states},) or (T, {n_states}), '
                               f'got {np.shape(policy)}')
    if not np.all(np.isfinite(arr)):
        raise InvalidPolicyError('policy holds NaN or infinite entries')
    if np.any(arr != np.round(arr)):
        raise InvalidPolicyError('policy must hold integer action indices')
    arr = arr.astype(int)
    bad = (arr < 0) | (arr >= n_actions)
    if bad.any():
        t, s = (int(i[0]) for i in np.nonzero(bad))
        raise InvalidPolicyError(f'policy action {int(arr[t, s])} in state {s} (step {t}) is '
                                 f'outside [0, {n_actions})')
    return arr


def table_to_actions(policy) -> Tuple[List[int], int]:
    """Return a policy table as a message's (flat actions, steps): steps = 0 for one row."""
    table = np.asarray(policy, dtype=int)
    table = table[None] if table.ndim == 1 else table
    return [int(a) for a in table.ravel()], (len(table) if len(table) > 1 else 0)


def table_from_actions(actions: Sequence[int], steps: int, n_states: int,
                       n_actions: int) -> np.ndarray:
    """Return a message's (flat actions, steps) as a checked policy table (T, S)."""
    rows = max(int(steps), 1)
    if len(actions) != rows * n_states:
        raise PolicyShapeError(f'{len(actions)} actions for {rows} step(s) of {n_states} '
                               f'states')
    return check_policy(np.asarray(actions).reshape(rows, n_states), n_states, n_actions)


def action_at(table: np.ndarray, step: int, state: int) -> int:
    """Return the action of a policy table (T, S) at a step (rows past the last repeat it)."""
    return int(table[min(step, len(table) - 1), state])


#: the largest model held (actions x states x states, or x horizon steps): 64 Mi floats, 512 MiB
MAX_MODEL_ENTRIES = 2 ** 26
#: the largest feature value taken (time shares are at most 1; beyond this, scale them)
MAX_FEATURE = 1e6


def check_world(n_states: int, n_actions: int, features: Optional[np.ndarray], start: int,
                gamma: float, horizon: Optional[int]) -> np.ndarray:
    """
    Return a discrete world's features (n_states, d) as floats, or ValueError saying why not.

    features None: one per state (the identity).
    Checked before anything is built on them, so a bad world description costs no memory:
    sizes within MAX_MODEL_ENTRIES, the start a state, 0 < gamma <= 1 (1 only with a finite
    horizon), a horizon of at least one move, finite features within MAX_FEATURE.
    """
    if not (isinstance(n_states, (int, np.integer)) and n_states >= 1
            and isinstance(n_actions, (int, np.integer)) and n_actions >= 1):
        raise ValueError(f'n_states and n_actions must be whole numbers >= 1, got '
                         f'{n_states!r} and {n_actions!r}')
    steps = max(int(n_states), int(horizon or 0))
    if n_actions * n_states * steps > MAX_MODEL_ENTRIES:
        raise ValueError(f'{n_states} states x {n_actions} actions (horizon {horizon or 0}) '
                         f'is a model beyond {MAX_MODEL_ENTRIES} entries')
    if not (isinstance(start, (int, np.integer)) and 0 <= start < n_states):
        raise ValueError(f'start must be a state in [0, {n_states}), got {start!r}')
    if not 0.0 < gamma <= 1.0:
        raise ValueError(f'gamma must be in (0, 1], got {gamma!r}')
    if horizon is not None and horizon < 2:
        raise ValueError(f'horizon must be >= 2 (a start and one move) or none, got {horizon}')
    if horizon is None and gamma >= 1.0:
        raise ValueError('gamma 1 needs a finite horizon (the values would be infinite)')
    feats = np.eye(n_states) if features is None else np.asarray(features, dtype=float)
    if feats.ndim != 2 or feats.shape[0] != n_states or feats.shape[1] < 1:
        raise ValueError(f'state features must have shape ({n_states}, d >= 1), got '
                         f'{feats.shape}')
    if not np.all(np.abs(feats) <= MAX_FEATURE):
        raise ValueError(f'state features must be finite and within +-{MAX_FEATURE:g}')
    return feats


def count_transitions(triplets: np.ndarray, n_states: int, n_actions: int) -> np.ndarray:
    """Return counts C[a, s, s'] of (s, a, s') triplets; ValueError for anything not a triplet."""
    triplets = np.asarray(triplets)
    if triplets.size == 0:
        return np.zeros((n_actions, n_states, n_states))
    if triplets.ndim != 2 or triplets.shape[1] != 3:
        raise ValueError(f'triplets must have shape (n, 3), got {triplets.shape}')
    if not np.issubdtype(triplets.dtype, np.integer):
        if not np.all(np.isfinite(triplets)) or np.any(triplets != np.round(triplets)):
            raise ValueError("triplets must hold integer (s, a, s') indices")
        triplets = triplets.astype(int)
    s, a, s2 = triplets.T
    if np.any((s < 0) | (s >= n_states) | (s2 < 0) | (s2 >= n_states)):
        raise ValueError(f'triplet state out of range [0, {n_states})')
    if np.any((a < 0) | (a >= n_actions)):
        raise ValueError(f'triplet action out of range [0, {n_actions})')
    counts = np.zeros((n_actions, n_states, n_states))
    np.add.at(counts, (a, s, s2), 1.0)
    return counts


def transitions_from_counts(counts: np.ndarray, prior_strength: float = 0.0) -> np.ndarray:
    """
    Transition model P[a, s, s'] from counts: maximum likelihood by default.

    A (state, action) pair never tried behaves like the state's other actions taken together
    (its successors pooled); a state never seen stays put. `prior_strength` > 0 adds that many
    pseudo-counts of the pooled successors to every pair (a Dirichlet prior, empirical Bayes),
    which steadies pairs seen only a few times but biases every move toward the others: on the
    gridworld with 1,000 triplets it costs more than it gains, hence the default of 0.
    """
    counts = np.array(counts, dtype=float)
    n_states = counts.shape[1]
    pooled = counts.sum(axis=0)
    never = pooled.sum(axis=1) == 0
    pooled[never] = np.eye(n_states)[never]
    pooled /= pooled.sum(axis=1, keepdims=True)
    counts += max(float(prior_strength), 1e-12) * pooled[None]
    return counts / counts.sum(axis=2, keepdims=True)


#: The most pseudo-moves a pair's slip rate borrows from its action's other states (pool_slips).
MAX_SLIP_STRENGTH = 100.0


def pool_slips(counts: np.ndarray) -> np.ndarray:
    """
    Return counts C[a, s, s'] with each stay-put share shrunk toward its action's elsewhere.

    A move that slips (leaves the robot where it was) about as often from every state is
    estimated far better from all of them than from the few triplets of one pair: on the
    gridworld with 1,000 random triplets, about 8 per pair, one in ten slips 9 times out of
    10 and is taken for nearly a wall. Per action, over the pairs seen to move at least once,
    the slip rate p and its spread between states give a beta prior (empirical Bayes, method
    of moments; at most MAX_SLIP_STRENGTH pseudo-moves), so pairs whose rates truly differ
    keep their own. A pair's moved share keeps its own successors; pairs never seen to move
    (walls, a hold action) and each pair's total count stay as they were.
    """
    c = np.array(counts, dtype=float)
    diag = np.arange(c.shape[1])
    n = c.sum(axis=2)
    stay = c[:, diag, diag]
    movable = n > stay
    k = movable.sum(axis=1)
    with np.errstate(invalid='ignore', divide='ignore'):
        p = np.where(movable, stay, 0).sum(axis=1) / np.where(movable, n, 0).sum(axis=1)
        rate = np.where(movable, stay / n, 0.0)
        mean = rate.sum(axis=1) / k
        spread = (np.where(movable, (rate - mean[:, None]) ** 2, 0).sum(axis=1) / k
                  - np.where(movable, p[:, None] * (1 - p[:, None]) / n, 0).sum(axis=1) / k)
        strength = np.where(spread > 0, p * (1 - p) / spread - 1, MAX_SLIP_STRENGTH)
    strength = np.where(k >= 2, np.clip(strength, 0.0, MAX_SLIP_STRENGTH), 0.0)
    q_stay = (stay + strength[:, None] * p[:, None]) / (n + strength[:, None])
    a, s = np.nonzero(movable & (strength[:, None] > 0))
    moved = c[a, s] * ((1.0 - q_stay[a, s]) * n[a, s] / (n[a, s] - stay[a, s]))[:, None]
    moved[np.arange(len(a)), s] = q_stay[a, s] * n[a, s]
    c[a, s] = moved
    return c


def estimate_transitions(triplets: np.ndarray, n_states: int, n_actions: int,
                         prior_strength: float = 0.0) -> np.ndarray:
    """Transition model P[a, s, s'] from (s, a, s') triplets (see transitions_from_counts)."""
    return transitions_from_counts(count_transitions(triplets, n_states, n_actions),
                                   prior_strength)


def policy_matrix(transitions: np.ndarray, policy: np.ndarray) -> np.ndarray:
    """State-to-state matrices P_pi[s, s'] for one action row (S,) or a batch (..., S)."""
    policy = np.asarray(policy, dtype=int)
    states = np.arange(transitions.shape[1])
    return transitions[policy, states]


def _start_distribution(start: Union[int, np.ndarray], n_states: int) -> np.ndarray:
    if np.ndim(start) == 0:
        d0 = np.zeros(n_states)
        d0[int(start)] = 1.0
        return d0
    return np.asarray(start, dtype=float)


def _scale(gamma: float, horizon: Optional[int]) -> float:
    """Normaliser of discounted visits: 1 / sum_{t<H} gamma^t."""
    if horizon is None:
        return 1.0 - gamma
    return (1.0 - gamma) / (1.0 - gamma ** int(horizon)) if gamma < 1.0 else 1.0 / horizon


def occupancy(p_pi: np.ndarray, start: Union[int, np.ndarray], gamma: float,
              horizon: Optional[int] = None) -> np.ndarray:
    """
    Return the discounted state visitation of a stationary chain over `horizon` steps.

    `horizon` None means infinite; the visitation sums to 1.

    Solved exactly: sum_{t<H} gamma^t d_t = (I - gamma P^T)^-1 (I - (gamma P^T)^H) d_0.
    Works on one matrix (S, S) or a batch (K, S, S).
    """
    n = p_pi.shape[-1]
    d0 = _start_distribution(start, n)
    a = gamma * np.swapaxes(p_pi, -1, -2)
    rhs = np.broadcast_to(d0, p_pi.shape[:-1]).copy()
    if horizon is not None:
        rhs = rhs - np.einsum('...ij,...j->...i', np.linalg.matrix_power(a, int(horizon)), d0)
    mu = np.linalg.solve(np.eye(n) - a, rhs[..., None])[..., 0]
    return _scale(gamma, horizon) * mu


def policy_occupancy(transitions: np.ndarray, policy: np.ndarray,
                     start: Union[int, np.ndarray], gamma: float,
                     horizon: Optional[int] = None) -> np.ndarray:
    """
    Discounted visitation of policy tables (T, S) or a batch (K, T, S), summing to 1.

    A stationary table (T = 1) is solved in closed form; a time-dependent one by a forward
    pass d_{t+1} = d_t P_{pi_t} over the horizon (which it then needs).
    """
    table = np.asarray(policy, dtype=int)
    single = table.ndim == 2
    table = table[None] if single else table
    if table.shape[1] == 1:
        mu = occupancy(policy_matrix(transitions, table[:, 0]), start, gamma, horizon)
        return mu[0] if single else mu
    if horizon is None:
        raise ValueError('a time-dependent policy needs a finite horizon')
    k, steps, n = table.shape
    flat = transitions.reshape(-1, n)                    # row a * S + s holds P[a, s, :]
    d = np.broadcast_to(_start_distribution(start, n), (k, n)).copy()
    mu = d.copy()
    disc = 1.0
    spread = np.zeros((k, flat.shape[0]))
    index = table * n + np.arange(n)                     # (K, T, S): row of P per state
    batch = np.arange(k)[:, None]
    for t in np.minimum(np.arange(int(horizon) - 1), steps - 1):
        spread[:] = 0.0
        spread[batch, index[:, t]] = d                   # mass in s, moved by pi_t(s)
        d = spread @ flat
        disc *= gamma
        mu += disc * d
    mu *= _scale(gamma, horizon)
    return mu[0] if single else mu


def expected_features(transitions: np.ndarray, policy: np.ndarray,
                      start: Union[int, np.ndarray], features: np.ndarray, gamma: float,
                      horizon: Optional[int] = None) -> np.ndarray:
    """
    Return E[Phi(policy)] under a model for tables (T, S) or (K, T, S).

    A stationary (S,) is accepted for one policy. Occupancy mapped through state features
    (S, D).
    """
    table = np.asarray(policy, dtype=int)
    if table.ndim == 1:
        table = table[None]
    return policy_occupancy(transitions, table, start, gamma, horizon) @ features


def discounted_features(states: np.ndarray, features: np.ndarray, gamma: float) -> np.ndarray:
    """Features of one observed run: discounted visits of its states, weights summing to 1."""
    states = np.asarray(states, dtype=int)
    disc = gamma ** np.arange(len(states))
    return (disc / disc.sum()) @ features[states]


def backward_induction(transitions: np.ndarray, reward: np.ndarray, gamma: float,
                       horizon: int) -> Tuple[np.ndarray, np.ndarray]:
    """
    Optimal time-dependent policies for state rewards (K, S) over `horizon` states.

    Maximises E[sum_{t<H} gamma^t r(s_t)]: V_{H-1} = r, Q_t = r + gamma P V_{t+1}. Returns
    the tables (K, H-1, S) (at least one row) and the values V_0 (K, S). Ties take the lowest
    action index, so the result is deterministic.
    """
    r = np.atleast_2d(np.asarray(reward, dtype=float))
    n_actions, n_states, _ = transitions.shape
    flat = transitions.reshape(n_actions * n_states, n_states)
    steps = max(int(horizon) - 1, 1)
    tables = np.zeros((len(r), steps, n_states), dtype=int)
    v = r.T.copy()                                               # (S, K)
    for t in range(int(horizon) - 2, -1, -1):
        q = r.T[None] + gamma * (flat @ v).reshape(n_actions, n_states, -1)   # (A, S, K)
        tables[:, t] = q.argmax(axis=0).T
        v = q.max(axis=0)
    return tables, v.T


def policy_iteration(transitions: np.ndarray, reward: np.ndarray, gamma: float,
                     max_iter: int = 200) -> np.ndarray:
    """
    Optimal stationary policies (infinite horizon) for rewards (S,) or a batch (K, S).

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


def optimal_tables(transitions: np.ndarray, reward: np.ndarray, gamma: float,
                   horizon: Optional[int]) -> np.ndarray:
    """
    Return optimal policy tables (K, T, S) for rewards (K, S).

    Backward induction over a finite horizon, policy iteration (T = 1) over an infinite one.
    """
    if horizon is None:
        return policy_iteration(transitions, np.atleast_2d(reward), gamma)[:, None, :]
    return backward_induction(transitions, reward, gamma, horizon)[0]


class TabularOptimiser:
    """
    The PF inner optimiser for a discrete world: argmax_x <w, E[Phi(x)]> on a model.

    The model is re-estimated from its counts whenever transitions are observed (the random
    triplets first, then every demonstration's own moves), so it stops being wrong where the
    robot has actually been; with `pool_slips` (set by PFLoop from PFConfig) each move's slip
    rate is also shrunk toward its action's rate from the other states (see pool_slips).
    """

    #: optimise(W) returns the optimum of the (time-dependent) policy class on the model.
    exact = True

    def __init__(self, transitions: np.ndarray, features: np.ndarray,
                 start: Union[int, np.ndarray], gamma: float, horizon: Optional[int] = None,
                 counts: Optional[np.ndarray] = None):
        self.transitions = np.asarray(transitions, dtype=float)
        self.counts = None if counts is None else np.asarray(counts, dtype=float)
        self.features = np.asarray(features, dtype=float)
        self.start = start
        self.gamma = float(gamma)
        self.horizon = None if horizon is None else int(horizon)
        self.dim = self.features.shape[1]
        self._pool_slips = False

    @classmethod
    def from_triplets(cls, triplets: np.ndarray, n_states: int, n_actions: int,
                      features: Optional[np.ndarray], start: int, gamma: float,
                      horizon: Optional[int] = None) -> 'TabularOptimiser':
        """
        Build an optimiser on the maximum-likelihood model of (s, a, s') triplets.

        ValueError (check_world, count_transitions) for a world that cannot be one.
        """
        features = check_world(n_states, n_actions, features, start, gamma, horizon)
        counts = count_transitions(triplets, n_states, n_actions)
        return cls(transitions_from_counts(counts), features, start, gamma, horizon, counts)

    @property
    def pool_slips(self) -> bool:
        """Whether the model shrinks each move's slip rate toward its action's (see pool_slips)."""
        return self._pool_slips

    @pool_slips.setter
    def pool_slips(self, on: bool) -> None:
        if bool(on) == self._pool_slips:
            return
        self._pool_slips = bool(on)
        if self.counts is not None:
            self._estimate()

    def _estimate(self) -> None:
        counts = pool_slips(self.counts) if self._pool_slips else self.counts
        self.transitions = transitions_from_counts(counts)

    @property
    def n_states(self) -> int:
        """Return the number of states of the model."""
        return self.transitions.shape[1]

    @property
    def n_actions(self) -> int:
        """Return the number of actions of the model."""
        return self.transitions.shape[0]

    def check_transitions(self, triplets: np.ndarray) -> np.ndarray:
        """Observed triplets as an int array (n, 3), or ValueError (nothing changes)."""
        return count_transitions(triplets, self.n_states, self.n_actions)

    def observe_transitions(self, triplets: np.ndarray) -> None:
        """Refine the model with observed (s, a, s') moves (a model without counts is fixed)."""
        added = self.check_transitions(triplets)
        if self.counts is None or not added.any():
            return
        self.counts = self.counts + added
        self._estimate()

    def expected_features(self, policy: np.ndarray) -> np.ndarray:
        """E[Phi(x)] for one policy table (T, S) or a batch (K, T, S) under the model."""
        return expected_features(self.transitions, policy, self.start, self.features,
                                 self.gamma, self.horizon)

    @property
    def time_shares(self) -> bool:
        """Whether expected features are shares of time (every state's features sum to one)."""
        return bool(np.allclose(np.asarray(self.features).sum(axis=1), 1.0))

    def feature_graph(self) -> np.ndarray:
        """Adjacency between features from the model (for a prior smooth over the states)."""
        return feature_graph(self.transitions, self.features)

    def horizon_shares(self) -> np.ndarray:
        """
        Return each feature's largest undiscounted share of the horizon a run can reach (D,).

        The optimum for that feature alone, on the model, with every step counted alike: how
        long the robot can stay there within the horizon, not how soon it gets there (the
        discount is the user's; reach_weighted_bases makes up for the horizon only). Ones
        over an infinite horizon, where any reachable state can be held for ever.
        """
        if self.horizon is None:
            return np.ones(self.dim)
        reward = self.features.T                                     # (D, S): one per feature
        tables = optimal_tables(self.transitions, reward, 1.0, self.horizon)
        shares = policy_occupancy(self.transitions, tables, self.start, 1.0, self.horizon)
        return np.diag(shares @ self.features)

    def optimise(self, w: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """
        Return policy tables (K, T, S) optimal for utility weights (K, D).

        With their expected features (K, D).
        """
        reward = check_utilities(w, self.dim) @ self.features.T
        tables = optimal_tables(self.transitions, reward, self.gamma, self.horizon)
        return tables, self.expected_features(tables)
