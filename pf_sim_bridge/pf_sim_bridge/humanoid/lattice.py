"""
Posture-lattice tasks on the simulated humanoid: the paper's Nao experiment in physics.

The lattice itself (postures, actions, hidden utility) is defined in ``lattice_spec``.
An action ramps the PD set-points from the current set-point to the next posture and holds
it; its motors get a random stiffness for that move (the moving joints' torque limit is
scaled by a factor drawn in [torque_low, 1]), and each set-point gets a small random error.
The posture reached is read back from the simulated joints as the nearest lattice posture,
so a weak move under gravity can fail (stay, or stop between postures); a fall puts the robot
back on its feet at the start. Features: discounted time in each posture over the 11 states
of a 10-action demonstration (weights summing to 1). Policies are tables (T, S) of actions
over time (``pf_ros.mdp``). Hidden true utility for scripted users: graded by joint-space
closeness of each posture to the target posture (the target itself scores highest, see
``lattice_spec.true_weights``). The evaluator scores policies on a reference model of many
simulated moves per (posture, action), never shown to the learner.
"""
from dataclasses import dataclass, field
import hashlib
import json
import math
import time
from typing import Callable, List, Optional, Tuple

import numpy as np

from pf_ros.mdp import action_at, check_policy, discounted_features, estimate_transitions
from pf_ros.mdp import expected_features, occupancy, optimal_tables
from pf_sim_bridge.humanoid.lattice_spec import (build_lattice, intended_policy, LEG_JOINTS,
                                                 N_ACTIONS, TARGETS, true_weights)
from pf_sim_bridge.humanoid.robot import Humanoid, move, Recorder, SimConfig, SimulationError
from pf_sim_bridge.package_data import package_file
from pf_sim_bridge.world import run_triplets


#: The reference models recorded by scripts/record_lattice_reference.py, one per lattice size,
#: each under the fingerprint of the physics it was simulated with.
RECORDED_REFERENCE = package_file('data', 'lattice_reference.json')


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
    utility: float = 0.0

    @property
    def triplets(self) -> np.ndarray:
        """Return the (s, a, s') moves the run made (a fall's move leads to the start)."""
        return run_triplets(self.states, self.actions)

    @property
    def ok(self) -> bool:
        """Return True when the simulation did not blow up."""
        return self.error is None


Perturb = Callable[[Humanoid, int], None]


