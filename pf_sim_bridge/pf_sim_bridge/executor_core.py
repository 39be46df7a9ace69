"""
The executor node's core: runs candidate policies in a world and reports their features.

Worlds are chosen by the ``task`` parameter through :data:`TASKS` (one small registry). After
start-up the core of a discrete world collects random triplets in chunks (``collect``, called
by the shell's timer, so the node answers status and commands meanwhile; ``Status.state`` is
``collecting`` with its ``progress``), then describes the world to the learner
(``Transitions``: state features, start, discount, horizon and the triplets). A continuous
world (the paper's cartpole and bicycle, the humanoid's reach, wave, balance: policies are
parameter vectors, ``kind='vector'``, of the families its ``parameterisations`` name) sends no
description: the learner holds its own model of it (an optimiser plugin). For every
candidate it publishes the demonstration's features and, for scripted feedback only, the
hidden true utility (``Score``). For every recommended policy (``BestPolicy``) it publishes its
normalised true value (exact on a discrete world; on a continuous one the mean of the world's
fixed-seed runs against its recorded optimum), which is how a session knows it has succeeded.
The evaluator is built in chunks too, after the world is sent (a simulated lattice whose physics
has no recorded reference model simulates one, about a minute); a recommendation that arrives
meanwhile is scored once it is built, so that the next question never waits for it.

Given the learner's node name (the node does), a candidate runs only once the learner's
status names it pending (``pf_ros.follow``): a restarted executor never re-runs a candidate
already demonstrated from the latched ``pf/candidate``, and one of another session is refused.
"""
from dataclasses import dataclass
import os
import time
from typing import Any, Callable, Dict, List, Optional, Tuple
import uuid

import numpy as np

from pf_msgs_py import (
    BestPolicy, Candidate, Command, Demonstration, Query, Score, Status, Transitions,
)
from pf_ros.follow import GO, HOLD_S, LearnerFollower, MAX_HELD, WAIT
from pf_ros.mdp import InvalidPolicyError, PolicyShapeError, table_from_actions
from pf_ros.rejections import RejectionCounter

Out = List[Tuple[str, Any]]
#: seconds of triplet collection per call of ``collect`` (between two, the node answers)
COLLECT_BUDGET_S = 0.2
#: demonstrations kept to give again to a re-delivered candidate (the latest ones)
KEEP_DONE = 256


def _gridworld(target: str = '') -> Any:
    from pf_sim_bridge.gridworld import GridWorld
    if target:
        raise ValueError('the gridworld has one target (the far corner); leave target empty')
    return GridWorld()


def _lattice(n_states: int) -> Callable[[str], Any]:
    def make(target: str = '') -> Any:
        from pf_sim_bridge.humanoid.lattice import PostureLattice
        return PostureLattice(n_states=n_states, target=target or 'right_hand_up')
    return make


def _one_target(name: str, world: Callable[[], Any]) -> Callable[[str], Any]:
    """Return a continuous world's factory: its one target is its hidden utility."""
    def make(target: str = '') -> Any:
        if target:
            raise ValueError(f'{name} has one target (its hidden utility); leave target empty')
        return world()
    return make


def _humanoid(task: str) -> Any:
    from pf_sim_bridge.humanoid.continuous import ContinuousTask
    world = ContinuousTask(task)
    world.optimal_value()  # a missing recorded optimum stops the executor with its reason
    return world


def _cartpole() -> Any:
    from pf_sim_bridge.cartpole import CartPole
    return CartPole()


def _bicycle() -> Any:
    from pf_sim_bridge.bicycle import Bicycle
    return Bicycle()


#: task name -> world factory(target; '' = the task's default target)
TASKS: Dict[str, Callable[[str], Any]] = {
    'gridworld': _gridworld,
    'cartpole': _one_target('cartpole', _cartpole),
    'bicycle': _one_target('bicycle', _bicycle),
    'nao_lattice13': _lattice(13),
    'nao_lattice20': _lattice(20),
    'nao_reach': _one_target('nao_reach', lambda: _humanoid('reach')),
    'nao_wave': _one_target('nao_wave', lambda: _humanoid('wave')),
    'nao_balance': _one_target('nao_balance', lambda: _humanoid('balance')),
}


