"""The loop of PF (the paper's Algorithm 1) as a class driven one event at a time.

    propose()            -> Candidate       the next policy to demonstrate
    on_demonstration()   -> Query | None    its features; a query against the best so far
    on_answer()          -> Candidate       the person's answer; the next candidate
    recommend()          -> policy          optimal for the posterior-mean utility

A node wraps it; nothing here knows about middleware, files or clocks. Every input is checked
before anything changes, and bad input raises a PFInputError subclass naming the problem.
"""
from dataclasses import dataclass, field
from typing import Any, Dict, List, Optional, Sequence

import numpy as np

from pf_ros.posterior import DEFAULT_COMPETENCE_GRID, Posterior
from pf_ros.prior import check_scales, diffusion_bases
from pf_ros.query import LinearOptimiser, select_query

#: Answers a person can give to "is the new demonstration better than the best so far?".
ANSWERS = ('new', 'best', 'tie', 'skip')


class PFInputError(ValueError):
    """Input the learner refuses; the archive is unchanged. `code` names the kind."""

    code = 'invalid_input'


class InvalidFeatures(PFInputError):
    code = 'invalid_features'


class DimensionMismatch(PFInputError):
    code = 'wrong_dimension'


class UnknownPolicy(PFInputError):
    code = 'unknown_policy'


class UnknownQuery(PFInputError):
    code = 'unknown_query'


class StaleQuery(PFInputError):
    code = 'stale_query'


class DuplicateAnswer(PFInputError):
    code = 'duplicate_answer'


class InvalidAnswer(PFInputError):
    code = 'invalid_answer'


class OutOfOrder(PFInputError):
    code = 'out_of_order'


@dataclass(frozen=True)
class Candidate:
    """A policy the learner wants demonstrated."""

    policy_id: int
    policy: Any
    expected: Optional[np.ndarray] = None  # E[Phi(policy)] under the learner's model


@dataclass(frozen=True)
class Query:
    """"Is demonstration new_policy_id better than best_policy_id?"."""

    query_id: int
    new_policy_id: int
    best_policy_id: int


@dataclass
class AnswerRecord:
    """One answered query, as the archive keeps it."""

    query_id: int
    new_policy_id: int
    best_policy_id: int
    answer: str


@dataclass
class PFConfig:
    """Learner parameters (documented in config/*.yaml and the README).

    The defaults are this suite's: a heavy-tailed prior made smooth over the state graph when
    the optimiser has one (scales 0, 4, 16, learned), and 3 restarts. PAPER_CONFIG is the
    paper's set-up (uniform prior on the sphere, no smoothing, 10 restarts).
    """

    competence: Optional[float] = 0.25
    competence_grid: Sequence[float] = DEFAULT_COMPETENCE_GRID
    n_samples: int = 2000
    mcmc_steps: int = 20
    lapse: float = 0.01
    restarts: int = 3
    max_steps: int = 10
    prior: str = 'heavy_tailed'
    smoothness: Sequence[float] = (0.0, 4.0, 16.0)

    def __post_init__(self):
        check_scales(self.smoothness)


PAPER_CONFIG = PFConfig(prior='sphere', restarts=10, smoothness=())


@dataclass
class Archive:
    """Everything shown and answered: the policies, their demonstrations and the answers."""

    policies: Dict[int, Any] = field(default_factory=dict)
    features: Dict[int, np.ndarray] = field(default_factory=dict)
    expected: Dict[int, np.ndarray] = field(default_factory=dict)
    answers: List[AnswerRecord] = field(default_factory=list)