class PostureLattice:
    """A posture-lattice world implementing the discrete-world protocol of GridWorld."""

    n_actions = N_ACTIONS

    def __init__(self, n_states: int = 13, target: str = 'right_hand_up', gamma: float = 0.95,
                 demo_actions: int = 10, noise: ActionNoise = ActionNoise(),
                 sim: SimConfig = SimConfig(), reference_triplets_per_pair: int = 30,
                 reference_seed: int = 12345, utility_sharpness: float = 4.0,
                 robot: Optional[Humanoid] = None, use_recorded: bool = True):
        """
        Build the lattice and the robot (DIRECT); the reference model is built lazily.

        target: a branch end of TARGETS (the paper's kind of task), or any other posture of
        the lattice (e.g. 'ready'), where the hidden utility then peaks. use_recorded: take
        the reference model from RECORDED_REFERENCE when it was recorded with this physics
        (instant), instead of simulating it (about a minute on 13 postures).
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
        self.utility_sharpness = float(utility_sharpness)
        self.w_star = true_weights(self.spec, self.target, utility_sharpness)
        self.utility_scale = float(self.w_star @ self.flawless_features())
        self.robot = robot if robot is not None else Humanoid(sim)
        self.reference_triplets_per_pair = reference_triplets_per_pair
        self.reference_seed = reference_seed
        self.use_recorded = bool(use_recorded)
        self._reference: Optional[np.ndarray] = None
        self._reference_rows: Optional[Tuple[np.random.Generator, list]] = None
        self._optimal_value: Optional[float] = None
        self.sim_steps = 0
        self.blowups = 0
        self.last_run: Optional[LatticeRun] = None

    # -- physics -------------------------------------------------------------------------
    def read_state(self, q: np.ndarray) -> int:
        """Return the lattice posture nearest (joint space) to measured joint angles q."""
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
        """Draw n (s, a, s') triplets from uniformly random states and actions, executed in sim."""
        s = rng.integers(self.n_states, size=n)
        a = rng.integers(self.n_actions, size=n)
        s2 = np.array([self.step(int(si), int(ai), rng) for si, ai in zip(s, a)], dtype=int)
        return np.stack([s, a, s2], axis=1).reshape(n, 3)

    def run(self, policy, rng: np.random.Generator, perturb: Optional[Perturb] = None,
            record_joints: bool = False, recorder: Optional[Recorder] = None) -> LatticeRun:
        """
        Execute a tabular policy for demo_actions from the start; never raises on physics.

        ``perturb(robot, t)`` (optional) is called before action t, e.g. to push the robot;
        ``recorder(robot)`` after every control tick (see ``render.FrameRecorder``).
        A blow-up ends the run early with ``error`` set; y covers the states reached so far.
        """
        table = check_policy(policy, self.n_states, self.n_actions)
        t0 = time.perf_counter()
        robot = self.robot
        sim0 = robot.sim_time
        robot.place(self.spec.postures[self.start])
        states, actions, trace = [self.start], [], []
        falls = failed = 0
        error = None
        s = self.start
        for t in range(self.demo_actions):
            a = action_at(table, t, s)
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
        y = discounted_features(states_arr, self.features, self.gamma)
        result = LatticeRun(states_arr, y, np.array(actions, dtype=int), falls, failed, error,
                            robot.sim_time - sim0, time.perf_counter() - t0, trace,
                            self.true_utility(y))
        self.last_run = result
        return result

    def describe(self, run: LatticeRun) -> str:
        """Return the postures a run took, in order, for a terminal (``views.postures``)."""
        from pf_sim_bridge.views import postures
        return postures(self.spec.names, run.states, run.falls)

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
        """
        Return the hidden utility a scripted user judges by: <w*, y> on a [0, 1] scale.

        Scaled so that the flawless shortest demonstration scores 1 (a posture far from the
        target scores 0): with the target reachable only late in a 10-action run, <w*, y>
        itself spans a small range (about 0.06 on 20 postures), and a user of competence
        M_E = 0.25 on that raw scale could not tell a run that reached the target from one
        that never left the start. As pf_method.md does for the cartpole and the bicycle,
        the scripted user applies its noise model to gaps of the utility scaled to [0, 1].
        """
        return float(self.w_star @ y) / self.utility_scale

    def target_family(self) -> Tuple[np.ndarray, np.ndarray]:
        """
        Return every posture but the start's hidden utility (K, S) and log prior weights (K,).

        Uniform: what `--targets all` draws from, for a bound.
        """
        targets = [t for t in range(self.n_states) if t != self.start]
        weights = np.array([true_weights(self.spec, t, self.utility_sharpness) for t in targets])
        return weights, np.full(len(targets), -np.log(len(targets)))

    def reference_model(self) -> np.ndarray:
        """
        Return the evaluator's transition model: many simulated triplets per (s, a), fixed seed.

        Built once (cached) from ``reference_triplets_per_pair`` executions of every pair; it
        is the ground truth for ``policy_value`` only and is never shown to the learner.
        """
        self.build_reference()
        return self._reference

    def build_reference(self, budget_s: float = math.inf) -> bool:
        """
        Run more of the reference model's simulated moves, for about ``budget_s``.

        Return True once the model is built. In chunks, an executor builds it between
        demonstrations instead of making the first recommendation's score wait for it; the
        moves and their random draws are the same however it is chunked.
        """
        if self._reference is not None:
            return True
        if self._reference_rows is None:
            recorded = self.recorded_reference() if self.use_recorded else None
            if recorded is not None:
                self.set_reference_model(recorded)
                return True
            self._reference_rows = (np.random.default_rng(self.reference_seed), [])
        rng, rows = self._reference_rows
        k = self.reference_triplets_per_pair
        total = self.n_states * self.n_actions * k
        t0 = time.perf_counter()
        while len(rows) < total:
            s, a = divmod(len(rows) // k, self.n_actions)
            rows.append((s, a, self.step(s, a, rng)))
            if time.perf_counter() - t0 >= budget_s:
                break
        if len(rows) < total:
            return False
        self._reference = estimate_transitions(np.array(rows), self.n_states, self.n_actions)
        self._reference_rows = None
        return True

    def fingerprint(self) -> str:
        """Return a key of everything that shapes the lattice's physics and its reference."""
        text = repr((self.n_states, self.noise, self.robot.config, self.spec.postures.round(6),
                     self.reference_triplets_per_pair, self.reference_seed))
        return hashlib.sha1(text.encode()).hexdigest()[:12]

    def recorded_reference(self) -> Optional[np.ndarray]:
        """
        Return the reference model recorded with this lattice's physics, or None.

        None as well for an unreadable or malformed recording: the model is then simulated.
        """
        shape = (self.n_actions, self.n_states, self.n_states)
        try:
            with open(RECORDED_REFERENCE) as f:
                record = json.load(f)[str(self.n_states)]
            if record['fingerprint'] != self.fingerprint():
                return None
            model = np.asarray(record['transitions'], dtype=float)
        except (OSError, ValueError, KeyError, TypeError):
            return None
        return model if model.shape == shape else None

    def set_reference_model(self, transitions: np.ndarray) -> None:
        """Install a precomputed reference model (e.g. shared across benchmark seeds)."""
        transitions = np.asarray(transitions, dtype=float)
        if transitions.shape != (self.n_actions, self.n_states, self.n_states):
            raise ValueError(f'reference model must have shape '
                             f'{(self.n_actions, self.n_states, self.n_states)}')
        self._reference = transitions
        self._optimal_value = None

    def policy_value(self, policy) -> float:
        """
        Return the expected true utility of a policy under the reference model.

        (A documented estimate: the physics is not exactly Markov in the lattice state.)
        """
        table = check_policy(policy, self.n_states, self.n_actions)
        return self.true_utility(expected_features(self.reference_model(), table, self.start,
                                                   self.features, self.gamma, self.horizon))

    def random_policy_value(self) -> float:
        """Return the uniformly random policy's expected true utility under the reference model."""
        mu = occupancy(self.reference_model().mean(axis=0), self.start, self.gamma,
                       self.horizon)
        return self.true_utility(mu @ self.features)

    def optimal_value(self) -> float:
        """Return the expected true utility of the best policy for w* under the reference model."""
        if self._optimal_value is None:
            best = self.optimal_policy()
            self._optimal_value = self.policy_value(best)
        return self._optimal_value

    def optimal_policy(self) -> np.ndarray:
        """Return the best policy table for w* on the reference model (backward induction)."""
        reward = (self.features @ self.w_star)[None]
        return optimal_tables(self.reference_model(), reward, self.gamma, self.horizon)[0]

    def intended_policy(self) -> np.ndarray:
        """Return the shortest-path policy toward the target on the intended successors."""
        return intended_policy(self.spec, self.target)

    def close(self) -> None:
        """Release the simulator."""
        self.robot.close()
