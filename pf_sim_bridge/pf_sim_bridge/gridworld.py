"""
The paper's gridworld: 25 states, 5 actions, a slippery floor and a hidden target.

This is the reference implementation of the discrete-world protocol the executor runs and the
benchmarks score: n_states, n_actions, start, gamma, horizon, features, w_star, step,
random_triplets, run, demonstrate, true_utility, policy_value, random_policy_value,
optimal_value. Policies are tables (T, S) of actions over time (pf_ros.mdp); the optimum is
that of the same class (backward induction on the true model).

Targets a person might want (:func:`target_weights`, the benchmarks' ``--targets``):
``corner`` is the paper's task (the 2 x 2 block in the far corner); ``random`` draws, per seed,
one of ``block`` (a 2 x 2 block anywhere), ``single`` (one state anywhere), ``several`` (three
states of equal value anywhere) or ``dense`` (every state its own Gaussian weight). Marked
states weigh 1 and the others -0.1 before normalising; marked states never include the start.
"""
from itertools import combinations
from typing import Iterable, List, Optional, Tuple

import numpy as np

from pf_ros.mdp import (action_at, check_policy, discounted_features, expected_features,
                        occupancy, optimal_tables)
from pf_ros.sampling import draw_rows
from pf_sim_bridge.world import Demo, run_triplets

#: Action names in index order.
ACTIONS = ('up', 'down', 'left', 'right', 'stay')
_MOVES = ((-1, 0), (1, 0), (0, -1), (0, 1), (0, 0))
#: The kinds of hidden utility `random` targets cycle through (seed modulo 4).
TARGET_KINDS = ('block', 'single', 'several', 'dense')
#: The share of `random` targets drawn from a continuous law (`dense`: uniform directions on
#: the sphere), outside target_family's finite hypotheses: a bound's prior gives it the sphere.
DENSE_SHARE = 1.0 / len(TARGET_KINDS)
TARGET_FAMILIES = ('corner', 'random')


def marked_weights(n_states: int, marked: Iterable[int], off_target: float = -0.1) -> np.ndarray:
    """Return unit weights: 1 on the marked states, `off_target` elsewhere, normalised."""
    w = np.full(n_states, float(off_target))
    w[list(marked)] = 1.0
    return w / np.linalg.norm(w)


def _blocks(size: int, start: Tuple[int, int]) -> List[List[int]]:
    """Return the states of every 2 x 2 block that leaves out the start."""
    corners = [(r, c) for r in range(size - 1) for c in range(size - 1)
               if not (r <= start[0] <= r + 1 and c <= start[1] <= c + 1)]
    return [[(r + i) * size + c + j for i in (0, 1) for j in (0, 1)] for r, c in corners]


def _others(size: int, start: Tuple[int, int]) -> np.ndarray:
    """Return every state but the start."""
    return np.array([s for s in range(size * size) if s != start[0] * size + start[1]])


def target_weights(kind: str, rng: np.random.Generator, size: int = 5,
                   start: Tuple[int, int] = (0, 0)) -> np.ndarray:
    """Draw a hidden utility w* of one kind (TARGET_KINDS, or 'corner') with rng."""
    n = size * size
    if kind == 'corner':
        return marked_weights(n, [r * size + c for r in (size - 2, size - 1)
                                  for c in (size - 2, size - 1)])
    if kind == 'block':
        blocks = _blocks(size, start)
        return marked_weights(n, blocks[rng.integers(len(blocks))])
    others = _others(size, start)
    if kind == 'single':
        return marked_weights(n, [rng.choice(others)])
    if kind == 'several':
        return marked_weights(n, rng.choice(others, size=3, replace=False))
    if kind == 'dense':
        w = rng.standard_normal(n)
        return w / np.linalg.norm(w)
    raise ValueError(f'unknown target kind {kind!r}; known: corner, {", ".join(TARGET_KINDS)}')


def target_family(size: int = 5, start: Tuple[int, int] = (0, 0)) -> Tuple[np.ndarray, np.ndarray]:
    """
    Return every hidden utility of the finite kinds, (K, S), and their log prior weights (K,).

    Every 2 x 2 block, single state and three states that `block`, `single` and `several` may
    draw (the corner block among them), each kind a third of the mass; `dense` has no finite
    family (a bound's prior gives it DENSE_SHARE on the sphere, the rest to these). For a
    bound: a learner told the targets' law knows all a prior could.
    """
    n = size * size
    others = _others(size, start)
    kinds = [_blocks(size, start), [[s] for s in others], list(combinations(others, 3))]
    weights = np.array([marked_weights(n, marked) for sets in kinds for marked in sets])
    log_prior = np.concatenate([np.full(len(sets), -np.log(len(sets) * len(kinds)))
                                for sets in kinds])
    return weights, log_prior


def target_kind(family: str, seed: int) -> str:
    """Return the kind of target a family gives a seed ('corner', or one of TARGET_KINDS)."""
    if family == 'corner':
        return 'corner'
    if family == 'random':
        return TARGET_KINDS[seed % len(TARGET_KINDS)]
    raise ValueError(f'unknown target family {family!r}; known: {", ".join(TARGET_FAMILIES)}')


