"""
Priors over the user's utility weights w: the latent law, and smoothness over a graph.

A prior sample is a latent vector v (Gaussian: uniform directions, as in the paper; Cauchy:
a few features matter much more than the rest) mapped to the unit sphere by w = B v / |B v|.
B is the identity (every feature on its own), or the square root of a diffusion kernel over a
graph between features (Kondor & Lafferty 2002): for a tabular world, the states one move
apart in the learner's own transition model. Under such a B a large v_i is a smooth bump of
utility centred on state i and spreading to its neighbours, so a user who prefers the posture
one move further along a path makes the learner expect the next posture to be better still.
The posterior keeps a grid of such B (length scales, 0 = identity) and learns which fits.
"""
from typing import Callable, Dict, Optional, Sequence, Tuple

import numpy as np
from scipy.sparse.csgraph import shortest_path

#: Latent laws of v, as (sampler(rng, shape), log density of v up to a constant). 'sphere' is
#: uniform on the sphere (Gaussian v), as in the paper; 'heavy_tailed' (Cauchy coordinates) favours
#: utilities where a few features matter much more than the rest, such as reaching a target region:
#: it explores far-away features as readily as near ones. 'skewed' (the default for time-share
#: features, see AUTO) is heavy-tailed upward only (half-Cauchy above 0, half-Gaussian below): a
#: few features may be wanted much more than the rest, but none is much more disliked than the
#: rest. With time-share features (they sum to one, so adding a constant to w changes no answer) a
#: strong dislike of one state is a cheap way for a symmetric law to explain a coin-flip answer
#: between two equally bad demonstrations ("the loser spent time there"), and the belief then
#: steers the robot away from where the target may be; a person teaching a robot mostly says what
#: they want (README, "Beyond the paper").
PRIORS: Dict[str, Tuple[Callable, Callable]] = {
    'sphere': (lambda rng, shape: rng.standard_normal(shape),
               lambda v: -0.5 * np.sum(v * v, axis=-1)),
    'heavy_tailed': (lambda rng, shape: rng.standard_cauchy(shape),
                     lambda v: -np.sum(np.log1p(v * v), axis=-1)),
    'skewed': (lambda rng, shape: np.where(rng.random(shape) < 0.5,
                                           np.abs(rng.standard_cauchy(shape)),
                                           -np.abs(rng.standard_normal(shape))),
               lambda v: np.sum(np.where(v > 0, -np.log1p(v * v) - np.log(np.pi),
                                         -0.5 * v * v - 0.5 * np.log(2 * np.pi)), axis=-1)),
}

#: Priors that are mixtures of the latent laws above: the posterior weighs each component by
#: how well it explains the answers (Bayesian model averaging), so the learner is as quick as
#: the heavy-tailed law where a few features matter and as sure as the sphere where many do.
MIXTURES: Dict[str, Tuple[str, ...]] = {'mixture': ('sphere', 'heavy_tailed')}

#: The default prior's name: 'skewed' where the features are shares of time (a world whose
#: optimiser says ``time_shares``: its features sum to one, so a strong dislike of one state is
#: a cheap explanation of a coin flip), 'heavy_tailed' elsewhere (continuous worlds' features,
#: where avoiding a region is as sayable as wanting one).
AUTO = 'auto'

#: Every prior name a learner accepts.
PRIOR_NAMES: Tuple[str, ...] = (AUTO,) + tuple(sorted(PRIORS)) + tuple(sorted(MIXTURES))


def resolve_prior(name: str, time_shares: bool) -> str:
    """Return the prior a name means for a world (AUTO by its features, else the name)."""
    if name == AUTO:
        return 'skewed' if time_shares else 'heavy_tailed'
    return name


def prior_components(name: str) -> Tuple[str, ...]:
    """Return the latent laws (PRIORS keys) a prior name is made of; ValueError if unknown."""
    if name in PRIORS:
        return (name,)
    if name in MIXTURES:
        return MIXTURES[name]
    raise ValueError(f'prior must be one of {list(PRIOR_NAMES)}, got {name!r}')


def direction(v: np.ndarray) -> np.ndarray:
    """Rows of v scaled to unit length."""
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def feature_graph(transitions: np.ndarray, features: np.ndarray) -> np.ndarray:
    """
    Symmetric weighted adjacency between features from a tabular model (A, S, S).

    Two states are linked by the largest probability, over actions and both directions, of
    moving between them; features (S, D) carry the links over to features (F^T G F).
    """
    t = np.asarray(transitions, dtype=float).max(axis=0)
    g = np.maximum(t, t.T)
    np.fill_diagonal(g, 0.0)
    f = np.asarray(features, dtype=float)
    out = f.T @ g @ f
    np.fill_diagonal(out, 0.0)
    return out


#: the largest smoothness scale (far beyond it every kernel is the same: all states alike)
MAX_SCALE = 1e4


def check_scales(scales: Sequence[float]) -> None:
    """Raise ValueError unless every smoothness scale is a number in [0, MAX_SCALE]."""
    bad = [s for s in scales
           if isinstance(s, bool) or not isinstance(s, (int, float)) or not 0 <= s <= MAX_SCALE]
    if bad:
        raise ValueError(f'smoothness scales must be numbers in [0, {MAX_SCALE:g}], got {bad!r}')


def _adjacency(adjacency: np.ndarray) -> np.ndarray:
    """Return a graph's weights as a float array; ValueError unless square, finite, >= 0."""
    a = np.asarray(adjacency, dtype=float)
    if a.ndim != 2 or a.shape[0] != a.shape[1] or not np.all(np.isfinite(a)) or np.any(a < 0):
        raise ValueError('adjacency must be a square matrix of finite, non-negative weights')
    return a


