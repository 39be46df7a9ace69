"""
The loop of PF (the paper's Algorithm 1) as a class driven one event at a time.

    propose()            -> Proposal        the next policy to demonstrate
    on_demonstration()   -> Query | None    its features; a query against the best so far
    on_answer()          -> Proposal        the person's answer; the next candidate
    recommend()          -> policy          optimal for the posterior-mean utility
    restore()                               resume from a stored archive

A node wraps it; nothing here knows about middleware, files or clocks. Every input is checked
once, before anything changes, and bad input raises a PFInputError subclass naming the
problem. Persistence hooks in through one journal callback, called after validation and
before mutation with the record of each event (what a session store keeps).
"""
from dataclasses import dataclass, field
from typing import Any, Callable, Dict, Iterable, List, Optional, Sequence
import zlib

import numpy as np

from pf_msgs_py.schemas import Query, WINNERS
from pf_ros.optimiser import LinearOptimiser, optimise
from pf_ros.posterior import DEFAULT_COMPETENCE_GRID, Posterior
from pf_ros.prior import (AUTO, check_scales, diffusion_bases, goal_utilities, prior_components,
                          reach_weighted_bases, resolve_prior)
from pf_ros.query import AUTO_SELECTION, check_selection, select_query, unheld_goals

#: Answers a person can give to "is the new demonstration better than the best so far?".
ANSWERS = WINNERS


class PFInputError(ValueError):
    """Input the learner refuses; the archive is unchanged. `code` names the kind."""

    code = 'invalid_input'


def check_answers(answers: Sequence['AnswerRecord'], policy_ids: Iterable[int]) -> None:
    """Raise PFInputError unless every answer is a word PF takes about archived policies."""
    known = set(policy_ids)
    for rec in answers:
        if rec.answer not in ANSWERS or {rec.new_policy_id, rec.best_policy_id} - known:
            raise PFInputError(f'archive answer {rec!r} does not fit the archive')


class InvalidFeatures(PFInputError):
    code = 'invalid_features'


class DimensionMismatch(PFInputError):
    code = 'wrong_dimension'


class UnknownPolicy(PFInputError):
    code = 'unknown_policy'


class StalePolicy(PFInputError):
    code = 'stale_policy'


class InvalidTransitions(PFInputError):
    code = 'invalid_transitions'


class UnknownQuery(PFInputError):
    code = 'unknown_query'


class StaleQuery(PFInputError):
    code = 'stale_query'


class DuplicateAnswer(PFInputError):
    code = 'duplicate_answer'


class InvalidAnswer(PFInputError):
    code = 'invalid_answer'


class NothingToUndo(PFInputError):
    code = 'cannot_undo'


class OutOfOrder(PFInputError):
    code = 'out_of_order'


@dataclass(frozen=True)
class Proposal:
    """A policy the learner wants demonstrated, with its model-expected features."""

    policy_id: int
    policy: Any
    expected: Optional[np.ndarray] = None  # E[Phi(policy)] under the learner's model


def compact(a: Any, dtypes: Sequence[type] = (np.int8, np.int16, np.int32)) -> Any:
    """
    Return an integer array in the smallest of ``dtypes`` that holds its values.

    The archive keeps one policy table (and the moves) per demonstration, for the whole
    session: at 2,000 answers int64 tables alone are over 100 MB.
    """
    arr = np.asarray(a)
    if arr.dtype.kind not in 'iu' or arr.size == 0:
        return a
    low, high = int(arr.min()), int(arr.max())
    for dtype in dtypes:
        info = np.iinfo(dtype)
        if info.min <= low and high <= info.max:
            return arr.astype(dtype)
    return arr


class PackedTable:
    """
    An integer table kept zlib-compressed, in its smallest integer type.

    What the archive keeps of each demonstration's policy table and moves: a few hundred
    bytes where an int64 table of 300 steps takes 60 KB, so memory stays flat over a long
    session. ``np.asarray(table)`` gives the array back.
    """

    __slots__ = ('_data', 'dtype', 'shape')

    def __init__(self, table: Any):
        arr = np.ascontiguousarray(compact(np.asarray(table)))
        self.dtype, self.shape = arr.dtype, arr.shape
        self._data = zlib.compress(arr.tobytes(), 1)

    def __array__(self, dtype: Any = None, copy: Any = None) -> np.ndarray:
        arr = np.frombuffer(zlib.decompress(self._data), dtype=self.dtype).reshape(self.shape)
        return arr.astype(dtype if dtype is not None else arr.dtype)

    def __len__(self) -> int:
        return int(self.shape[0]) if self.shape else 0

    def __eq__(self, other: Any) -> bool:
        return np.array_equal(np.asarray(self), np.asarray(other))

    __hash__ = None  # type: ignore[assignment]

    def tolist(self) -> list:
        """Return the table as nested lists."""
        return np.asarray(self).tolist()


