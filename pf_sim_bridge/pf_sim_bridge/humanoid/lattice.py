"""Posture-lattice tasks on the simulated humanoid: the paper's Nao experiment.

The robot moves on a discrete set of whole-body postures (13 or 20 states) with 3 actions.
From the fixed start (standing, arms down) a shared *prefix* of postures leads to a *ready*
posture (arms forward, knees bent a little); from there three *branches* lead to the three
target postures: a raised right hand, both arms up, a crouch. One more posture (left arm out
to the side) is a side excursion off the start. The sizes are chosen so that the shortest
demonstration from the start reaches every target in exactly 5 actions (13 states: prefix 2,
branches 3) or 10 actions (20 states: prefix 6, branches 4).

Actions, per state (intended successor; the physics decides what happens):

- start: 0 forward (into the prefix), 1 side excursion, 2 hold;
- prefix / branch posture: 0 forward (hold at a branch end), 1 back, 2 hold;
- ready: 0, 1, 2 enter the right-hand, both-arms and crouch branch;
- side excursion: 0 back to the start, 1 and 2 hold.

An action ramps the PD set-points from the current set-point to the next posture and holds
it; its motors get a random stiffness for that move (the moving joints' torque limit is
scaled by a factor drawn in [torque_low, 1]), and each set-point gets a small random error.
The posture reached is read back from the simulated joints as the nearest lattice posture,
so a weak move under gravity can fail (stay, or stop between postures); a fall puts the robot
back on its feet at the start. Features: discounted time in each posture over the 11 states
of a 10-action demonstration (weights summing to 1). Hidden true utility for scripted users:
graded by joint-space closeness of each posture to the target posture (the target itself
scores highest, see ``true_weights``).
"""
from dataclasses import dataclass, field
import time
from typing import Callable, Dict, List, Optional, Tuple

import numpy as np

from pf_ros.mdp import discounted_features, estimate_transitions, expected_features
from pf_ros.mdp import occupancy, policy_iteration
from pf_sim_bridge.humanoid.robot import Humanoid, JOINT_NAMES, move, posture, Recorder
from pf_sim_bridge.humanoid.robot import SimConfig, SimulationError, STAND

N_ACTIONS = 3
#: Leg joints (hips, knees, ankles): stronger motors, less stiffness variation.
LEG_JOINTS = np.array(['Hip' in n or 'Knee' in n or 'Ankle' in n for n in JOINT_NAMES])
ACTIONS = ('forward', 'back', 'hold')

#: Arms forward at chest height, knees a little more bent: the posture all branches leave.
READY = {'LShoulderPitch': 0.35, 'RShoulderPitch': 0.35, 'LShoulderRoll': 0.1,
         'RShoulderRoll': -0.1, 'LElbowRoll': -0.3, 'RElbowRoll': 0.3, 'LElbowYaw': -1.4,
         'RElbowYaw': 1.4, 'LHipPitch': -0.5, 'RHipPitch': -0.5, 'LKneePitch': 1.0,
         'RKneePitch': 1.0, 'LAnklePitch': -0.5, 'RAnklePitch': -0.5}

#: Target postures by name (joint overrides on top of READY).
TARGETS: Dict[str, Dict[str, float]] = {
    'right_hand_up': {'RShoulderPitch': -1.45, 'RShoulderRoll': -0.15, 'RElbowRoll': 0.1,
                      'LShoulderPitch': 1.45, 'LShoulderRoll': 0.15, 'LElbowRoll': -0.4},
    'both_arms_up': {'RShoulderPitch': -1.45, 'RShoulderRoll': -0.15, 'RElbowRoll': 0.1,
                     'LShoulderPitch': -1.45, 'LShoulderRoll': 0.15, 'LElbowRoll': -0.1},
    'crouch': {'LHipPitch': -1.0, 'RHipPitch': -1.0, 'LKneePitch': 2.0, 'RKneePitch': 2.0,
               'LAnklePitch': -1.05, 'RAnklePitch': -1.05, 'LShoulderPitch': 0.2,
               'RShoulderPitch': 0.2},
}
BRANCHES: Tuple[str, ...] = ('right_hand_up', 'both_arms_up', 'crouch')

#: The side excursion off the start: left arm raised sideways.
SIDE = {'LShoulderRoll': 1.2, 'LShoulderPitch': 0.6, 'LElbowRoll': -0.2}

#: (prefix length, branch length) per lattice size.
SIZES = {13: (2, 3), 20: (6, 4)}