def make_world(task: str, target: str = '') -> Any:
    """Return the world of a task name and target; ValueError names the known tasks or targets."""
    try:
        factory = TASKS[task]
    except KeyError:
        raise ValueError(f'unknown task {task!r}; known: {sorted(TASKS)}') from None
    return factory(target)


@dataclass
class ExecutorConfig:
    """Executor parameters; documented in config/*.yaml."""

    task: str = 'gridworld'
    target: str = ''  # lattices: the target posture ('' = right_hand_up)
    seed: int = 0
    n_triplets: int = 1000
    success_tolerance: float = 0.05
    render_dir: str = ''  # write each demonstration as <render_dir>/policy_<id>.gif (and .txt)


class ExecutorCore(RejectionCounter):
    """Runs candidates in the world; one demonstration per policy id (re-sent if asked twice)."""

    def __init__(self, config: ExecutorConfig, world: Any = None, node_name: str = 'executor',
                 learner: Optional[str] = None, hold_s: float = HOLD_S):
        self.config = config
        self.follower = LearnerFollower(learner, hold_s) if learner else None
        self.world = world if world is not None else make_world(config.task, config.target)
        rng = np.random.default_rng(config.seed)
        self.triplet_rng, self.demo_rng = (np.random.default_rng(s)
                                           for s in rng.bit_generator.seed_seq.spawn(2))
        self.node_name = node_name
        self.clear_rejections()
        self.done: Dict[Tuple[str, int], Tuple[Demonstration, Score]] = {}
        self.last_best: Optional[BestPolicy] = None
        self.last_best_table: Optional[np.ndarray] = None
        self.n_demonstrations = 0
        self._instance = uuid.uuid4().hex[:8]  # run ids differ across restarts
        self._low: Optional[float] = None
        self._high: Optional[float] = None
        #: the shell's hook called with the robot at every control tick of a humanoid run
        self.recorder: Optional[Callable[[Any], None]] = None
        self.collecting = False
        self.preparing = False  # building the evaluator after the world is sent
        #: recommendations received while preparing, scored once the evaluator is built
        self._unscored: List[Tuple[BestPolicy, np.ndarray]] = []
        self._n_collected = 0
        self._chunks: List[np.ndarray] = []
        #: policies are parameter vectors (a continuous world): no triplets to collect
        self.continuous = getattr(self.world, 'parameterisations', None) is not None

    def status(self) -> Status:
        n = self.config.n_triplets
        progress = None if self.continuous else (min(1.0, self._n_collected / n) if n else 1.0)
        return Status(node=self.node_name, state='collecting' if self.collecting else 'ready',
                      task=self.config.task, iteration=self.n_demonstrations,
                      progress=progress, **self.rejection_fields())

    @property
    def n_collected(self) -> int:
        """Return how many triplets are collected so far."""
        return self._n_collected

    def describe(self) -> Transitions:
        """Describe the world for the learner: features, start, discount, horizon, triplets."""
        trip = self.world.random_triplets(self.config.n_triplets, self.triplet_rng)
        return self._transitions(np.asarray(trip, dtype=int))

    def _transitions(self, trip: np.ndarray) -> Transitions:
        w = self.world
        return Transitions(task=self.config.task, n_states=int(w.n_states),
                           n_actions=int(w.n_actions), triplets=trip.tolist(),
                           state_features=np.asarray(w.features, dtype=float).tolist(),
                           start=int(w.start), gamma=float(w.gamma),
                           horizon=int(w.horizon or 0), executor=self.node_name)

    def start(self) -> Out:
        """Begin collecting the triplets (see :meth:`collect`)."""
        self._chunks = []
        self.collecting = not self.continuous
        self.preparing = self.continuous  # straight to the evaluator: nothing to describe
        return [('status', self.status())]

    def collect(self, budget_s: float = COLLECT_BUDGET_S) -> Out:
        """
        Collect triplets for about ``budget_s``; the Transitions once all are in.

        A simulated robot (about 50 ms a triplet) collects one triplet at a time until the
        budget is spent; a cheap world draws them all at once (the same draw as
        :meth:`describe`).
        """
        if not self.collecting:
            return self._prepare(budget_s)
        n = self.config.n_triplets
        slow = getattr(self.world, 'robot', None) is not None
        t0 = time.perf_counter()
        while self._n_collected < n:
            k = 1 if slow else n - self._n_collected
            chunk = np.asarray(self.world.random_triplets(k, self.triplet_rng), dtype=int)
            self._chunks.append(chunk.reshape(-1, 3))
            self._n_collected += len(self._chunks[-1])
            if time.perf_counter() - t0 >= budget_s:
                break
        if self._n_collected < n:
            return [('status', self.status())]
        self.collecting = False
        self.preparing = True
        trip = np.concatenate(self._chunks) if self._chunks else np.zeros((0, 3), dtype=int)
        self._chunks = []
        return [('transitions', self._transitions(trip)), ('status', self.status())]

    def _prepare(self, budget_s: float) -> Out:
        """
        Build the evaluator (the scale recommendations are scored on) in chunks.

        Done after the world is sent, between demonstrations; the recommendations held
        meanwhile are scored once it is built.
        """
        if self.preparing:
            build = getattr(self.world, 'build_reference', None)
            if build is None or build(budget_s):
                self.normalised(0.0)
                self.preparing = False
                held, self._unscored = self._unscored, []
                return [self._score(msg, table) for msg, table in held]
        return []

    def _policy(self, topic: str, msg: Any) -> Tuple[Optional[np.ndarray], Out]:
        """
        Return the policy of a Candidate or BestPolicy, or None and the rejection saying why.

        A tabular policy's table on a discrete world; a parameter vector on a continuous one.
        """
        if msg.task != self.config.task:
            return None, self.reject(topic, 'wrong_task', f'{msg.task!r}, this executor runs '
                                                          f'{self.config.task!r}')
        wanted = 'vector' if self.continuous else 'tabular'
        if msg.kind != wanted:
            return None, self.reject(topic, 'unsupported_kind',
                                     f'{msg.kind!r}; {self.config.task} runs {wanted} policies')
        try:
            if self.continuous:
                families = self.world.parameterisations
                if msg.parameterisation not in families:
                    return None, self.reject(
                        topic, 'wrong_parameterisation', f'{msg.parameterisation!r}; '
                        f'{self.config.task} runs {sorted(families)}')
                if len(msg.params) != families[msg.parameterisation]:
                    raise PolicyShapeError(
                        f'{msg.parameterisation} has {families[msg.parameterisation]} '
                        f'parameters, got {len(msg.params)}')
                return self.world.check_policies(msg.params)[0], []
            return table_from_actions(msg.actions, msg.steps, int(self.world.n_states),
                                      int(self.world.n_actions)), []
        except PolicyShapeError as exc:
            return None, self.reject(topic, 'wrong_dimension', str(exc))
        except InvalidPolicyError as exc:
            return None, self.reject(topic, 'invalid_policy', str(exc))

    def normalised(self, value: float) -> float:
        if self._low is None:
            self._low = float(self.world.random_policy_value())
            self._high = float(self.world.optimal_value())
        span = self._high - self._low
        return float((value - self._low) / span) if span > 0 else 0.0

    def on_candidate(self, msg: Candidate, now: Optional[float] = None) -> Out:
        """Run a candidate (once the learner's status names it, when following one)."""
        if msg.executor and msg.executor != self.node_name:
            return []  # another executor's work (several executors serve one learner)
        policy, bad = self._policy('candidate', msg)
        if policy is None:
            return bad
        if msg.score_only:  # a score lost with the nodes that had it: no demonstration
            if self.follower is not None and msg.session != self.follower.session:
                return self.reject('candidate', 'other_session', f'{msg.session!r}')
            return [(k, m) for k, m in self._demonstrate(msg, policy) if k == 'score']
        if self.follower is None:
            return self._demonstrate(msg, policy)
        now = time.monotonic() if now is None else now
        refusal = self.follower.hold(('candidate', msg.session, msg.policy_id), msg, now)
        if refusal is not None:
            return self.reject('candidate', refusal, f'policy {msg.policy_id}: {MAX_HELD} '
                                                     'wait already')
        return self._review(now)

    def on_learner_status(self, msg: Status, now: float) -> Out:
        """Take any node's status; the learner's confirms held candidates."""
        if self.follower is None or not self.follower.on_status(msg):
            return []
        return self._review(now)

    def tick(self, now: float) -> Out:
        """Refuse held candidates that waited too long."""
        return self._review(now) if self.follower is not None else []

    def _review(self, now: float) -> Out:
        return self.follower.review(now, self._decide, self._run_candidate, lambda m, reason, d:
                                    self.reject('candidate', reason, f'policy {m.policy_id}: {d}'))

    def _run_candidate(self, msg: Candidate) -> Out:
        policy, bad = self._policy('candidate', msg)
        return bad if policy is None else self._demonstrate(msg, policy)

    @staticmethod
    def _decide(msg: Candidate, st: Status) -> str:
        if st.pending_policy_id == msg.policy_id:
            return GO
        return 'stale_policy' if st.n_answers > msg.iteration else WAIT

    def _demonstrate(self, msg: Candidate, policy: np.ndarray) -> Out:
        key = (msg.session, msg.policy_id)
        if key in self.done:  # a re-delivered candidate: the same demonstration again
            demo, score = self.done[key]
            return [('score', score), ('demonstration', demo)]
        t0 = time.perf_counter()
        errors: List[str] = []
        frames_path = ''
        if self.config.render_dir and hasattr(self.world, 'robot'):
            run, frames_path = self._rendered_run(policy, msg.policy_id, errors)
        else:
            run = self._run(policy)
            if self.config.render_dir and hasattr(self.world, 'render'):
                frames_path = self._write_view(run, msg.policy_id, errors)
        if getattr(run, 'error', None):  # the humanoid reports what went wrong during the run
            errors.append(str(run.error))
        if getattr(run, 'falls', 0):
            errors.append(f'{run.falls} fall(s)')
        y = np.asarray(run.y, dtype=float)
        if self.continuous:  # control steps of the motion or ride
            length = int(run.length)
        else:
            length = int(getattr(self.world, 'demo_actions', self.world.horizon or len(y)))
        run_id = f'{self.node_name}-{self._instance}-{self.n_demonstrations}'
        demo = Demonstration(policy_id=msg.policy_id, task=msg.task,
                             features=[float(v) for v in y], length=length,
                             wall_time_s=time.perf_counter() - t0, errors=errors,
                             frames_path=frames_path,
                             transitions=np.asarray(getattr(run, 'triplets', []),
                                                    dtype=int).reshape(-1, 3).tolist(),
                             executor=self.node_name, session=msg.session, run=run_id)
        score = Score(policy_id=msg.policy_id, task=msg.task, true_utility=float(run.utility),
                      subject='demonstration', iteration=msg.iteration, session=msg.session,
                      run=run_id)
        self.done[key] = (demo, score)
        while len(self.done) > KEEP_DONE:  # the oldest first: a re-delivery is of a recent one
            del self.done[next(iter(self.done))]
        self.n_demonstrations += 1
        # the score first: a demonstration the learner has is never without its score, even
        # when this executor dies between the two
        return [('score', score), ('demonstration', demo), ('status', self.status())]

    def _rendered_run(self, policy: np.ndarray, policy_id: int,
                      errors: List[str]) -> Tuple[Any, str]:
        """
        Run a policy while recording frames offscreen; write them as a GIF.

        The run (and its random draws) is the one demonstrate() would make; a failure to write
        the GIF is reported in the demonstration's errors, never fatal.
        """
        from pf_sim_bridge.humanoid.render import FrameRecorder
        recorder = FrameRecorder()

        def both(robot: Any) -> None:
            recorder(robot)
            if self.recorder is not None:
                self.recorder(robot)

        run = self.world.run(policy, self.demo_rng, recorder=both)
        describe = getattr(self.world, 'describe', None)  # the run as text, for a terminal
        try:
            text = describe(run) if describe is not None else ''
        except ValueError as exc:
            errors.append(f'describing the run failed: {exc}')
            text = ''
        return run, self._save_view(recorder.frames, text, policy_id, errors)

    def _write_view(self, run: Any, policy_id: int, errors: List[str]) -> str:
        """Write a world's own view of a run (``render(run) -> (frames, text map)``)."""
        try:
            frames, text = self.world.render(run)
        except ValueError as exc:
            errors.append(f'rendering failed: {exc}')
            return ''
        return self._save_view(frames, text, policy_id, errors)

    def _save_view(self, frames: List[np.ndarray], text: str, policy_id: int,
                   errors: List[str]) -> str:
        """
        Write policy_<id>.gif (and policy_<id>.txt, a text map, when given); return the GIF.

        Each file appears whole (written aside, then renamed), so a reader never sees half of
        one; a failure is reported in the demonstration's errors, never fatal.
        """
        from pf_sim_bridge.frames import save_gif
        base = os.path.join(self.config.render_dir, f'policy_{policy_id}')
        try:
            os.makedirs(self.config.render_dir, exist_ok=True)
            if text:
                with open(base + '.tmp.txt', 'w', encoding='utf-8') as fh:
                    fh.write(text + '\n')
                os.replace(base + '.tmp.txt', base + '.txt')
            save_gif(frames, base + '.tmp.gif')
            os.replace(base + '.tmp.gif', base + '.gif')
            # pairs composed from an earlier run under this id (a reset session, or another
            # session in the same folder) are not of this one: composed again when asked
            for name in os.listdir(self.config.render_dir):
                parts = name[:-len('.gif')].split('_') if name.endswith('.gif') else []
                if len(parts) == 3 and parts[0] == 'pair' and str(policy_id) in parts[1:]:
                    os.remove(os.path.join(self.config.render_dir, name))
            return base + '.gif'
        except (OSError, ValueError) as exc:
            errors.append(f'rendering failed: {exc}')
            return ''

    def on_query(self, msg: Query) -> Out:
        """
        Write the query's side-by-side GIF (new left, best right) when rendering.

        Beside the demonstrations, as ``pair_<new>_<best>.gif``; a failure is counted, never
        fatal.
        """
        folder = self.config.render_dir
        if not folder:
            return []
        from pf_sim_bridge.frames import compose_pair
        new, best = (os.path.join(folder, f'policy_{i}.gif')
                     for i in (msg.new_policy_id, msg.best_policy_id))
        out = os.path.join(folder, f'pair_{msg.new_policy_id}_{msg.best_policy_id}.gif')
        if os.path.exists(out) or not (os.path.exists(new) and os.path.exists(best)):
            return []
        try:
            compose_pair(new, best, out, msg.new_policy_id, msg.best_policy_id)
        except (OSError, ValueError) as exc:
            return self.reject('query', 'rendering_failed', str(exc))
        return []

    def on_best_policy(self, msg: BestPolicy) -> Out:
        """
        Score the recommendation exactly (true world), for the session's success test.

        Held while the evaluator is being built (see :meth:`_prepare`).
        """
        policy, bad = self._policy('best_policy', msg)
        if policy is None:
            return bad
        self.last_best = msg
        self.last_best_table = policy
        if self.preparing:  # scored once the evaluator is built, not holding up the questions
            self._unscored.append((msg, policy))
            return []
        return [self._score(msg, policy)]

    def _score(self, msg: BestPolicy, policy: np.ndarray) -> Tuple[str, Score]:
        value = float(self.world.policy_value(policy))
        norm = self.normalised(value)
        return ('score', Score(policy_id=msg.best_policy_id or 0, task=msg.task,
                               true_utility=value, subject='recommendation',
                               iteration=msg.iteration, normalised=norm,
                               success=norm >= 1.0 - self.config.success_tolerance,
                               session=msg.session))

    def _run(self, policy: np.ndarray) -> Any:
        """Run a policy once; on a robot the shell's recorder watches every control tick."""
        if self.recorder is not None and hasattr(self.world, 'robot'):
            return self.world.run(policy, self.demo_rng, recorder=self.recorder)
        return self.world.run(policy, self.demo_rng)

    def replay_best(self) -> Tuple[bool, str]:
        """Run the current recommendation once more (GUI/rendering shows it when enabled)."""
        if self.last_best is None:
            return False, 'no best policy received yet'
        run = self._run(self.last_best_table)
        return True, (f'replayed recommendation of iteration {self.last_best.iteration}: '
                      f'true utility {run.utility:.4f}')

    def on_command(self, msg: Command) -> Tuple[Out, Tuple[bool, str]]:
        if msg.target not in ('', self.node_name, 'executor'):
            return [], (True, 'not for this node')
        if msg.command == 'replay_best':
            return [('status', self.status())], self.replay_best()
        if msg.command == 'reset':
            self.done = {}
            self.last_best = None
            self._unscored = []
            return [('status', self.status())], (True, 'executor cache cleared')
        return [], (True, f'{msg.command}: nothing to do for the executor')