@dataclass(frozen=True)
class DemoRecord:
    """One demonstration, as the archive (and the session store) keeps it."""

    policy_id: int
    policy: Any
    features: np.ndarray
    expected: np.ndarray
    transitions: np.ndarray = field(default_factory=lambda: np.zeros((0, 3), dtype=int))


@dataclass(frozen=True)
class AnswerRecord:
    """One answered query, as the archive keeps it."""

    query_id: int
    new_policy_id: int
    best_policy_id: int
    answer: str


@dataclass(frozen=True)
class Belief:
    """
    The learner's belief after `n_answers` answers and its random state.

    What a restarted learner needs to go on exactly as if it had never stopped.
    """

    n_answers: int
    posterior: Dict[str, np.ndarray]
    best_policy_id: Optional[int]
    rng_state: Dict[str, Any]


#: journal(kind, record) with kind 'proposal' (Proposal), 'demonstration' (DemoRecord),
#: 'answer' or 'undo' (AnswerRecord): called after an event is validated and before anything
#: changes, so a journal that raises (a full disk, a duplicate in the store) leaves the loop as
#: it was. After an answer or an undo has changed the belief, journal('belief', Belief) lets a
#: store keep it, so a restart need not refit it; a proposal has consumed random draws, so a
#: store keeps the belief (its random state) with it too (Proposal record + PFLoop.belief()).
Journal = Callable[[str, Any], None]


@dataclass
class PFConfig:
    """
    Learner parameters (documented in config/*.yaml and the README).

    The defaults are this suite's: a prior heavy-tailed upward (`skewed`) where the features
    are shares of time, else heavy-tailed both ways (`auto`), made smooth over the
    state graph when the optimiser has one (scales 0, 4, 16, learned), centred where the
    features are shares of time, with far states' weights scaled up where the horizon is too
    short to stay there long (`reach_weighted`), 3 restarts, a model that learns from every
    demonstration's moves, each move's slip rate shrunk toward its action's elsewhere, and
    queries chosen by information-directed selection where the optimiser is exact, among the
    PF sequences' points and the optimal policies of 32 more posterior draws that may beat the
    best so far (`draws`), else by EUS_NL (`auto`). PAPER_CONFIG is the paper's set-up
    (uniform prior on the sphere, no smoothing, centring or reach weighting, 10 restarts, a
    maximum-likelihood model from the random triplets only, EUS_NL).
    """

    competence: Optional[float] = 0.25
    competence_grid: Sequence[float] = DEFAULT_COMPETENCE_GRID
    n_samples: int = 2000
    mcmc_steps: int = 20
    mcmc_budget: float = 1.5e7
    lapse: float = 0.01
    restarts: int = 3
    max_steps: int = 10
    pool: int = 0
    draws: int = 32
    learn_moves: bool = True
    pool_slips: bool = True
    prior: str = AUTO
    smoothness: Sequence[float] = (0.0, 4.0, 16.0)
    centred: bool = True
    goals: float = 0.0
    selection: str = AUTO_SELECTION
    reach_weighted: bool = True
    plateau_goals: int = 0

    def __post_init__(self):
        check_scales(self.smoothness)
        check_selection(self.selection)
        for name, least in (('draws', 0), ('plateau_goals', 0), ('pool', 0), ('restarts', 1),
                            ('max_steps', 1), ('n_samples', 2), ('mcmc_steps', 0)):
            value = getattr(self, name)
            if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, np.integer)) \
                    or value < least:
                raise ValueError(f'{name} must be an integer >= {least}, got {value!r}')
        if isinstance(self.goals, bool) or not 0.0 <= self.goals < 1.0:
            raise ValueError(f'goals must lie in [0, 1), got {self.goals!r}')
        prior_components(resolve_prior(self.prior, True))  # ValueError when unknown