def diffusion_bases(adjacency: np.ndarray, scales: Sequence[float]) -> np.ndarray:
    """
    Square roots B of the unit-diagonal diffusion kernels exp(-s L), one per scale s.

    L is the graph Laplacian of adjacency (D, D); scale 0 gives the identity. Returns (K, D, D).
    """
    a = _adjacency(adjacency)
    check_scales(scales)
    a = np.maximum(a, a.T)
    lam, vec = np.linalg.eigh(np.diag(a.sum(axis=1)) - a)
    bases = []
    for s in scales:
        k = (vec * np.exp(-s * lam)) @ vec.T
        d = np.sqrt(np.diag(k))
        k = k / np.outer(d, d)
        lk, vk = np.linalg.eigh(k)
        bases.append((vk * np.sqrt(np.maximum(lk, 0.0))) @ vk.T)
    return np.array(bases)


#: reach_weighted: a state the robot can spend at least this share of the horizon in keeps its
#: weight (the time it can stay already makes it a goal the prior's draws go to); below it the
#: weight grows as the share shrinks.
REACH_FULL = 0.5
#: A state the robot can spend less than this share of the horizon in counts as this (so no
#: weight is scaled up more than REACH_FULL / REACH_FLOOR times).
REACH_FLOOR = 0.05


def reach_weighted_bases(reach: np.ndarray,
                         bases: Optional[np.ndarray] = None) -> Optional[np.ndarray]:
    """
    Bases B diag(c) whose latent weight on each state is scaled by c = REACH_FULL / its reach.

    reach (D,): the largest share of the horizon the model lets the robot spend in each state,
    every step counted alike (TabularOptimiser.horizon_shares). With time-share features a
    state reached only late in a short run holds a small share, so under an unscaled prior the
    optimum of a draw mostly stops near the start; scaled, a far state is about as likely to
    be where the optimum goes. A state the robot can hold for at least REACH_FULL of the run
    keeps c = 1, and the share is undiscounted: the discount is the user's own preference for
    sooner, and of two states wanted alike the nearer is better, which the prior should not
    undo (on the gridworld, whose horizon is long beside every route, nothing is scaled: there
    a tilt of a few percent toward far states made targets of several equal states three times
    slower). Scaling the latent, before the diffusion bases (K, D, D) spread it, keeps a bump's
    neighbours as they were. States the robot cannot reach keep c = 1 (no answer sees them).
    Returns `bases` itself where no state is scaled.
    """
    reach = np.asarray(reach, dtype=float)
    if reach.ndim != 1 or not np.all(np.isfinite(reach)) or np.any(reach < 0):
        raise ValueError('reach must be a finite, non-negative vector')
    scale = np.where(reach > 1e-6, REACH_FULL / np.clip(reach, REACH_FLOOR, REACH_FULL), 1.0)
    if np.all(scale == 1.0):
        return bases
    base = np.eye(len(reach))[None] if bases is None else np.asarray(bases, dtype=float)
    return base * scale[None, None, :]


#: Largest goal region (connected states valued alike) and the decays of graded goals in
#: goal_utilities: the places a person may want the robot to be.
GOAL_REGION_MAX = 4
GOAL_DECAYS = (0.25, 0.5)


def _connected_sets(linked: np.ndarray, max_size: int) -> list:
    """Every connected set of up to max_size nodes of a graph (D, D) of booleans, as tuples."""
    neighbours = [set(np.flatnonzero(row)) for row in linked]
    level = {frozenset([i]) for i in range(len(linked))}
    found = list(level)
    for _ in range(max_size - 1):
        level = {s | {j} for s in level for i in s for j in neighbours[i] if j not in s}
        found.extend(level)
    return sorted(tuple(sorted(s)) for s in found)


def goal_utilities(adjacency: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
    """
    Return utilities of places a person may want (K, D), and their log prior weights (K,).

    Two kinds, over a graph between features (states): a goal region, every connected set of
    up to GOAL_REGION_MAX states valued alike (the rest 0), and a graded goal, one state with
    the others worth decay^(moves from it) (decays GOAL_DECAYS). Each region size and each
    decay is an equal share of the prior, uniform within it. The rows are unit length, not
    centred; a row that values every state alike is left out.
    """
    a = _adjacency(adjacency)
    linked = (np.maximum(a, a.T) > 0) & ~np.eye(len(a), dtype=bool)
    rows, kinds = [], []
    for states in _connected_sets(linked, GOAL_REGION_MAX):
        region = np.zeros(len(a))
        region[list(states)] = 1.0
        rows.append(region)
        kinds.append(len(states))
    hops = shortest_path(linked.astype(float), unweighted=True)
    for k, decay in enumerate(GOAL_DECAYS):
        rows.extend(decay ** hops)  # a state out of reach (inf moves) is worth 0
        kinds.extend([-1 - k] * len(a))
    rows, kinds = np.array(rows), np.array(kinds)
    wanted = np.ptp(rows, axis=1) > 0  # valuing every state alike is wanting nothing
    rows, kinds = rows[wanted], kinds[wanted]
    log_prior = np.zeros(len(kinds))
    for kind in np.unique(kinds):
        mine = kinds == kind
        log_prior[mine] = -np.log(mine.sum() * len(np.unique(kinds)))
    return direction(rows), log_prior