class InvalidPolicyError(ValueError):
    """A policy does not fit the task (shape, range, or non-finite values)."""


@dataclass(frozen=True)
class LatticeSpec:
    """The discrete structure: posture names and joint vectors, intended successors."""

    names: Tuple[str, ...]
    postures: np.ndarray      # (S, J) joint vectors
    successors: np.ndarray    # (S, A) intended next state per action
    start: int
    targets: Dict[str, int]   # branch end per target name

    @property
    def n_states(self) -> int:
        """Number of postures."""
        return len(self.names)


def build_lattice(n_states: int = 13) -> LatticeSpec:
    """The 13- or 20-posture lattice (see the module docstring)."""
    if n_states not in SIZES:
        raise ValueError(f'n_states must be one of {sorted(SIZES)}, got {n_states}')
    n_prefix, n_branch = SIZES[n_states]
    q_start, q_ready = posture(), posture(READY)
    names: List[str] = ['start']
    qs: List[np.ndarray] = [q_start]
    for i in range(1, n_prefix + 1):
        names.append('ready' if i == n_prefix else f'prefix{i}')
        qs.append(q_start + i / n_prefix * (q_ready - q_start))
    ready = n_prefix
    first: Dict[str, int] = {}
    for name in BRANCHES:
        q_end = posture(TARGETS[name], base=_merged(READY))
        first[name] = len(names)
        for i in range(1, n_branch + 1):
            names.append(name if i == n_branch else f'{name}{i}')
            qs.append(q_ready + i / n_branch * (q_end - q_ready))
    side = len(names)
    names.append('side')
    qs.append(posture(SIDE))
    succ = np.zeros((len(names), N_ACTIONS), dtype=int)
    succ[0] = (1, side, 0)
    for i in range(1, n_prefix):
        succ[i] = (i + 1, i - 1, i)
    succ[ready] = [first[b] for b in BRANCHES]
    for name in BRANCHES:
        for i in range(n_branch):
            s = first[name] + i
            fwd = s + 1 if i < n_branch - 1 else s
            succ[s] = (fwd, s - 1 if i > 0 else ready, s)
    succ[side] = (0, side, side)
    targets = {b: first[b] + n_branch - 1 for b in BRANCHES}
    return LatticeSpec(tuple(names), np.array(qs), succ, 0, targets)


def _merged(overrides: Dict[str, float]) -> Dict[str, float]:
    out = dict(STAND)
    out.update(overrides)
    return out


def _breadth_first(neighbours, start: int) -> np.ndarray:
    """Distances (in actions) from start; -1 where unreachable. neighbours[s]: successors."""
    dist = np.full(len(neighbours), -1)
    dist[start] = 0
    frontier = [start]
    while frontier:
        nxt = []
        for s in frontier:
            for s2 in neighbours[s]:
                if dist[s2] < 0:
                    dist[s2] = dist[s] + 1
                    nxt.append(int(s2))
        frontier = nxt
    return dist


def shortest_path_lengths(successors: np.ndarray, start: int) -> np.ndarray:
    """Breadth-first distances (in actions) from start over the intended successors."""
    return _breadth_first(successors, start)


def model_shortest_path(transitions: np.ndarray, start: int, threshold: float = 0.0) -> np.ndarray:
    """Distances from start over a transition model P[a, s, s'] (edges where P > threshold)."""
    reach = (transitions > threshold).any(axis=0)
    return _breadth_first([np.nonzero(row)[0] for row in reach], start)


def check_tabular_policy(policy, n_states: int, n_actions: int) -> np.ndarray:
    """A tabular policy as an int array (S,), or InvalidPolicyError naming what is wrong."""
    arr = np.asarray(policy)
    if arr.dtype == object or not np.issubdtype(arr.dtype, np.number):
        raise InvalidPolicyError(f'policy must be numeric action indices, got dtype {arr.dtype}')
    if arr.shape != (n_states,):
        raise InvalidPolicyError(f'policy must have shape ({n_states},), got {arr.shape}')
    if not np.all(np.isfinite(arr)):
        raise InvalidPolicyError('policy holds NaN or infinite entries')
    if np.any(arr != np.round(arr)):
        raise InvalidPolicyError('policy must hold integer action indices')
    arr = arr.astype(int)
    if np.any((arr < 0) | (arr >= n_actions)):
        bad = int(np.nonzero((arr < 0) | (arr >= n_actions))[0][0])
        raise InvalidPolicyError(f'policy action {int(arr[bad])} in state {bad} is outside '
                                 f'[0, {n_actions})')
    return arr