class GridWorld:
    """A size x size grid; moves succeed with probability 1 - slip, a move into a wall fails."""

    n_actions = len(ACTIONS)
    #: The share of the targets' law that target_family leaves out (the dense kind, DENSE_SHARE).
    family_sphere_share = DENSE_SHARE

    def __init__(self, size: int = 5, slip: float = 0.5, gamma: float = 0.95,
                 horizon: int = 300, start: Tuple[int, int] = (0, 0),
                 target: Optional[Iterable[Tuple[int, int]]] = None,
                 off_target: float = -0.1, w_star: Optional[np.ndarray] = None):
        """
        Set up the grid with its hidden utility.

        target: marked cells (default: the 2 x 2 block in the far corner); or w_star: any
        hidden utility weights (S,), normalised here.
        """
        self.size = size
        self.n_states = size * size
        self.slip = slip
        self.gamma = gamma
        self.horizon = horizon
        self.start = self.index(*start)
        self.features = np.eye(self.n_states)
        self.target_name = 'corner' if w_star is None and target is None else 'custom'
        if w_star is not None:
            w = np.asarray(w_star, dtype=float)
            if w.shape != (self.n_states,) or not np.all(np.isfinite(w)) or not w.any():
                raise ValueError(f'w_star must be {self.n_states} finite weights, not all 0')
            self.w_star = w / np.linalg.norm(w)
        else:
            if target is None:
                target = [(r, c) for r in (size - 2, size - 1) for c in (size - 2, size - 1)]
            self.w_star = marked_weights(self.n_states, [self.index(r, c) for r, c in target],
                                         off_target)
        self.target = sorted(int(s) for s in np.flatnonzero(self.w_star == self.w_star.max()))
        self.transitions = self._true_transitions()
        self._optimal_value: Optional[float] = None

    @classmethod
    def for_seed(cls, family: str, seed: int) -> 'GridWorld':
        """Return the gridworld whose hidden utility a target family gives this seed."""
        rng = np.random.default_rng([seed, 7919])
        kind = target_kind(family, seed)
        world = cls(w_star=target_weights(kind, rng))
        world.target_name = kind
        return world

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
        """Draw n (s, a, s') triplets from uniformly random states and actions."""
        s = rng.integers(self.n_states, size=n)
        a = rng.integers(self.n_actions, size=n)
        return np.stack([s, a, draw_rows(rng, self.transitions[a, s])], axis=1)

    def rollout(self, policy: np.ndarray,
                rng: np.random.Generator) -> Tuple[np.ndarray, np.ndarray]:
        """
        Return the states visited over the horizon by a policy table from the start.

        And the actions taken.
        """
        table = check_policy(policy, self.n_states, self.n_actions)
        draws = rng.random(self.horizon)
        states = np.empty(self.horizon, dtype=int)
        actions = np.empty(self.horizon - 1, dtype=int)
        s = self.start
        for t in range(self.horizon):
            states[t] = s
            if t == self.horizon - 1:
                break
            a = actions[t] = action_at(table, t, s)
            s = int(draw_rows(None, self.transitions[a, s], draws[t:t + 1])[0])
        return states, actions

    def run(self, policy: np.ndarray, rng: np.random.Generator) -> Demo:
        """
        Execute one run of a policy table.

        Return its features (discounted time in each state), true utility and moves.
        """
        states, actions = self.rollout(policy, rng)
        y = discounted_features(states, self.features, self.gamma)
        return Demo(y, self.true_utility(y), run_triplets(states, actions))

    def demonstrate(self, policy: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Features of one executed run (see ``run``)."""
        return self.run(policy, rng).y

    def render(self, demo: Demo) -> Tuple[List[np.ndarray], str]:
        """Return a person's view of a run: its animation's frames and its text map."""
        from pf_sim_bridge import views
        return views.gridworld(self.size, demo.y, demo.triplets, self.start, self.gamma)

    def true_utility(self, y: np.ndarray) -> float:
        """Return the hidden utility <w*, y> a scripted user judges by."""
        return float(self.w_star @ y)

    def policy_value(self, policy: np.ndarray) -> float:
        """Exact expected true utility of a policy table in the true world."""
        table = check_policy(policy, self.n_states, self.n_actions)
        return self.true_utility(expected_features(
            self.transitions, table, self.start, self.features, self.gamma, self.horizon))

    def random_policy_value(self) -> float:
        """
        Return the expected true utility of the uniformly random policy.

        (0 on the normalised scale.)
        """
        mu = occupancy(self.transitions.mean(axis=0), self.start, self.gamma, self.horizon)
        return self.true_utility(mu @ self.features)

    def target_family(self) -> Tuple[np.ndarray, np.ndarray]:
        """Return the finite family of hidden utilities targets are drawn from (target_family)."""
        return target_family(self.size, divmod(self.start, self.size))

    def optimal_policy(self) -> np.ndarray:
        """Return the optimal policy table for w* in the true world (backward induction)."""
        reward = (self.features @ self.w_star)[None]
        return optimal_tables(self.transitions, reward, self.gamma, self.horizon)[0]

    def optimal_value(self) -> float:
        """Return the expected true utility of the optimal policy (1 on the normalised scale)."""
        if self._optimal_value is None:
            self._optimal_value = self.policy_value(self.optimal_policy())
        return self._optimal_value
