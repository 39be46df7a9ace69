"""The learner node's core: PFLoop + the session store + status, over message dataclasses.

Functional core of the ``learner`` node: every handler takes a decoded message and returns the
messages to publish as ``(topic key, message)`` pairs; no middleware here. Bad input of any
kind (undecodable text, wrong task, wrong dimension, NaN, unknown/stale query, duplicate
answer) is refused with a reason, counted in :class:`Status` and changes nothing.

Flow: the executor's ``Transitions`` (world description + random triplets) builds the
optimiser; then candidate -> demonstration -> query -> preference -> candidate ... Each
demonstration and each answer is committed to the store before anything is published.
"""
from dataclasses import dataclass, field
import sqlite3
from typing import Any, List, Optional, Tuple
import uuid

import numpy as np

from pf_msgs_py import (
    BestPolicy, Candidate, Command, Demonstration, Preference, Query, Status, Transitions,
)
from pf_ros.loop import AnswerRecord, Candidate as LoopCandidate, PFConfig, PFInputError, PFLoop
from pf_ros.mdp import estimate_transitions, TabularOptimiser
from pf_ros.rejections import RejectionCounter
from pf_ros.runtime.params import load_params_file
from pf_ros.runtime.port import coerce
from pf_ros.session_store import SessionStore

Out = List[Tuple[str, Any]]


_PF = PFConfig()


@dataclass
class LearnerConfig:
    """Learner parameters (the node's ROS parameters); documented in config/*.yaml.

    The algorithm's defaults are PFConfig's; only the node's own parameters are new here.
    """

    task: str = 'gridworld'
    competence: float = _PF.competence  # M_A; <= 0 means: learn it over competence_grid
    competence_grid: Tuple[float, ...] = tuple(_PF.competence_grid)
    prior: str = _PF.prior
    smoothness: List[float] = field(default_factory=lambda: list(_PF.smoothness))
    n_samples: int = _PF.n_samples
    mcmc_steps: int = _PF.mcmc_steps
    lapse: float = _PF.lapse
    restarts: int = _PF.restarts
    max_steps: int = _PF.max_steps
    seed: int = 0
    session_dir: str = ''

    def __post_init__(self):
        self.pf_config()  # a bad value stops the node at start-up, with its reason

    @classmethod
    def from_params_file(cls, path: str) -> 'LearnerConfig':
        """The learner section of a ROS 2 parameter file, typed as the node would read it."""
        given = load_params_file(path, 'learner')
        defaults = cls()
        return cls(**{name: coerce(given[name], getattr(defaults, name), name)
                      for name in vars(defaults) if name in given})

    def pf_config(self) -> PFConfig:
        """The algorithm's configuration."""
        return PFConfig(competence=self.competence if self.competence > 0 else None,
                        competence_grid=tuple(self.competence_grid), n_samples=self.n_samples,
                        mcmc_steps=self.mcmc_steps, lapse=self.lapse, restarts=self.restarts,
                        max_steps=self.max_steps, prior=self.prior,
                        smoothness=tuple(self.smoothness))


