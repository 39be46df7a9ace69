"""
CMA-ES behind the LinearOptimiser protocol, for worlds given by a generative model.

For each utility w the search maximises <w, ybar(x)> over a parameter vector x, where ybar(x)
is estimated by rolling out x in the learner's own model of the world (a RolloutModel: the
optimiser asks pycma for candidates and tells it their values; it never owns the world).
A query needs many such searches (the PF sequence, its restarts), so:

- every rollout is archived as (x, ybar(x)); the objective is linear in ybar, so the whole
  archive is re-scored for any new w at no cost, and each search starts from the archived x
  that is best for its w;
- the searches of one optimise() call advance in lockstep, so each generation of all of them
  is one batched call of the model (vectorised over policies where the world allows);
- optimise() spends at most `budget` rollouts; a search stops early when it cannot raise the
  archive's best for its w by a fraction `min_gain` within `patience` generations, and a w
  already searched is answered by the archive alone: the budget left unspent is counted in
  rollouts_saved_by_archive;
- a world whose good policies lie far from x0 may seed the archive once with `initial_random`
  points spread over the bounds (a one-off design, outside the first call's budget), so that
  every w starts from the archive's best of a diverse set;
- a rollout whose features are NaN, infinite or larger than `max_feature_norm` is dropped
  from the objective (its candidate ranks last) with a warning and counted; it never enters
  the archive.

ybar(x) is the mean of `repeats` rollouts (1 for deterministic models; more for noisy worlds,
each world's factory states its choice). The archive holds at most `archive_size` entries:
when full, it keeps the entries best for the utilities seen recently and the newest ones.
"""
from dataclasses import dataclass
from typing import List, Optional, Protocol, Tuple
import warnings

import cma
import numpy as np

from pf_ros.optimiser import check_utilities