PAPER_CONFIG = PFConfig(prior='sphere', restarts=10, smoothness=(), learn_moves=False,
                        pool_slips=False, centred=False, selection='eus_nl',
                        reach_weighted=False, draws=0)


@dataclass
class Archive:
    """Everything shown and answered: the demonstrations by policy id, and the answers."""

    demos: Dict[int, DemoRecord] = field(default_factory=dict)
    answers: List[AnswerRecord] = field(default_factory=list)

    def features(self, policy_id: int) -> np.ndarray:
        """Observed features of a demonstrated policy."""
        return self.demos[policy_id].features

    def stood(self, best_policy_id: Optional[int]) -> int:
        """Return how many of the latest answers kept best_policy_id the best so far."""
        n = 0
        for a in reversed(self.answers):
            if a.best_policy_id != best_policy_id or a.answer == 'new':
                break
            n += 1
        return n

    def held(self) -> np.ndarray:
        """Return the largest observed share of each feature over the demonstrations."""
        return np.max([d.features for d in self.demos.values()], axis=0)


class PFLoop:
    """Programming by Feedback, one event at a time."""

    def __init__(self, optimiser: LinearOptimiser, config: Optional[PFConfig] = None,
                 rng: Optional[np.random.Generator] = None, journal: Optional[Journal] = None,
                 posterior: Optional[Posterior] = None):
        """
        Start a session on `optimiser`'s world.

        posterior: a belief to start from in place of the one config describes (a benchmark's
        bound: Posterior.over the family the hidden utility was drawn from).
        """
        self.optimiser = optimiser
        self.config = config or PFConfig()
        if hasattr(optimiser, 'pool_slips'):  # a tabular model: how it estimates its moves
            optimiser.pool_slips = self.config.pool_slips
        self.rng = rng if rng is not None else np.random.default_rng()
        self.journal = journal
        self.dim = int(optimiser.dim)
        if posterior is not None and posterior.dim != self.dim:
            raise DimensionMismatch(f'the posterior is over {posterior.dim} features, the '
                                    f'optimiser has {self.dim}')
        self.posterior = self._configured_posterior() if posterior is None else posterior
        self.archive = Archive()
        self.best_policy_id: Optional[int] = None
        self.pending: Optional[Proposal] = None
        self.open_query: Optional[Query] = None
        self._next_policy_id = 0
        self._next_query_id = 1
        self._before_answer: Optional[tuple] = None  # (query id, posterior state, best id)

    def _configured_posterior(self) -> Posterior:
        """Return the belief the config describes: its prior, smooth over the state graph."""
        c = self.config
        feature_graph = getattr(self.optimiser, 'feature_graph', None)
        graph = None if feature_graph is None else feature_graph()
        bases = None
        if any(c.smoothness) and graph is not None:
            bases = diffusion_bases(graph, c.smoothness)
        time_shares = bool(getattr(self.optimiser, 'time_shares', False))
        shares = getattr(self.optimiser, 'horizon_shares', None)
        if c.reach_weighted and time_shares and shares is not None:
            bases = reach_weighted_bases(shares(), bases)
        atoms = None
        if c.goals > 0 and time_shares and graph is not None:
            atoms = goal_utilities(graph)
        return Posterior(self.dim, self.rng, n_samples=c.n_samples, competence=c.competence,
                         competence_grid=c.competence_grid, lapse=c.lapse,
                         mcmc_steps=c.mcmc_steps, mcmc_budget=c.mcmc_budget,
                         prior=resolve_prior(c.prior, time_shares), bases=bases,
                         centred=c.centred and time_shares, atoms=atoms, atom_share=c.goals)

    def _expected(self, demo: DemoRecord) -> np.ndarray:
        """
        Return a demonstrated policy's expected features under the optimiser's current model.

        (It may have learned since the policy was proposed.)
        """
        expected = getattr(self.optimiser, 'expected_features', None)
        return demo.expected if expected is None else np.asarray(expected(np.asarray(demo.policy)))

    def _log(self, kind: str, record: Any) -> None:
        if self.journal is not None:
            self.journal(kind, record)

    # -- events --------------------------------------------------------------------------
    def propose(self) -> Proposal:
        """Return the next candidate: the pending one if any, else a new one (select_query)."""
        if self.pending is not None:
            return self.pending
        if self.open_query is not None:
            raise OutOfOrder(f'query {self.open_query.query_id} awaits an answer')
        if self.best_policy_id is None:  # x_0: optimal for a w drawn from the prior
            policies, ybar = optimise(self.optimiser, self.posterior.draw(1))
            policy, ybar = policies[0], ybar[0]
        else:
            exclude = [self._expected(self.archive.demos[self.best_policy_id])]
            extra = None
            if (self.config.plateau_goals and getattr(self.optimiser, 'time_shares', False)
                    and self.archive.stood(self.best_policy_id) >= self.config.plateau_goals):
                shares = getattr(self.optimiser, 'horizon_shares', None)
                extra = unheld_goals(self.optimiser, self.archive.held(),
                                     None if shares is None else shares())
            choice = select_query(self.posterior, self.best_features, self.optimiser,
                                  self.config.restarts, self.config.max_steps, exclude,
                                  self.config.pool, self.config.selection,
                                  self.config.draws, extra)
            policy, ybar = choice.policy, choice.ybar
        proposal = Proposal(self._next_policy_id, policy, np.asarray(ybar, dtype=float))
        self._log('proposal', proposal)
        self.pending = proposal
        self._next_policy_id += 1
        return proposal

    def on_demonstration(self, policy_id: int, features: Sequence[float],
                         transitions: Optional[Sequence[Sequence[int]]] = None
                         ) -> Optional[Query]:
        """
        Record the demonstration of the pending candidate; return the query to ask, if any.

        `transitions`: the (s, a, s') moves the run made, which refine the optimiser's model
        when it learns one (optimiser.observe_transitions).
        """
        record = self.check_demonstration(policy_id, features, transitions)
        self._log('demonstration', record)
        self._apply_demonstration(record)
        if self.best_policy_id is None:
            self.best_policy_id = record.policy_id
            return None
        self.open_query = Query(self._next_query_id, record.policy_id, self.best_policy_id,
                                iteration=self.n_answers)
        self._next_query_id += 1
        return self.open_query

    def on_answer(self, query_id: int, answer: str) -> Proposal:
        """
        Learn from the answer to the open query and return the next candidate.

        'new' / 'best' condition the posterior on that demonstration winning, 'tie' on the two
        being worth about the same (_answer_gaps); 'tie' and 'skip' leave the best so far, and
        'skip' is archived without moving the belief. The answer is taken (journaled, learned)
        before the next candidate is proposed: should the optimiser fail proposing it, the
        answer stands, no query is open and propose() may be called again.
        """
        query = self.check_answer(query_id, answer)
        record = AnswerRecord(query.query_id, query.new_policy_id, query.best_policy_id, answer)
        self._log('answer', record)
        self._before_answer = (record.query_id, self.posterior.state(), self.best_policy_id)
        self._apply_answer(record)
        self.open_query = None
        self._log('belief', self.belief())
        return self.propose()

    def belief(self) -> Belief:
        """Return the current belief and random state (see Belief)."""
        return Belief(self.n_answers, self.posterior.state(), self.best_policy_id,
                      self.rng.bit_generator.state)

    def undo(self, query_id: int) -> Query:
        """
        Retract the last answer (it must be to query_id) and ask that query again.

        The belief and the best so far return to what they were before that answer (exactly
        for the answer just given, else by refitting the belief to the remaining answers);
        demonstrations shown since stay in the archive, and the candidate or query that
        followed the answer is withdrawn.
        """
        if not self.archive.answers:
            raise NothingToUndo('no answer to undo')
        last = self.archive.answers[-1]
        if query_id != last.query_id:
            raise NothingToUndo(f'only the last answer (query {last.query_id}) can be undone, '
                                f'not query {query_id!r}')
        self._log('undo', last)
        self.archive.answers.pop()
        if self._before_answer is not None and self._before_answer[0] == last.query_id:
            _, state, best = self._before_answer
            self.posterior.set_state(state, self._gaps(self.archive.answers))
            self.best_policy_id = best
        else:
            self._refit()
        self._before_answer = None
        self.pending = None
        self.open_query = Query(last.query_id, last.new_policy_id, last.best_policy_id,
                                iteration=self.n_answers)
        self._log('belief', self.belief())
        return self.open_query

    def _gaps(self, answers: Sequence[AnswerRecord]) -> np.ndarray:
        """Return the posterior's archive: every answer's gaps (_answer_gaps), in order."""
        gaps = [g for r in answers for g in self._answer_gaps(r)]
        return np.array(gaps).reshape(-1, self.dim)

    def _best_after(self, answers: Sequence[AnswerRecord]) -> Optional[int]:
        """Return the best policy so far after ``answers`` (the first demonstration before)."""
        best = min(self.archive.demos) if self.archive.demos else None
        for rec in answers:
            if rec.answer == 'new':
                best = rec.new_policy_id
        return best

    def _refit(self, belief: Optional[Belief] = None) -> None:
        """
        Restore the belief and best so far from the archive's answers.

        From the stored belief when it is of these answers or of their first ones (exact, and
        fast: only the answers after it are observed again, with its random state, as they
        were); else refitted from the prior.
        """
        self.best_policy_id = self._best_after(self.archive.answers)
        if belief is not None and belief.n_answers <= self.n_answers:
            done = self.archive.answers[:belief.n_answers]
            # (a belief taken before the first demonstration has no best yet)
            if belief.best_policy_id in (self._best_after(done),
                                         None if belief.n_answers == 0 else -1):
                try:
                    self.posterior.set_state(belief.posterior, self._gaps(done))
                    self.rng.bit_generator.state = belief.rng_state
                except (ValueError, TypeError, KeyError):
                    pass  # a belief of another configuration or an older version: refit
                else:
                    for gap in self._gaps(self.archive.answers[belief.n_answers:]):
                        self.posterior.observe(gap)
                    return
        self.posterior.rebuild(self._gaps(self.archive.answers))

    def recommend(self) -> Any:
        """Return the policy optimal for the posterior-mean utility (the paper's final output)."""
        policies, _ = optimise(self.optimiser, self.posterior.mean()[None, :])
        return policies[0]

    # -- state ---------------------------------------------------------------------------
    @property
    def best_features(self) -> np.ndarray:
        """Features y* of the best demonstration so far."""
        return self.archive.features(self.best_policy_id)

    @property
    def n_answers(self) -> int:
        """Return the number of answered queries."""
        return len(self.archive.answers)

    def check_features(self, features: Sequence[float]) -> np.ndarray:
        """Features as a finite float vector of the learner's dimension, or a PFInputError."""
        if np.iscomplexobj(features):  # numpy would drop the imaginary part with a warning
            raise InvalidFeatures('features are complex numbers')
        try:
            y = np.asarray(features, dtype=float)
        except (TypeError, ValueError) as exc:
            raise InvalidFeatures(f'features are not numbers: {exc}') from None
        if y.ndim != 1 or y.shape[0] != self.dim:
            raise DimensionMismatch(f'features have shape {y.shape}, expected ({self.dim},)')
        if not np.all(np.isfinite(y)):
            raise InvalidFeatures('features contain NaN or infinite values')
        return y

    def _check_transitions(self, transitions: Optional[Sequence[Sequence[int]]]) -> np.ndarray:
        if transitions is None or len(transitions) == 0:
            return np.zeros((0, 3), dtype=int)
        check = getattr(self.optimiser, 'check_transitions', None)
        if check is None:
            raise InvalidTransitions("this world's optimiser learns no transition model")
        try:
            check(transitions)
        except (TypeError, ValueError) as exc:
            raise InvalidTransitions(f'transitions refused: {exc}') from None
        return np.asarray(transitions, dtype=int).reshape(-1, 3)

    def check_demonstration(self, policy_id: int, features: Sequence[float],
                            transitions: Optional[Sequence[Sequence[int]]] = None
                            ) -> DemoRecord:
        """
        Return the archive record of a demonstration of the pending candidate.

        Otherwise raise a PFInputError saying why it is refused (nothing changes).
        """
        if self.pending is None or policy_id != self.pending.policy_id:
            expected = None if self.pending is None else self.pending.policy_id
            error = StalePolicy if policy_id in self.archive.demos else UnknownPolicy
            raise error(f'demonstration of policy {policy_id!r}, expected {expected!r}')
        y = self.check_features(features)
        moves = self._check_transitions(transitions)
        p = self.pending
        return DemoRecord(p.policy_id, PackedTable(p.policy), y,
                          y if p.expected is None else p.expected, PackedTable(moves))

    def check_answer(self, query_id: int, answer: str) -> Query:
        """
        Return the open query an answer refers to.

        Otherwise raise a PFInputError saying why it is refused.
        """
        if answer not in ANSWERS:
            raise InvalidAnswer(f'answer {answer!r} is not one of {ANSWERS}')
        if any(a.query_id == query_id for a in self.archive.answers):
            raise DuplicateAnswer(f'query {query_id} was already answered')
        if self.open_query is None or query_id != self.open_query.query_id:
            if isinstance(query_id, int) and 0 < query_id < self._next_query_id:
                raise StaleQuery(f'query {query_id} is no longer open')
            raise UnknownQuery(f'no query {query_id!r} was asked')
        return self.open_query

    def _apply_demonstration(self, record: DemoRecord) -> None:
        self.archive.demos[record.policy_id] = record
        if len(record.transitions) and self.config.learn_moves:
            self.optimiser.observe_transitions(record.transitions)
        self.pending = None

    def _answer_gaps(self, record: AnswerRecord) -> List[np.ndarray]:
        """
        Return what an answer tells the posterior, as winner-minus-loser feature gaps.

        One gap for 'new' or 'best'; for a 'tie' both, as if each demonstration had beaten
        the other once (a likelihood P(z) P(-z), highest where the two are worth the same:
        the person could not tell them apart); none for a 'skip'.
        """
        y_new = self.archive.features(record.new_policy_id)
        y_best = self.archive.features(record.best_policy_id)
        return {'new': [y_new - y_best], 'best': [y_best - y_new],
                'tie': [y_new - y_best, y_best - y_new]}.get(record.answer, [])

    def _apply_answer(self, record: AnswerRecord) -> None:
        for gap in self._answer_gaps(record):
            self.posterior.observe(gap)
        if record.answer == 'new':
            self.best_policy_id = record.new_policy_id
        self.archive.answers.append(record)

    def restore(self, demos: Sequence[DemoRecord], answers: Sequence[AnswerRecord],
                pending: Optional[Proposal] = None, reopened: Optional[Query] = None,
                belief: Optional[Belief] = None, next_policy_id: int = 0) -> None:
        """
        Rebuild the learner from a stored archive (a restarted session resumes here).

        Checked in full before anything changes (PFInputError otherwise). `reopened`: a query
        whose answer was undone and not yet given again, which is asked again. Otherwise a
        demonstration without an answer is kept as the open query if it is the last shown,
        and a pending proposal (sent, not yet demonstrated) stays pending, so it is re-sent.
        `belief`: the last stored belief; when it is of these answers the learner goes on
        exactly as it would have (same samples, same random state), else it refits.
        `next_policy_id`: the least id not yet proposed (a withdrawn candidate's id is never
        given again: a run of it may still be out there under that id).
        """
        records = {}
        for d in sorted(demos, key=lambda r: r.policy_id):
            y = self.check_features(d.features)
            records[int(d.policy_id)] = DemoRecord(
                int(d.policy_id), PackedTable(d.policy), y, self.check_features(d.expected),
                PackedTable(self._check_transitions(d.transitions)))
        check_answers(answers, records)
        if reopened is not None and (
                {reopened.new_policy_id, reopened.best_policy_id} - set(records)
                or any(a.query_id == reopened.query_id for a in answers)):
            reopened = None  # answered again since, or not of this archive
        if pending is not None and pending.policy_id in records:
            pending = None  # demonstrated after it was stored as pending
        self.archive = Archive(records, list(answers))
        for rec in records.values():
            if len(rec.transitions) and self.config.learn_moves:
                self.optimiser.observe_transitions(rec.transitions)
        self._refit(belief)
        self._before_answer = None
        self.pending = None
        self._next_policy_id = max(records) + 1 if records else 0
        self._next_query_id = max([a.query_id for a in answers]
                                  + [reopened.query_id if reopened else 0]) + 1
        answered = {a.new_policy_id for a in answers}
        last = max(records) if records else None
        self.open_query = None
        if reopened is not None:
            self.open_query = Query(reopened.query_id, reopened.new_policy_id,
                                    reopened.best_policy_id, iteration=self.n_answers)
        elif last is not None and last != self.best_policy_id and last not in answered:
            self.open_query = Query(self._next_query_id, last, self.best_policy_id,
                                    iteration=self.n_answers)
            self._next_query_id += 1
        elif pending is not None and pending.policy_id >= self._next_policy_id:
            self.pending = pending
            self._next_policy_id = pending.policy_id + 1
        self._next_policy_id = max(self._next_policy_id, int(next_policy_id))
