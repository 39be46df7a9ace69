"""
The learner node's core: PFLoop + the session store + status, over message dataclasses.

Functional core of the ``learner`` node: every handler takes a decoded message and returns the
messages to publish as ``(topic key, message)`` pairs; no middleware here. Bad input of any
kind (undecodable text, wrong task, wrong dimension, NaN, unknown/stale query, duplicate
answer) is refused with a reason, counted in :class:`Status` and changes nothing.

Flow: the executor's ``Transitions`` (world description + random triplets) builds the
optimiser of a discrete world; a continuous world's optimiser comes instead from the plugin
named by the ``optimiser`` parameter (pf_ros.plugins: the learner's own generative model of
the world, e.g. its nominal humanoid) and is built at start-up (``begin``). Then candidate ->
demonstration -> query -> preference -> candidate ... A plugin's policies travel as parameter
vectors (``kind='vector'``). Each demonstration and each answer is committed to the store
before anything is published.

Self-healing: a demonstration or answer that comes before the world (a restarted learner
gets the latched ones first) is held until the world is built, then handled; while a query
waits for its answer the learner sends it again every ``RESEND_S`` with the scores of its two
demonstrations, so that a restarted feedback node (or one that lost a score with a killed
executor) can answer. The learner keeps every demonstration's ``Score`` (the hidden true
utility, for scripted feedback only) in the store to send it again; it never reads it.
A preference or demonstration of another session is refused (``other_session``).
"""
from dataclasses import dataclass, fields
import sqlite3
import time
from typing import Any, Callable, Dict, List, Optional, Tuple
import uuid

import numpy as np
import yaml

from pf_msgs_py import (
    BestPolicy, Candidate, Command, Demonstration, Preference, Query, Score, Status,
    to_dict, Transitions,
)
from pf_msgs_py.schemas import UNDO
from pf_ros.dispatch import Dispatcher
from pf_ros.loop import AnswerRecord, Belief, check_answers, DemoRecord, PFConfig, PFInputError
from pf_ros.loop import PFLoop, Proposal
from pf_ros.mdp import table_to_actions, TabularOptimiser
from pf_ros.plugins import load_optimiser, PluginError
from pf_ros.rejections import RejectionCounter
from pf_ros.runtime.params import load_params_file
from pf_ros.runtime.port import coerce
from pf_ros.session_store import SessionStore, UNREADABLE

Out = List[Tuple[str, Any]]
#: seconds between two sendings of a query that waits for its answer
RESEND_S = 2.0
#: demonstrations and answers held until the world is built
MAX_EARLY = 64
#: seconds a waiting query goes without a score of one of its demonstrations before the
#: learner asks an executor for a score of a new run of that policy
SCORE_WAIT_S = 6.0


@dataclass
class LearnerConfig(PFConfig):
    """
    The learner node's parameters: PFConfig's (the algorithm) and the node's own.

    Documented in config/*.yaml. A ROS parameter cannot be None, so a competence <= 0 means
    "learn M_A online over competence_grid".
    """

    task: str = 'gridworld'
    seed: int = 0
    session_dir: str = ''
    override_session: bool = False  # resume a stored session with other parameters
    demonstration_timeout_s: float = 60.0  # re-send (to another executor) after this; 0: never
    #: continuous worlds: the optimiser plugin (pf_ros.plugins) with the learner's own model;
    #: '' = policy iteration on the model the executor's triplets describe (discrete worlds)
    optimiser: str = ''
    #: the plugin's options as a YAML mapping, e.g. '{budget: 24, processes: 2}'
    optimiser_options: str = ''

    def __post_init__(self):
        if self.competence is not None and self.competence <= 0:
            self.competence = None
        super().__post_init__()  # a bad value stops the node at start-up, with its reason

    def parameters(self) -> Dict[str, Any]:
        """Return the values as ROS parameters: lists for sequences, 0.0 for a learned M_A."""
        out = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name == 'competence':
                value = 0.0 if value is None else float(value)
            elif isinstance(value, (tuple, list)):
                value = [float(v) for v in value]
            out[f.name] = value
        return out

    @classmethod
    def from_params_file(cls, path: str) -> 'LearnerConfig':
        """Read the learner section of a ROS 2 parameter file, typed as the node would."""
        given = load_params_file(path, 'learner')
        defaults = cls().parameters()
        return cls(**{name: coerce(given[name], default, name)
                      for name, default in defaults.items() if name in given})

    def session_parameters(self) -> Dict[str, Any]:
        """
        Return what a session is bound to.

        That is every parameter but where it lives (session_dir, override_session), the
        assumed competence (a live parameter, which may change at any time) and how long a
        demonstration may take (demonstration_timeout_s, a matter of the executors at hand).
        """
        return {k: v for k, v in self.parameters().items()
                if k not in ('session_dir', 'override_session', 'competence',
                             'demonstration_timeout_s')}

    def pf_config(self) -> PFConfig:
        """Return the algorithm's configuration."""
        return PFConfig(**{f.name: getattr(self, f.name) for f in fields(PFConfig)})

    def plugin_options(self) -> Dict[str, Any]:
        """Return optimiser_options as a dict; ValueError saying why it is not a mapping."""
        try:
            options = yaml.safe_load(self.optimiser_options) if self.optimiser_options else {}
        except yaml.YAMLError as exc:
            raise ValueError(f'optimiser_options is not YAML: {exc}') from None
        if options is None:
            return {}
        if not isinstance(options, dict) or not all(isinstance(k, str) for k in options):
            raise ValueError(f'optimiser_options must be a mapping of names, got '
                             f'{self.optimiser_options!r}')
        return options