class RolloutModel(Protocol):
    """
    A generative model of a world with parameterised policies, on the learner's side.

    rollout(X (N, n_params), rng) -> features Y (N, dim); a row of NaN marks a rollout that
    blew up. Optional attributes: `bounds` ((n_params,), (n_params,)) for box constraints,
    `x0` (n_params,) the first search's start, `sigma0` its step size, and
    `validate(X, rng) -> Y`, a costlier, more faithful estimate used to confirm the entries
    optimise() returns (e.g. a longer horizon).
    """

    n_params: int
    dim: int

    def rollout(self, params: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        ...


class RolloutWarning(RuntimeWarning):
    """A rollout was dropped from the objective (NaN or exploding features)."""


@dataclass
class CMAESConfig:
    """Parameters of the CMA-ES optimiser (per optimise() call unless said otherwise)."""

    budget: int = 400               # rollouts per optimise() call, all utilities together
    popsize: Optional[int] = None   # pycma's default 4 + 3 ln(n) when None
    sigma0: Optional[float] = None  # the model's sigma0, else 0.3
    repeats: int = 1                # rollouts averaged per evaluated x
    patience: int = 5               # generations without gain on the archive's best
    min_gain: float = 1e-4          # a smaller relative rise of <w, ybar> is no gain
    archive_size: int = 20000       # archived (x, ybar) entries kept at most
    max_feature_norm: float = 10.0  # larger features count as an exploded rollout
    reuse_cosine: float = 1.0 - 1e-9  # a w this aligned with one already searched reuses it
    initial_random: int = 0         # first call only: this many x uniform in the bounds (or
    #                                 x0 + sigma0 N(0, 1)) seed the archive, beside x0

    def __post_init__(self):
        if self.repeats < 1:
            raise ValueError(f'repeats must be >= 1, got {self.repeats}')
        if self.budget < 2 * self.repeats:
            raise ValueError(f'budget must allow one generation of 2, got {self.budget}')
        if self.popsize is not None and self.popsize < 2:
            raise ValueError(f'popsize must be >= 2, got {self.popsize}')
        if self.patience < 1 or self.archive_size < 10 or not self.min_gain >= 0:
            raise ValueError('need patience >= 1, archive_size >= 10 and min_gain >= 0')
        if self.initial_random < 0:
            raise ValueError(f'initial_random must be >= 0, got {self.initial_random}')


class RolloutArchive:
    """Every evaluated (x, ybar(x)), bounded; re-scored for any utility by one product."""

    def __init__(self, n_params: int, dim: int, capacity: int):
        self.capacity = int(capacity)
        self.x = np.zeros((0, n_params))
        self.y = np.zeros((0, dim))
        self.checked = np.zeros(0, dtype=bool)  # ybar re-estimated by model.validate
        self._recent_w = np.zeros((0, dim))

    def __len__(self) -> int:
        return len(self.x)

    def add(self, x: np.ndarray, y: np.ndarray) -> None:
        """Append entries; prune to half the capacity when full."""
        self.x = np.vstack([self.x, x])
        self.y = np.vstack([self.y, y])
        self.checked = np.concatenate([self.checked, np.zeros(len(x), dtype=bool)])
        if len(self.x) > self.capacity:
            self._prune()

    def remember(self, w: np.ndarray) -> None:
        """Note utilities searched for (pruning keeps what is best for the recent ones)."""
        self._recent_w = np.vstack([self._recent_w, w])[-64:]

    def best(self, w: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """Index of the best entry for each utility (K, D), and its value <w, ybar>."""
        scores = self.y @ w.T
        idx = np.argmax(scores, axis=0)
        return idx, scores[idx, np.arange(len(w))]

    def _prune(self) -> None:
        keep_new = self.capacity // 4
        newest = np.arange(len(self.x) - keep_new, len(self.x))
        keep = [newest]
        if len(self._recent_w):
            per_w = max(1, (self.capacity // 4) // len(self._recent_w))
            scores = self.y @ self._recent_w.T
            keep.append(np.argsort(-scores, axis=0)[:per_w].ravel())
        idx = np.unique(np.concatenate(keep))
        self.x, self.y, self.checked = self.x[idx], self.y[idx], self.checked[idx]

    def drop(self, idx: np.ndarray) -> None:
        """Remove entries (a validation found them invalid)."""
        keep = np.ones(len(self.x), dtype=bool)
        keep[idx] = False
        self.x, self.y, self.checked = self.x[keep], self.y[keep], self.checked[keep]


class CMAESOptimiser:
    """A LinearOptimiser: for each w, argmax_x <w, ybar(x)> by CMA-ES on a RolloutModel."""

    def __init__(self, model: RolloutModel, rng: np.random.Generator,
                 config: Optional[CMAESConfig] = None):
        self.model = model
        self.rng = rng
        self.config = config or CMAESConfig()
        self.n_params = int(model.n_params)
        self.dim = int(model.dim)
        bounds = getattr(model, 'bounds', None)
        self.bounds = None if bounds is None else (np.asarray(bounds[0], dtype=float),
                                                   np.asarray(bounds[1], dtype=float))
        x0 = getattr(model, 'x0', None)
        self.x0 = np.zeros(self.n_params) if x0 is None else np.asarray(x0, dtype=float)
        self.sigma0 = float(self.config.sigma0 or getattr(model, 'sigma0', None) or 0.3)
        self.archive = RolloutArchive(self.n_params, self.dim, self.config.archive_size)
        self._searched = np.zeros((0, self.dim))
        self.rollouts_run = 0
        self.rollouts_saved_by_archive = 0
        self.rollouts_dropped = 0
        self.rollouts_validated = 0
        self.searches = 0

    # -- the protocol ----------------------------------------------------------------------
    def optimise(self, w: np.ndarray) -> Tuple[List[np.ndarray], np.ndarray]:
        """Parameter vectors optimal for each utility w (K, D) and their ybar (K, D)."""
        w = check_utilities(w, self.dim)
        budget = self.config.budget
        if len(self.archive) == 0:  # x0 from the budget; an initial design beside it
            budget -= self._evaluate_into_archive(self.x0[None, :])
            if self.config.initial_random:
                self._evaluate_into_archive(self._initial_design(self.config.initial_random))
        todo = [k for k in range(len(w)) if not self._already_searched(w[k])]
        self.rollouts_saved_by_archive += (len(w) - len(todo)) * (budget // len(w))
        if todo:
            self._search(w[todo], budget)
        if len(self.archive) == 0:
            raise RuntimeError(f'every one of {self.rollouts_run} rollouts gave NaN or '
                               'exploding features: no policy to return')
        self._searched = np.vstack([self._searched, w])[-256:]
        self.archive.remember(w)
        self._validate_best(w)
        idx, _ = self.archive.best(w)
        return [self.archive.x[i].copy() for i in idx], self.archive.y[idx].copy()

    # -- searching -------------------------------------------------------------------------
    def _search(self, w: np.ndarray, budget: int) -> None:
        """CMA-ES for each utility in lockstep, each warm-started from its best archived x."""
        cfg = self.config
        share = budget // len(w)
        popsize = cfg.popsize or int(4 + 3 * np.log(self.n_params))
        popsize = max(2, min(popsize, share // cfg.repeats))
        cost = popsize * cfg.repeats
        if share < cost:  # too many utilities for the budget: the archive answers
            return
        if len(self.archive):
            idx, best_value = self.archive.best(w)
            starts = self.archive.x[idx]
        else:
            best_value, starts = np.full(len(w), -np.inf), np.repeat(self.x0[None], len(w), 0)
        searches = []
        for k in range(len(w)):
            opts = {'popsize': popsize, 'seed': int(self.rng.integers(1, 2 ** 31 - 1)),
                    'verbose': -9, 'verb_log': 0, 'verb_disp': 0, 'tolflatfitness': 10 ** 6}
            if self.bounds is not None:
                opts['bounds'] = [self.bounds[0].tolist(), self.bounds[1].tolist()]
            start = self._inside(starts[k])
            searches.append(cma.CMAEvolutionStrategy(start, self.sigma0, opts))
        self.searches += len(w)
        used = np.zeros(len(w), dtype=int)
        stall = np.zeros(len(w), dtype=int)
        active = list(range(len(w)))
        while active:
            asked = [searches[k].ask() for k in active]
            x = np.vstack([np.asarray(a, dtype=float) for a in asked])
            if self.bounds is not None:
                x = np.clip(x, self.bounds[0], self.bounds[1])
            y, ok = self._evaluate(x)
            self.archive.add(x[ok], y[ok])
            still = []
            for j, k in enumerate(active):
                rows = slice(j * popsize, (j + 1) * popsize)
                value = y[rows] @ w[k]
                good = ok[rows]
                worst = value[good].min() if good.any() else 0.0
                fitness = np.where(good, -value, -worst + 1.0 + np.abs(worst))
                searches[k].tell(asked[j], fitness.tolist())
                used[k] += cost
                top = value[good].max() if good.any() else -np.inf
                if top > best_value[k] + cfg.min_gain * abs(best_value[k]):
                    best_value[k], stall[k] = top, 0
                else:
                    stall[k] += 1
                if stall[k] >= cfg.patience:
                    self.rollouts_saved_by_archive += int(max(0, share - used[k]))
                elif used[k] + cost <= share and not searches[k].stop():
                    still.append(k)
            active = still

    def _initial_design(self, n: int) -> np.ndarray:
        """Return n points spread over the search space (uniform in the bounds when given)."""
        if self.bounds is not None:
            return self.rng.uniform(self.bounds[0], self.bounds[1], size=(n, self.n_params))
        return self.x0 + self.sigma0 * self.rng.standard_normal((n, self.n_params))

    def _inside(self, x: np.ndarray) -> np.ndarray:
        """Return a start strictly inside the bounds (pycma rejects one on the boundary)."""
        if self.bounds is None:
            return x.copy()
        lo, hi = self.bounds
        margin = 1e-6 * (hi - lo)
        return np.clip(x, lo + margin, hi - margin)

    def _already_searched(self, w: np.ndarray) -> bool:
        if len(self._searched) == 0:
            return False
        norms = np.linalg.norm(self._searched, axis=1) * max(np.linalg.norm(w), 1e-300)
        cos = (self._searched @ w) / np.maximum(norms, 1e-300)
        return bool(np.any(cos >= self.config.reuse_cosine))

    def _validate_best(self, w: np.ndarray, rounds: int = 5) -> None:
        """
        Re-estimate the best archived entries for w with model.validate, if it has one.

        A model may roll out cheaply (a short horizon) while searching and offer a longer,
        more faithful rollout to confirm what it returns: an entry whose validated features
        rank lower is replaced by the next best, for a few rounds.
        """
        validate = getattr(self.model, 'validate', None)
        if validate is None:
            return
        for _ in range(rounds):
            idx, _ = self.archive.best(w)
            todo = np.unique(idx[~self.archive.checked[idx]])
            if len(todo) == 0:
                return
            y = np.asarray(validate(self.archive.x[todo], self.rng), dtype=float)
            if y.shape != (len(todo), self.dim):
                raise ValueError(f'model.validate returned shape {y.shape}, '
                                 f'expected ({len(todo)}, {self.dim})')
            self.rollouts_validated += len(todo)
            bad = self._invalid(y)
            self.archive.y[todo[~bad]] = y[~bad]
            self.archive.checked[todo[~bad]] = True
            if bad.any():
                self.archive.drop(todo[bad])
                if len(self.archive) == 0:
                    raise RuntimeError('every archived rollout failed its validation')

    # -- evaluating ------------------------------------------------------------------------
    def _invalid(self, y: np.ndarray) -> np.ndarray:
        """Rows that are NaN, infinite or exploding; counted and warned about."""
        bad = ~np.all(np.isfinite(y), axis=1)
        bad[~bad] = np.linalg.norm(y[~bad], axis=1) > self.config.max_feature_norm
        if bad.any():
            self.rollouts_dropped += int(bad.sum())
            warnings.warn(f'{int(bad.sum())} of {len(y)} rollouts gave NaN or exploding '
                          f'features and were dropped ({self.rollouts_dropped} so far)',
                          RolloutWarning, stacklevel=4)
        return bad

    def _evaluate(self, x: np.ndarray) -> Tuple[np.ndarray, np.ndarray]:
        """Return ybar for each row of x (mean of `repeats` valid rollouts) and which are valid."""
        r = self.config.repeats
        y = np.asarray(self.model.rollout(np.repeat(x, r, axis=0), self.rng), dtype=float)
        if y.shape != (len(x) * r, self.dim):
            raise ValueError(f'model.rollout returned shape {y.shape}, '
                             f'expected ({len(x) * r}, {self.dim})')
        self.rollouts_run += len(y)
        bad = self._invalid(y)
        y = np.where(bad[:, None], 0.0, y).reshape(len(x), r, self.dim)
        n_ok = (~bad).reshape(len(x), r).sum(axis=1)
        ybar = y.sum(axis=1) / np.maximum(n_ok, 1)[:, None]
        return ybar, n_ok > 0

    def _evaluate_into_archive(self, x: np.ndarray) -> int:
        y, ok = self._evaluate(x)
        self.archive.add(x[ok], y[ok])
        return len(x) * self.config.repeats

    @property
    def parameterisation(self) -> str:
        """Return the name of the model's policy family ('' if it gives none)."""
        return str(getattr(self.model, 'parameterisation', ''))

    def close(self) -> None:
        """Release the model's resources (worker processes, simulators), if it has any."""
        close = getattr(self.model, 'close', None)
        if close is not None:
            close()

    def counters(self) -> dict:
        """Rollout counters, for benchmarks and status."""
        return {'rollouts_run': self.rollouts_run,
                'rollouts_saved_by_archive': self.rollouts_saved_by_archive,
                'rollouts_dropped': self.rollouts_dropped,
                'rollouts_validated': self.rollouts_validated, 'searches': self.searches,
                'archive_size': len(self.archive)}