class LearnerCore(RejectionCounter):
    """PF learner state machine: waiting_world -> waiting_demonstration <-> waiting_answer."""

    def __init__(self, config: LearnerConfig, store: Optional[SessionStore] = None,
                 node_name: str = 'learner'):
        self.config = config
        self.store = store
        self.node_name = node_name
        self.loop: Optional[PFLoop] = None
        self.world: Optional[Transitions] = None
        self.clear_rejections()
        self.session = ''
        if store is not None:
            self.session = store.get_meta('session') or ''
        if not self.session:
            self.session = uuid.uuid4().hex[:12]
            if store is not None:
                store.set_meta('session', self.session)
        self.resumed = False

    # -- helpers -------------------------------------------------------------------------
    @property
    def state(self) -> str:
        if self.loop is None:
            return 'waiting_world'
        if self.loop.open_query is not None:
            return 'waiting_answer'
        return 'waiting_demonstration'

    def status(self) -> Status:
        loop = self.loop
        st = Status(node=self.node_name, state=self.state, session=self.session,
                    task=self.config.task, **self.rejection_fields())
        if loop is None:
            return st
        post = loop.posterior
        mean = np.asarray(post.mean(), dtype=float)
        try:
            spread = np.sqrt(post.weights @ (post.samples - mean) ** 2)
        except AttributeError:
            spread = np.full_like(mean, post.spread())
        st.iteration = loop.n_answers
        st.n_answers = loop.n_answers
        st.n_queries = loop.n_answers + (1 if loop.open_query is not None else 0)
        st.open_query_id = loop.open_query.query_id if loop.open_query is not None else None
        st.best_policy_id = loop.best_policy_id
        st.w_mean = [float(v) for v in mean]
        st.w_spread = [float(v) for v in spread]
        st.noise_estimate = float(post.competence_mean())
        return st

    def _candidate(self, cand: LoopCandidate) -> Candidate:
        actions = [int(a) for a in np.asarray(cand.policy).ravel()]
        if self.store is not None:
            self.store.set_pending(cand.policy_id, actions)
        return Candidate(policy_id=cand.policy_id, task=self.config.task, kind='tabular',
                         actions=actions, iteration=self.loop.n_answers, session=self.session)

    def _query(self) -> Query:
        q = self.loop.open_query
        return Query(query_id=q.query_id, new_policy_id=q.new_policy_id,
                     best_policy_id=q.best_policy_id, iteration=self.loop.n_answers,
                     session=self.session)

    def best_policy(self) -> BestPolicy:
        """The recommendation: optimal for the posterior-mean utility."""
        policy = self.loop.recommend()
        return BestPolicy(iteration=self.loop.n_answers, task=self.config.task,
                          best_policy_id=self.loop.best_policy_id, kind='tabular',
                          actions=[int(a) for a in np.asarray(policy).ravel()],
                          w_mean=[float(v) for v in self.loop.posterior.mean()],
                          session=self.session)

    def _progress(self, with_best: bool = False) -> Out:
        """What to publish for the current state (query or candidate) and the status; after
        an answer also the new recommendation."""
        out: Out = []
        if self.loop.open_query is not None:
            out.append(('query', self._query()))
        else:
            out.append(('candidate', self._candidate(self.loop.propose())))
        if with_best and self.loop.best_policy_id is not None and self.loop.n_answers > 0:
            out.append(('best_policy', self.best_policy()))
        out.append(('status', self.status()))
        return out

    def set_competence(self, m: float) -> None:
        """Assume user competence ``m`` (> 0) from the next answer on (a live parameter).

        Learning M_A online is chosen at start-up (competence <= 0); ValueError otherwise.
        """
        if not m > 0:
            raise ValueError('competence: learning M_A online (<= 0) is chosen at start-up only')
        if self.config.competence <= 0:
            raise ValueError('competence: this session learns M_A online; restart to fix it')
        if self.loop is not None:
            self.loop.posterior.competence_grid = np.array([float(m)])
        self.config.competence = float(m)

    # -- handlers ------------------------------------------------------------------------
    def on_transitions(self, msg: Transitions) -> Out:
        """Build the optimiser from the world description; resume a stored session."""
        if msg.task != self.config.task:
            return self.reject('transitions', 'wrong_task',
                               f'{msg.task!r}, this learner runs {self.config.task!r}')
        if self.loop is not None:
            return []  # a re-sent world (executor restart): the model is already built
        if not msg.triplets:
            return self.reject('transitions', 'bad_value', 'no triplets')
        feats = (np.asarray(msg.state_features, dtype=float) if msg.state_features
                 else np.eye(msg.n_states))
        model = estimate_transitions(np.asarray(msg.triplets, dtype=int), msg.n_states,
                                     msg.n_actions)
        horizon = msg.horizon if msg.horizon > 0 else None
        optimiser = TabularOptimiser(model, feats, msg.start, msg.gamma, horizon)
        self.world = msg
        self.loop = PFLoop(optimiser, self.config.pf_config(),
                           np.random.default_rng(self.config.seed))
        if self.store is not None and not self.store.is_empty():
            self._restore()
        return self._progress(with_best=self.resumed)

    def _restore(self) -> None:
        demos = self.store.demonstrations()
        policies = {pid: np.asarray(p, dtype=int) for pid, (p, _) in demos.items()}
        features = {pid: f for pid, (_, f) in demos.items()}
        answers = [AnswerRecord(q, n, b, a) for q, n, b, a in self.store.answers()]
        self.loop.restore(policies, features, answers)
        pending = self.store.pending()
        if pending is not None and self.loop.open_query is None:
            pid, actions = pending
            if pid >= self.loop._next_policy_id:
                self.loop.pending = LoopCandidate(pid, np.asarray(actions, dtype=int))
                self.loop._next_policy_id = pid + 1
        self.resumed = True

    def on_demonstration(self, msg: Demonstration) -> Out:
        if self.loop is None:
            return self.reject('demonstration', 'not_ready', 'no world description yet')
        if msg.task != self.config.task:
            return self.reject('demonstration', 'wrong_task', repr(msg.task))
        pending = self.loop.pending
        if pending is None or pending.policy_id != msg.policy_id:
            known = msg.policy_id in self.loop.archive.features
            return self.reject('demonstration', 'stale_policy' if known else 'unknown_policy',
                               f'policy {msg.policy_id}, expected '
                               f'{None if pending is None else pending.policy_id}')
        try:
            y = self.loop.check_features(msg.features)
        except PFInputError as exc:
            return self.reject('demonstration', exc.code, str(exc))
        if self.store is not None:
            self.store.add_demonstration(
                pending.policy_id, [int(a) for a in np.asarray(pending.policy).ravel()],
                y.tolist(), {'length': msg.length, 'wall_time_s': msg.wall_time_s,
                             'errors': msg.errors, 'frames_path': msg.frames_path})
        self.loop.on_demonstration(msg.policy_id, y)
        return self._progress()

    def on_preference(self, msg: Preference) -> Out:
        if self.loop is None:
            return self.reject('preference', 'not_ready', 'no session yet')
        try:
            query = self.loop.check_answer(msg.query_id, msg.winner)
        except PFInputError as exc:
            return self.reject('preference', exc.code, str(exc))
        if self.store is not None:
            try:
                self.store.add_answer(query.query_id, query.new_policy_id, query.best_policy_id,
                                      msg.winner, msg.source, msg.latency_s)
            except sqlite3.IntegrityError:
                return self.reject('preference', 'duplicate_answer',
                                   f'query {msg.query_id} is already stored')
        self.loop.on_answer(msg.query_id, msg.winner)
        return self._progress(with_best=True)

    def on_command(self, msg: Command) -> Tuple[Out, Tuple[bool, str]]:
        """reset / save; returns what to publish and a Trigger-style (success, message)."""
        if msg.target not in ('', self.node_name, 'learner'):
            return [], (True, 'not for this node')
        if msg.command == 'save':
            if self.store is None:
                return [], (False, 'no session_dir: nothing to save')
            return [], (True, self.store.checkpoint())
        if msg.command == 'reset':
            if self.store is not None:
                self.store.reset()
            self.session = uuid.uuid4().hex[:12]
            if self.store is not None:
                self.store.set_meta('session', self.session)
            self.clear_rejections()
            world, self.loop = self.world, None
            if world is None:
                return [('status', self.status())], (True, 'reset; waiting for the world')
            return self.on_transitions(world), (True, f'reset; new session {self.session}')
        return [], (True, f'{msg.command}: nothing to do for the learner')