class PFLoop:
    """Programming by Feedback, one event at a time."""

    def __init__(self, optimiser: LinearOptimiser, config: Optional[PFConfig] = None,
                 rng: Optional[np.random.Generator] = None):
        self.optimiser = optimiser
        self.config = config or PFConfig()
        self.rng = rng if rng is not None else np.random.default_rng()
        self.dim = int(optimiser.dim)
        c = self.config
        bases = None
        graph = getattr(optimiser, 'feature_graph', None)
        if any(c.smoothness) and graph is not None:
            bases = diffusion_bases(graph(), c.smoothness)
        self.posterior = Posterior(self.dim, self.rng, n_samples=c.n_samples,
                                   competence=c.competence, competence_grid=c.competence_grid,
                                   lapse=c.lapse, mcmc_steps=c.mcmc_steps, prior=c.prior,
                                   bases=bases)
        self.archive = Archive()
        self.best_policy_id: Optional[int] = None
        self.pending: Optional[Candidate] = None
        self.open_query: Optional[Query] = None
        self._next_policy_id = 0
        self._next_query_id = 1

    # -- events --------------------------------------------------------------------------
    def propose(self) -> Candidate:
        """The next candidate: the pending one if any, else a new one chosen by EUS_NL."""
        if self.pending is not None:
            return self.pending
        if self.open_query is not None:
            raise OutOfOrder(f'query {self.open_query.query_id} awaits an answer')
        if self.best_policy_id is None:  # x_0: optimal for a w drawn from the prior
            policies, ybar = self.optimiser.optimise(self.posterior.draw(1))
            policy, ybar = policies[0], ybar[0]
        else:
            exclude = [self.archive.expected[self.best_policy_id]]
            choice = select_query(self.posterior, self.best_features, self.optimiser,
                                  self.config.restarts, self.config.max_steps, exclude)
            policy, ybar = choice.policy, choice.ybar
        self.pending = Candidate(self._next_policy_id, policy, np.asarray(ybar, dtype=float))
        self._next_policy_id += 1
        return self.pending

    def on_demonstration(self, policy_id: int, features: Sequence[float]) -> Optional[Query]:
        """Record the demonstration of the pending candidate; return the query to ask, if any."""
        if self.pending is None or policy_id != self.pending.policy_id:
            expected = None if self.pending is None else self.pending.policy_id
            raise UnknownPolicy(f'demonstration of policy {policy_id!r}, expected {expected!r}')
        y = self.check_features(features)
        pid = self.pending.policy_id
        self.archive.policies[pid] = self.pending.policy
        self.archive.features[pid] = y
        self.archive.expected[pid] = y if self.pending.expected is None else self.pending.expected
        self.pending = None
        if self.best_policy_id is None:
            self.best_policy_id = pid
            return None
        self.open_query = Query(self._next_query_id, pid, self.best_policy_id)
        self._next_query_id += 1
        return self.open_query

    def on_answer(self, query_id: int, answer: str) -> Candidate:
        """Learn from the answer to the open query and return the next candidate.

        'new' / 'best' condition the posterior on that demonstration winning; 'tie' and
        'skip' are archived without moving the belief or the best so far.
        """
        self._record_answer(query_id, answer)
        return self.propose()

    def recommend(self) -> Any:
        """The policy optimal for the posterior-mean utility (the paper's final output)."""
        policies, _ = self.optimiser.optimise(self.posterior.mean()[None, :])
        return policies[0]

    # -- state ---------------------------------------------------------------------------
    @property
    def best_features(self) -> np.ndarray:
        """Features y* of the best demonstration so far."""
        return self.archive.features[self.best_policy_id]

    @property
    def n_answers(self) -> int:
        """Number of answered queries."""
        return len(self.archive.answers)

    def check_features(self, features: Sequence[float]) -> np.ndarray:
        """Features as a finite float vector of the learner's dimension, or a PFInputError."""
        try:
            y = np.asarray(features, dtype=float)
        except (TypeError, ValueError) as exc:
            raise InvalidFeatures(f'features are not numbers: {exc}') from None
        if y.ndim != 1 or y.shape[0] != self.dim:
            raise DimensionMismatch(f'features have shape {y.shape}, expected ({self.dim},)')
        if not np.all(np.isfinite(y)):
            raise InvalidFeatures('features contain NaN or infinite values')
        return y

    def check_answer(self, query_id: int, answer: str) -> Query:
        """The open query an answer refers to, or a PFInputError saying why it is refused."""
        if answer not in ANSWERS:
            raise InvalidAnswer(f'answer {answer!r} is not one of {ANSWERS}')
        if any(a.query_id == query_id for a in self.archive.answers):
            raise DuplicateAnswer(f'query {query_id} was already answered')
        if self.open_query is None or query_id != self.open_query.query_id:
            if isinstance(query_id, int) and 0 < query_id < self._next_query_id:
                raise StaleQuery(f'query {query_id} is no longer open')
            raise UnknownQuery(f'no query {query_id!r} was asked')
        return self.open_query

    def _record_answer(self, query_id: int, answer: str) -> None:
        query = self.check_answer(query_id, answer)
        y_new = self.archive.features[query.new_policy_id]
        y_best = self.archive.features[query.best_policy_id]
        if answer == 'new':
            self.posterior.observe(y_new - y_best)
            self.best_policy_id = query.new_policy_id
        elif answer == 'best':
            self.posterior.observe(y_best - y_new)
        self.archive.answers.append(AnswerRecord(query.query_id, query.new_policy_id,
                                                 query.best_policy_id, answer))
        self.open_query = None

    def restore(self, policies: Dict[int, Any], features: Dict[int, Sequence[float]],
                answers: Sequence[AnswerRecord],
                expected: Optional[Dict[int, Sequence[float]]] = None) -> None:
        """Rebuild the learner from a stored archive (a restarted session resumes here).

        `expected` holds each policy's model-expected features (Candidate.expected); where it
        is missing the observed features stand in. Checked in full before anything changes.
        A demonstration without an answer is kept as the open query if it is the last shown.
        """
        feats = {int(k): self.check_features(v) for k, v in features.items()}
        expect = {k: self.check_features((expected or {}).get(k, feats[k])) for k in feats}
        if set(feats) != set(policies):
            raise PFInputError('archive policies and features name different ids')
        for rec in answers:
            if rec.answer not in ANSWERS or {rec.new_policy_id, rec.best_policy_id} - set(feats):
                raise PFInputError(f'archive answer {rec!r} does not fit the archive')
        diffs, best = [], min(feats) if feats else None
        for rec in answers:
            if rec.answer == 'new':
                diffs.append(feats[rec.new_policy_id] - feats[rec.best_policy_id])
                best = rec.new_policy_id
            elif rec.answer == 'best':
                diffs.append(feats[rec.best_policy_id] - feats[rec.new_policy_id])
        self.archive = Archive(dict(policies), feats, expect, list(answers))
        self.posterior.rebuild(np.array(diffs).reshape(-1, self.dim))
        self.best_policy_id = best
        self.pending = None
        self._next_policy_id = max(feats) + 1 if feats else 0
        self._next_query_id = max((a.query_id for a in answers), default=0) + 1
        answered = {a.new_policy_id for a in answers}
        last = max(feats) if feats else None
        self.open_query = None
        if last is not None and last != best and last not in answered:
            self.open_query = Query(self._next_query_id, last, best)
            self._next_query_id += 1