@dataclass(frozen=True)
class ActionNoise:
    """How an action is executed: ramp and hold times, motor stiffness and set-point noise."""

    move_time: float = 0.25
    settle_time: float = 0.15
    torque_low: float = 0.3
    leg_torque_low: float = 0.7
    setpoint_sigma: float = 0.02


@dataclass
class LatticeRun:
    """One executed demonstration: visited states, features and what went wrong."""

    states: np.ndarray
    y: np.ndarray
    actions: np.ndarray
    falls: int = 0
    failed_moves: int = 0
    error: Optional[str] = None
    sim_time: float = 0.0
    wall_time: float = 0.0
    joint_trace: List[np.ndarray] = field(default_factory=list)

    @property
    def ok(self) -> bool:
        """True when the simulation did not blow up."""
        return self.error is None


Perturb = Callable[[Humanoid, int], None]


class PostureLattice:
    """A posture-lattice world implementing the discrete-world protocol of GridWorld."""

    n_actions = N_ACTIONS

    def __init__(self, n_states: int = 13, target: str = 'right_hand_up', gamma: float = 0.95,
                 demo_actions: int = 10, noise: ActionNoise = ActionNoise(),
                 sim: SimConfig = SimConfig(), reference_triplets_per_pair: int = 30,
                 reference_seed: int = 12345, utility_sharpness: float = 4.0,
                 robot: Optional[Humanoid] = None):
        """Build the lattice and the robot (DIRECT); the reference model is built lazily.

        target: a branch end of TARGETS (the paper's kind of task), or any other posture of
        the lattice (e.g. 'ready'), where the hidden utility then peaks.
        """
        if demo_actions < 1:
            raise ValueError('demo_actions must be at least 1')
        self.spec = build_lattice(n_states)
        if target not in self.spec.names:
            raise ValueError(f'target must be one of {sorted(TARGETS)} or another posture of '
                             f'the lattice {list(self.spec.names)}, got {target!r}')
        self.n_states = self.spec.n_states
        self.start = self.spec.start
        self.target_name = target
        self.target = self.spec.names.index(target)
        self.gamma = float(gamma)
        self.demo_actions = int(demo_actions)
        self.horizon = self.demo_actions + 1  # states s_0 .. s_10 of a 10-action run
        self.noise = noise
        self.features = np.eye(self.n_states)
        self.w_star = true_weights(self.spec, self.target, utility_sharpness)
        self.utility_scale = float(self.w_star @ self.flawless_features())
        self.robot = robot if robot is not None else Humanoid(sim)
        self.reference_triplets_per_pair = reference_triplets_per_pair
        self.reference_seed = reference_seed
        self._reference: Optional[np.ndarray] = None
        self._optimal_value: Optional[float] = None
        self.sim_steps = 0
        self.blowups = 0
        self.last_run: Optional[LatticeRun] = None

    # -- physics -------------------------------------------------------------------------
    def read_state(self, q: np.ndarray) -> int:
        """The lattice posture nearest (joint space) to measured joint angles q."""
        return int(np.argmin(np.linalg.norm(self.spec.postures - q, axis=1)))

    def _execute(self, s: int, a: int, rng: np.random.Generator,
                 recorder: Optional[Recorder] = None) -> Tuple[int, str]:
        """Drive from the robot's current state toward the intended successor of (s, a)."""
        robot = self.robot
        goal = self.spec.postures[self.spec.successors[s, a]]
        moving = np.abs(goal - robot.target) > 1e-6
        u = rng.random()
        low = np.where(LEG_JOINTS, self.noise.leg_torque_low, self.noise.torque_low)
        scale = np.where(moving, low + (1.0 - low) * u, 1.0)
        noisy_goal = goal + rng.normal(0.0, self.noise.setpoint_sigma, goal.shape) * moving
        steps0 = robot.steps
        status = move(robot, noisy_goal, self.noise.move_time, self.noise.settle_time, scale,
                      recorder)
        self.sim_steps += robot.steps - steps0
        if status == 'fallen':
            robot.place(self.spec.postures[self.start])
            return self.start, status
        s2 = self.read_state(robot.check_joints())
        # hold the posture reached, with full stiffness, as the next move's starting point
        robot.command(self.spec.postures[s2])
        return s2, status

    def step(self, state: int, action: int, rng: np.random.Generator) -> int:
        """One transition in simulation: place the robot at posture `state`, do `action`."""
        if not (0 <= int(state) < self.n_states and 0 <= int(action) < self.n_actions):
            raise ValueError(f'state {state} or action {action} out of range')
        self.robot.place(self.spec.postures[int(state)])
        try:
            s2, _ = self._execute(int(state), int(action), rng)
        except SimulationError:
            self.robot.rebuild()
            self.blowups += 1
            return int(state)
        return s2

    def random_triplets(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """n (s, a, s') triplets from uniformly random states and actions, executed in sim."""
        s = rng.integers(self.n_states, size=n)
        a = rng.integers(self.n_actions, size=n)
        s2 = np.array([self.step(int(si), int(ai), rng) for si, ai in zip(s, a)], dtype=int)
        return np.stack([s, a, s2], axis=1).reshape(n, 3)

    def run(self, policy, rng: np.random.Generator, perturb: Optional[Perturb] = None,
            record_joints: bool = False, recorder: Optional[Recorder] = None) -> LatticeRun:
        """Execute a tabular policy for demo_actions from the start; never raises on physics.

        ``perturb(robot, t)`` (optional) is called before action t, e.g. to push the robot;
        ``recorder(robot)`` after every control tick (see ``render.FrameRecorder``).
        A blow-up ends the run early with ``error`` set; y covers the states reached so far.
        """
        policy = check_tabular_policy(policy, self.n_states, self.n_actions)
        t0 = time.perf_counter()
        robot = self.robot
        sim0 = robot.sim_time
        robot.place(self.spec.postures[self.start])
        states, actions, trace = [self.start], [], []
        falls = failed = 0
        error = None
        s = self.start
        for t in range(self.demo_actions):
            a = int(policy[s])
            try:
                if perturb is not None:
                    perturb(robot, t)
                    robot.check()
                s2, status = self._execute(s, a, rng, recorder)
            except SimulationError as exc:
                error = f'simulation blew up at action {t}: {exc}'
                robot.rebuild()
                self.blowups += 1
                break
            falls += status == 'fallen'
            failed += s2 != self.spec.successors[s, a]
            if record_joints:
                trace.append(robot.joint_positions())
            states.append(s2)
            actions.append(a)
            s = s2
        states_arr = np.array(states, dtype=int)
        result = LatticeRun(states_arr, discounted_features(states_arr, self.features, self.gamma),
                            np.array(actions, dtype=int), falls, failed, error,
                            robot.sim_time - sim0, time.perf_counter() - t0, trace)
        self.last_run = result
        return result

    def demonstrate(self, policy, rng: np.random.Generator) -> np.ndarray:
        """Features of one executed run (see ``run`` for the full result)."""
        return self.run(policy, rng).y

    # -- the hidden truth ----------------------------------------------------------------
    def flawless_features(self) -> np.ndarray:
        """Features of the shortest demonstration toward the target if no move ever failed."""
        policy, states = self.intended_policy(), [self.start]
        for _ in range(self.demo_actions):
            states.append(int(self.spec.successors[states[-1], policy[states[-1]]]))
        return discounted_features(np.array(states), self.features, self.gamma)

    def true_utility(self, y: np.ndarray) -> float:
        """The hidden utility a scripted user judges by: <w*, y> on a [0, 1] scale.

        Scaled so that the flawless shortest demonstration scores 1 (a posture far from the
        target scores 0): with the target reachable only late in a 10-action run, <w*, y>
        itself spans a small range (about 0.06 on 20 postures), and a user of competence
        M_E = 0.25 on that raw scale could not tell a run that reached the target from one
        that never left the start. As pf_method.md does for the cartpole and the bicycle,
        the scripted user applies its noise model to gaps of the utility scaled to [0, 1].
        """
        return float(self.w_star @ y) / self.utility_scale

    def reference_model(self) -> np.ndarray:
        """The evaluator's transition model: many simulated triplets per (s, a), fixed seed.

        Built once (cached) from ``reference_triplets_per_pair`` executions of every pair; it
        is the ground truth for ``policy_value`` only and is never shown to the learner.
        """
        if self._reference is None:
            rng = np.random.default_rng(self.reference_seed)
            k = self.reference_triplets_per_pair
            rows = []
            for s in range(self.n_states):
                for a in range(self.n_actions):
                    rows.extend((s, a, self.step(s, a, rng)) for _ in range(k))
            self._reference = estimate_transitions(np.array(rows), self.n_states,
                                                   self.n_actions)
        return self._reference

    def set_reference_model(self, transitions: np.ndarray) -> None:
        """Install a precomputed reference model (e.g. shared across benchmark seeds)."""
        transitions = np.asarray(transitions, dtype=float)
        if transitions.shape != (self.n_actions, self.n_states, self.n_states):
            raise ValueError(f'reference model must have shape '
                             f'{(self.n_actions, self.n_states, self.n_states)}')
        self._reference = transitions
        self._optimal_value = None

    def policy_value(self, policy) -> float:
        """Expected true utility of a policy under the reference model (a documented estimate:
        the physics is not exactly Markov in the lattice state)."""
        policy = check_tabular_policy(policy, self.n_states, self.n_actions)
        return self.true_utility(expected_features(self.reference_model(), policy, self.start,
                                                   self.features, self.gamma, self.horizon))

    def random_policy_value(self) -> float:
        """Expected true utility of the uniformly random policy under the reference model."""
        mu = occupancy(self.reference_model().mean(axis=0), self.start, self.gamma,
                       self.horizon)
        return self.true_utility(mu @ self.features)

    def optimal_value(self) -> float:
        """Expected true utility of the best policy for w* under the reference model."""
        if self._optimal_value is None:
            best = self.optimal_policy()
            self._optimal_value = self.policy_value(best)
        return self._optimal_value

    def optimal_policy(self) -> np.ndarray:
        """Policy iteration for w* on the reference model."""
        return policy_iteration(self.reference_model(), self.features @ self.w_star, self.gamma)

    def intended_policy(self) -> np.ndarray:
        """The shortest-path policy toward the target on the intended successors."""
        dist_to = _distances_to(self.spec.successors, self.target)
        best = np.argmin(dist_to[self.spec.successors], axis=1)
        return best.astype(int)

    def close(self) -> None:
        """Release the simulator."""
        self.robot.close()


class ReplayLattice:
    """A lattice whose moves are drawn from its reference model instead of the physics.

    Fast (no simulation), for many seeds or any target: the same hidden utility and evaluator
    as the wrapped PostureLattice, with a Markov model in place of the robot. The physics is
    not exactly Markov in the lattice state, so results differ a little from the real world.
    """

    def __init__(self, world: PostureLattice):
        self.world = world
        self.model = world.reference_model()
        for name in ('n_states', 'n_actions', 'start', 'gamma', 'horizon', 'features',
                     'true_utility', 'policy_value', 'random_policy_value', 'optimal_value'):
            setattr(self, name, getattr(world, name))

    def _next(self, s: np.ndarray, a: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        cum = np.cumsum(self.model[a, s], axis=-1)
        return np.minimum((rng.random((len(s), 1)) > cum).sum(axis=-1), self.n_states - 1)

    def random_triplets(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """n (s, a, s') triplets from uniformly random states and actions."""
        s = rng.integers(self.n_states, size=n)
        a = rng.integers(self.n_actions, size=n)
        return np.stack([s, a, self._next(s, a, rng)], axis=1)

    def demonstrate(self, policy, rng: np.random.Generator) -> np.ndarray:
        """Features of one run of the policy from the start, moves drawn from the model."""
        policy = check_tabular_policy(policy, self.n_states, self.n_actions)
        states = [self.start]
        for _ in range(self.world.demo_actions):
            s = np.array([states[-1]])
            states.append(int(self._next(s, policy[s], rng)[0]))
        return discounted_features(np.array(states), self.features, self.gamma)

    def close(self) -> None:
        """Release the wrapped world's simulator."""
        self.world.close()


def _distances_to(successors: np.ndarray, goal: int) -> np.ndarray:
    """Distances (in actions) from every state to goal over the intended successors."""
    n = successors.shape[0]
    big = n + 1
    dist = np.full(n, big)
    dist[goal] = 0
    for _ in range(n):
        dist = np.minimum(dist, 1 + dist[successors].min(axis=1))
        dist[goal] = 0
    return dist


def true_weights(spec: LatticeSpec, target: int, sharpness: float = 4.0) -> np.ndarray:
    """Hidden utility weights: closeness c = 1 - d / d_max of each posture to the target in
    joint space (1 at the target, 0 at the farthest posture), raised to ``sharpness`` (a
    person cares mostly about the target itself, a little about getting close), normalised
    to unit length."""
    if not sharpness > 0:
        raise ValueError('sharpness must be positive')
    d = np.linalg.norm(spec.postures - spec.postures[target], axis=1)
    w = (1.0 - d / d.max()) ** sharpness
    return w / np.linalg.norm(w)