class LearnerCore(RejectionCounter):
    """PF learner state machine: waiting_world -> waiting_demonstration <-> waiting_answer."""

    def __init__(self, config: LearnerConfig, store: Optional[SessionStore] = None,
                 node_name: str = 'learner', clock: Callable[[], float] = time.monotonic):
        self.config = config
        self.clock = clock
        self.dispatcher = Dispatcher(config.demonstration_timeout_s)
        self.dispatch_note = ''
        self.store = store
        self.node_name = node_name
        self.loop: Optional[PFLoop] = None
        self.world: Optional[Transitions] = None
        self.clear_rejections()
        self.session = ''
        self.resumed = False
        self._event_info: Dict[str, Any] = {}
        self._forget_session()
        #: the stored session read back (PFLoop.restore's arguments), until the world comes;
        #: read before anything is written, so a session that cannot resume is left as it was
        self._stored: Optional[Dict[str, Any]] = None
        if store is not None and not store.is_empty():
            self._stored = self._read_session()
        if store is not None:
            self.session = store.get_meta('session') or ''
        if not self.session:
            self.session = uuid.uuid4().hex[:12]
            if store is not None:
                store.set_meta('session', self.session)
        if store is not None:
            self._bind_parameters(store)
            self.scores = self._readable('scores', lambda: {
                pid: Score(**body) for pid, body in store.scores().items()}, {},
                'a restarted feedback node gets scores of new runs instead')

    def _forget_session(self) -> None:
        """Start the per-session bookkeeping afresh (at start-up and on a reset)."""
        self.scores: Dict[int, Score] = {}
        self._early: List[Tuple[Callable[[Any], Out], Any]] = []
        self._runs: Dict[int, str] = {}  # policy id -> the run archived (this process)
        self._score_wanted: Dict[int, float] = {}  # policy id -> since when
        self._unmatched: Dict[Tuple[int, str], Score] = {}
        self._query_sent = -float('inf')

    def _bind_parameters(self, store: SessionStore) -> None:
        """
        Check that a session resumes with the parameters it was started with.

        A session resumes only with those (or when told to override them, which the store
        records); ValueError says which differ.
        """
        current = self.config.session_parameters()
        stored = store.get_meta('parameters')
        if stored is not None and not isinstance(stored, dict):
            raise ValueError(f'session {store.folder}: its stored parameters are not readable '
                             f'({stored!r:.80}); it was left as it is: move it away or choose '
                             'another session_dir')
        if stored is not None and not store.is_empty():
            changed = sorted(k for k in set(stored) | set(current)
                             if stored.get(k) != current.get(k))
            if changed and not self.config.override_session:
                diff = ', '.join(f'{k}: {stored.get(k)!r} -> {current.get(k)!r}'
                                 for k in changed)
                raise ValueError(f'session {store.folder} was started with other parameters '
                                 f'({diff}); restart with the same ones, or set '
                                 f'override_session:=true to go on with the new ones')
            if changed:
                store.log_event('parameters_overridden', {'from': stored, 'to': current})
        store.set_meta('parameters', current)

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
        answers = (loop.archive.answers if loop is not None  # or resumed, waiting for the world
                   else self._stored['restore']['answers'] if self._stored is not None else [])
        st.n_answers = st.iteration = len(answers)
        st.last_answer_id = answers[-1].query_id if answers else None
        if loop is None:
            return st
        post = loop.posterior
        mean = np.asarray(post.mean(), dtype=float)
        try:
            spread = np.sqrt(post.weights @ (post.samples - mean) ** 2)
        except AttributeError:
            spread = np.full_like(mean, post.spread())
        st.n_queries = loop.n_answers + (1 if loop.open_query is not None else 0)
        st.open_query_id = loop.open_query.query_id if loop.open_query is not None else None
        st.pending_policy_id = loop.pending.policy_id if loop.pending is not None else None
        st.best_policy_id = loop.best_policy_id
        st.w_mean = [float(v) for v in mean]
        st.w_spread = [float(v) for v in spread]
        st.noise_estimate = float(post.competence_mean())
        return st

    def _policy_fields(self, policy: Any) -> Dict[str, Any]:
        """Return a policy as message fields: a parameter vector from a plugin, else a table."""
        if self.config.optimiser:
            return {'kind': 'vector', 'params': [float(v) for v in np.ravel(policy)],
                    'parameterisation': str(getattr(self.loop.optimiser, 'parameterisation',
                                                    ''))}
        actions, steps = table_to_actions(policy)
        return {'kind': 'tabular', 'actions': actions, 'steps': steps}

    def _candidate(self, proposal: Proposal) -> Candidate:
        executor = self.dispatcher.assign(proposal.policy_id, self.clock())
        expected = [] if proposal.expected is None else [float(v) for v in proposal.expected]
        return Candidate(policy_id=proposal.policy_id, task=self.config.task,
                         iteration=self.loop.n_answers, session=self.session,
                         executor=executor, expected=expected,
                         **self._policy_fields(proposal.policy))

    def tick(self) -> Out:
        """
        Re-send an overdue candidate to the next executor, or the query waiting too long.

        A dead executor's work is taken over; a restarted feedback node gets the open query
        and its scores; a candidate the optimiser failed to propose is proposed again.
        Nothing happens when nothing is overdue.
        """
        self.dispatch_note = ''
        if self.loop is None:
            return []
        now = self.clock()
        if self.loop.open_query is not None and now - self._query_sent >= RESEND_S:
            return self._progress() + self._ask_scores(now)
        if self.loop.pending is None and self.loop.open_query is None:
            # the optimiser failed proposing after an answer (the answer stands): again
            self.dispatch_note = 'no candidate to show (proposing one failed): proposing again'
            return self._progress()
        if self.loop.pending is None:
            return []
        if not self.dispatcher.overdue(now):
            return []
        late = self.dispatcher.assignment[1] or 'any executor'
        name = self.dispatcher.reassign(now)
        self.dispatch_note = (f'no demonstration of policy {self.loop.pending.policy_id} from '
                              f'{late} after {self.dispatcher.timeout_s:g} s: re-sent to '
                              f'{name or "any executor"}')
        return [('candidate', self._candidate(self.loop.pending)), ('status', self.status())]

    def _ask_scores(self, now: float) -> Out:
        """
        Ask for a score of a new run of an open query's policy whose score is nowhere.

        (The executor that ran it, the feedback node and this learner died within
        milliseconds of each other.) Scripted feedback then judges another run of the same
        policy; asked again every SCORE_WAIT_S, logged.
        """
        q = self.loop.open_query
        out: Out = []
        for pid in (q.new_policy_id, q.best_policy_id):
            if pid in self.scores:
                continue
            since = self._score_wanted.setdefault(pid, now)
            if now - since < SCORE_WAIT_S:
                continue
            self._score_wanted[pid] = now
            out.append(('candidate', Candidate(
                policy_id=pid, task=self.config.task, iteration=self.loop.n_answers,
                session=self.session, score_only=True,
                **self._policy_fields(self.loop.archive.demos[pid].policy))))
            self.dispatch_note = (f'no score of policy {pid} after {SCORE_WAIT_S:g} s (lost '
                                  'with the nodes that had it): a score of a new run is asked')
        return out

    def _query(self) -> Query:
        q = self.loop.open_query
        return Query(query_id=q.query_id, new_policy_id=q.new_policy_id,
                     best_policy_id=q.best_policy_id, iteration=self.loop.n_answers,
                     session=self.session)

    def best_policy(self) -> BestPolicy:
        """Return the recommendation: optimal for the posterior-mean utility."""
        return BestPolicy(iteration=self.loop.n_answers, task=self.config.task,
                          best_policy_id=self.loop.best_policy_id,
                          w_mean=[float(v) for v in self.loop.posterior.mean()],
                          session=self.session, **self._policy_fields(self.loop.recommend()))

    def _progress(self, with_best: bool = False) -> Out:
        """
        Return what to publish for the current state (query or candidate) and the status.

        After an answer, also the new recommendation.
        """
        out: Out = []
        if self.loop.open_query is not None:
            out.append(('query', self._query()))
            q = self.loop.open_query
            out += [('score', self.scores[p]) for p in (q.new_policy_id, q.best_policy_id)
                    if p in self.scores]
            self._query_sent = self.clock()
        else:
            out.append(('candidate', self._candidate(self.loop.propose())))
        if with_best and self.loop.best_policy_id is not None and self.loop.n_answers > 0:
            out.append(('best_policy', self.best_policy()))
        out.append(('status', self.status()))
        return out

    def set_competence(self, m: float) -> None:
        """
        Assume user competence ``m`` (> 0) from the next answer on (a live parameter).

        Learning M_A online is chosen at start-up (competence 0.0); ValueError otherwise.
        """
        if not m > 0:
            raise ValueError('competence: learning M_A online (0.0) is chosen at start-up only')
        if self.config.competence is None:
            raise ValueError('competence: this session learns M_A online; restart to fix it')
        if self.loop is not None:
            self.loop.posterior.competence_grid = np.array([float(m)])
        self.config.competence = float(m)

    # -- handlers ------------------------------------------------------------------------
    def begin(self) -> Out:
        """
        Start a continuous world's session: build the plugin optimiser, propose x_0.

        Nothing to do for a discrete world (its optimiser waits for the executor's
        Transitions). A plugin that cannot be built is refused with its reason and counted
        (``parameter:bad_optimiser``); the learner then waits, it does not stop.
        """
        if not self.config.optimiser or self.loop is not None:
            return []
        try:
            optimiser = load_optimiser(self.config.optimiser,
                                       np.random.default_rng([self.config.seed, 1]),
                                       **self.config.plugin_options())
        except (PluginError, ValueError, TypeError) as exc:
            return self.reject('parameter', 'bad_optimiser',
                               f'optimiser {self.config.optimiser!r}: {exc}')
        return self._start(optimiser, 'parameter')

    def _start(self, optimiser: Any, topic: str = 'transitions') -> Out:
        """
        Start the loop on an optimiser; resume a stored session; the first candidate.

        A stored session that does not fit this world (features of another dimension) is
        refused (``session_does_not_fit``), and so is a world the loop cannot be built on:
        the learner goes on waiting (another executor may describe its world), the store
        untouched.
        """
        try:
            loop = PFLoop(optimiser, self.config.pf_config(),
                          np.random.default_rng(self.config.seed), journal=self._journal)
        except ValueError as exc:
            return self.reject(topic, 'bad_value', str(exc))
        if self._stored is not None:
            try:
                loop.restore(**self._stored['restore'])
            except (PFInputError, ValueError) as exc:
                return self.reject(topic, 'session_does_not_fit', (
                    f'{exc}: the session in {self.store.folder} cannot resume in this world; '
                    'it was left as it is (is this its world?)'))
            self._runs, self._stored, self.resumed = self._stored['runs'], None, True
        self.loop = loop
        out = self._progress(with_best=self.resumed)
        early, self._early = self._early, []
        for handler, held in early:  # what came before the world
            out += handler(held)
        return out

    def close(self) -> None:
        """Release the optimiser's resources (a plugin's worker processes)."""
        close = getattr(getattr(self.loop, 'optimiser', None), 'close', None)
        if close is not None:
            close()

    def _hold_early(self, topic: str, handler: Callable[[Any], Out], msg: Any) -> Out:
        """Keep a message that came before the world; it is handled once the world is built."""
        if len(self._early) >= MAX_EARLY:
            return self.reject(topic, 'too_many_held', f'{MAX_EARLY} wait for the world '
                                                       'already')
        self._early.append((handler, msg))
        return []

    def _other_session(self, topic: str, msg: Any) -> Out:
        """Refuse a message of another session (empty: an old sender, taken); [] if ours."""
        if msg.session and msg.session != self.session:
            return self.reject(topic, 'other_session', f'{msg.session!r}; this session is '
                                                       f'{self.session!r}')
        return []

    def on_score(self, msg: Score) -> Out:
        """
        Keep a demonstration's score to send it again (never read: see the module).

        The score kept is the one of the run the archive holds (``Score.run`` =
        ``Demonstration.run``): a second run of a policy (its first executor died) is not
        what was shown. Scores of runs not (yet) archived wait, at most MAX_EARLY of them.
        """
        if msg.subject != 'demonstration' or msg.policy_id in self.scores:
            return []
        if msg.session != self.session:
            return self.reject('score', 'other_session', f'{msg.session!r} for policy '
                                                         f'{msg.policy_id}')
        runs = self._runs.get(msg.policy_id)
        archived = self.loop is not None and msg.policy_id in self.loop.archive.demos
        if archived and (not msg.run or not runs or msg.run == runs
                         or msg.policy_id in self._score_wanted):
            self._keep_score(msg)
        elif not archived:
            self._unmatched[(msg.policy_id, msg.run)] = msg
            while len(self._unmatched) > MAX_EARLY:
                del self._unmatched[next(iter(self._unmatched))]
        return []

    def _keep_score(self, msg: Score) -> None:
        self.scores[msg.policy_id] = msg
        if self.store is not None:
            body = to_dict(msg)
            del body['schema'], body['version']
            self.store.set_score(msg.policy_id, body)

    def on_transitions(self, msg: Transitions) -> Out:
        """Build the optimiser from the world description; resume a stored session."""
        if msg.task != self.config.task:
            return self.reject('transitions', 'wrong_task',
                               f'{msg.task!r}, this learner runs {self.config.task!r}')
        if self.config.optimiser:
            return self.reject('transitions', 'unexpected', f'this learner models the world '
                               f'itself (optimiser {self.config.optimiser!r})')
        self.dispatcher.seen(msg.executor, self.clock())
        if self.loop is not None:  # a re-sent world (an executor restarted, or another one)
            return self._progress()   # the model is built; send it the current work
        if not msg.triplets:
            return self.reject('transitions', 'bad_value', 'no triplets')
        try:
            optimiser = TabularOptimiser.from_triplets(
                np.asarray(msg.triplets, dtype=int), msg.n_states, msg.n_actions,
                msg.state_features or None, msg.start, msg.gamma,
                msg.horizon if msg.horizon > 0 else None)
        except ValueError as exc:
            return self.reject('transitions', 'bad_value', str(exc))
        out = self._start(optimiser)
        if self.loop is not None:
            self.world = msg
        return out

    def _journal(self, kind: str, record: Any) -> None:
        """
        Commit each validated event to the store before the loop changes.

        (And before anything is acknowledged.)
        """
        if self.store is None:
            return
        if kind == 'proposal':
            b = self.loop.belief()
            self.store.set_pending(record.policy_id, np.asarray(record.policy).tolist(),
                                   np.asarray(record.expected).tolist(),
                                   {'n_answers': b.n_answers, 'best_policy_id': b.best_policy_id,
                                    'posterior': b.posterior, 'rng_state': b.rng_state})
        elif kind == 'demonstration':
            self.store.add_demonstration(
                record.policy_id, np.asarray(record.policy).tolist(), record.features.tolist(),
                self._event_info, record.expected.tolist(), record.transitions.tolist())
        elif kind == 'answer':
            self.store.add_answer(record.query_id, record.new_policy_id, record.best_policy_id,
                                  record.answer, **self._event_info)
        elif kind == 'undo':
            self.store.retract(record.query_id)
        elif kind == 'belief':
            self.store.set_belief(record.n_answers, record.best_policy_id, record.posterior,
                                  record.rng_state)

    def _read_session(self) -> Dict[str, Any]:
        """
        Read the stored session back: PFLoop.restore's arguments and the runs archived.

        The person's answers and the demonstrations they judged must read back whole:
        ValueError otherwise (the learner does not start; the file is left as it is). What
        only saves work (the stored belief, a pending candidate, a re-opened query) is
        dropped when unreadable, refused and counted: the belief is refitted from the answers,
        a new candidate proposed under a fresh id, the last query asked again.
        """
        store = self.store
        kind = float if self.config.optimiser else int  # parameter vectors, or tables
        try:
            demos = [DemoRecord(int(r['policy_id']), np.asarray(r['policy'], dtype=kind),
                                np.asarray(r['features'], dtype=float),
                                np.asarray(r['expected'] if r['expected'] is not None
                                           else r['features'], dtype=float),
                                np.asarray(r['transitions'], dtype=int).reshape(-1, 3))
                     for r in store.demonstration_records()]
            answers = [AnswerRecord(int(q), int(n), int(b), str(a))
                       for q, n, b, a in store.answers()]
            check_answers(answers, [d.policy_id for d in demos])
            runs = {int(pid): str(info.get('run', ''))
                    for pid, _, info in store.demonstration_times()}
        except UNREADABLE as exc:
            raise ValueError(f'session {store.folder}: its demonstrations or answers cannot be '
                             f'read ({type(exc).__name__}: {exc}); it was left as it is: move '
                             'it away or choose another session_dir') from None

        def pending() -> Optional[Proposal]:
            stored = store.pending()
            if stored is None:
                return None
            expected = store.pending_expected()
            return Proposal(int(stored[0]), np.asarray(stored[1], dtype=kind),
                            None if expected is None else np.asarray(expected, dtype=float))

        def reopened() -> Optional[Query]:
            q = store.get_meta('reopened')
            return None if q is None else Query(**{k: int(v) for k, v in q.items()})

        def belief() -> Optional[Belief]:
            stored = store.belief()
            return None if stored is None else Belief(**stored)

        restore = {
            'demos': demos, 'answers': answers,
            'pending': self._readable('pending', pending, None, 'a new candidate is proposed'),
            'reopened': self._readable('reopened', reopened, None,
                                       'the query undone last is not asked again first'),
            'belief': self._readable('belief', belief, None, 'refitted from the answers'),
            'next_policy_id': self._readable('next_policy_id', store.next_policy_id, 0,
                                             'ids go on after the demonstrations'),
        }
        return {'restore': restore, 'runs': runs}

    def _readable(self, what: str, read: Callable[[], Any], default: Any, instead: str) -> Any:
        """Return read(), or default when the store's `what` cannot be read (refused, counted)."""
        try:
            return read()
        except UNREADABLE as exc:
            self.reject('session', f'unreadable_{what}', f'{self.store.folder}: '
                        f'{type(exc).__name__}: {exc}; {instead}')
            return default

    def on_demonstration(self, msg: Demonstration) -> Out:
        if msg.task != self.config.task:
            return self.reject('demonstration', 'wrong_task', repr(msg.task))
        if self.loop is None:
            return self._hold_early('demonstration', self.on_demonstration, msg)
        refused = self._other_session('demonstration', msg)
        if refused:
            return refused
        self._event_info = {'length': msg.length, 'wall_time_s': msg.wall_time_s,
                            'errors': msg.errors, 'frames_path': msg.frames_path,
                            'executor': msg.executor, 'run': msg.run}
        try:
            self.loop.on_demonstration(msg.policy_id, msg.features, msg.transitions)
        except PFInputError as exc:
            return self.reject('demonstration', exc.code, str(exc))
        self._runs[msg.policy_id] = msg.run
        score = self._unmatched.pop((msg.policy_id, msg.run), None)
        if score is not None:
            self._keep_score(score)
        for key in [k for k in self._unmatched if k[0] == msg.policy_id]:
            del self._unmatched[key]  # other runs of it: not what was shown
        self.dispatcher.done(msg.policy_id, msg.executor, self.clock())
        return self._progress()

    def on_preference(self, msg: Preference) -> Out:
        if self.loop is None:
            return self._hold_early('preference', self.on_preference, msg)
        refused = self._other_session('preference', msg)
        if refused:
            return refused
        self._event_info = {'source': msg.source, 'latency_s': msg.latency_s}
        try:
            if msg.winner == UNDO:
                self.loop.undo(msg.query_id)
                return self._progress(with_best=True)
            self.loop.on_answer(msg.query_id, msg.winner)
        except PFInputError as exc:
            return self.reject('preference', exc.code, str(exc))
        except sqlite3.IntegrityError:
            return self.reject('preference', 'duplicate_answer',
                               f'query {msg.query_id} is already stored')
        return self._progress(with_best=True)

    def on_command(self, msg: Command) -> Tuple[Out, Tuple[bool, str]]:
        """Handle reset / save; return what to publish and a Trigger-style (success, message)."""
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
            self._forget_session()
            self._stored = None
            old, world, self.loop = self.loop, self.world, None
            if self.config.optimiser:  # the plugin's model (and its rollouts) carries over
                out = self.begin() if old is None else self._start(old.optimiser)
                return out, (True, f'reset; new session {self.session}')
            if world is None:
                return [('status', self.status())], (True, 'reset; waiting for the world')
            return self.on_transitions(world), (True, f'reset; new session {self.session}')
        return [], (True, f'{msg.command}: nothing to do for the learner')
