"""
Continuous tasks on the humanoid: oscillator policies, bump features, hidden true utilities.

Policy (a parameter vector theta in [-1, 1]^22, optimised by CMA-ES on the learner's side):
seven joints (right and left ShoulderPitch, ShoulderRoll, ElbowRoll, and a torso lean through
both HipPitch joints, compensated at the ankles) follow sinusoids

    q_j(t) = mid_j + half_j * clip(offset_j + amp_j * sin(2 pi f t + pi phase_j), -1, 1)

with theta = (offset[7], amp[7], phase[7], freq), f = 0.25 .. 1.75 Hz, mid/half the centre and
half-width of each joint's task range (``OSC_RANGES``). A demonstration lasts ``duration``
simulated seconds from the standing posture.

Features (D = 23, in the unit ball): discounted Gaussian bumps (weights summing to 1 over the
samples) over where the right hand (9 bumps on a height x lateral grid), the left hand (9) and
the head (3: leaning back, upright, forward) go, relative to the robot's start frame, plus
two physical terms: the discounted time fallen and the mean normalised effort.

Hidden true utilities (in [0, 1], computed from the raw trajectory, never from the features):
``reach`` fraction of time the right hand is above the top of the head; ``wave`` right hand
above the shoulder while moving sideways (speed saturating at 0.4 m/s); ``balance`` forward
reach of both hands while the torso stays upright (0 once fallen).

Each task's optimum (1 on the normalised scale of queries to success) is the best true utility
found by a long CMA-ES run directly on the hidden utility, on the executor's robot; it is
recorded once in ``data/humanoid_optima.json`` with the command that produced it
(``scripts/humanoid_optimum.sh``), beside the mean utility of uniformly random parameters (0).
"""
from dataclasses import dataclass, field
import json
import math
import time
from typing import Dict, List, Optional, Tuple

import numpy as np
import pybullet as p

from pf_ros.mdp import InvalidPolicyError, PolicyShapeError
from pf_sim_bridge.humanoid.robot import Humanoid, JOINT_NAMES, MAX_TORQUE, posture, Recorder
from pf_sim_bridge.humanoid.robot import SimConfig, SimulationError
from pf_sim_bridge.package_data import package_file
from pf_sim_bridge.policy_value import SeededValue

#: Oscillated joints and their task ranges (rad); 'TorsoLean' drives both HipPitch joints.
OSC_RANGES: Tuple[Tuple[str, float, float], ...] = (
    ('RShoulderPitch', -1.6, 1.6), ('RShoulderRoll', -1.2, 0.25), ('RElbowRoll', 0.05, 1.5),
    ('LShoulderPitch', -1.6, 1.6), ('LShoulderRoll', -0.25, 1.2), ('LElbowRoll', -1.5, -0.05),
    ('TorsoLean', -0.35, 0.35),
)
N_OSC = len(OSC_RANGES)
N_PARAMS = 3 * N_OSC + 1
TASKS = ('reach', 'wave', 'balance')
#: the name a Candidate's ``parameterisation`` gives this policy family
PARAMETERISATION = f'nao_oscillator_{N_PARAMS}'

_HAND_Z = (-0.15, 0.05, 0.25)     # bump centres, height above the torso origin (m)
_HAND_Y = (-0.05, 0.12, 0.25)     # lateral, outward from the body's midline (m)
_HEAD_X = (-0.06, 0.0, 0.06)      # head forward of its start position (m)
_SIGMA = 0.08
_HEAD_SIGMA = 0.03
N_FEATURES = 2 * len(_HAND_Z) * len(_HAND_Y) + len(_HEAD_X) + 2

_J = {n: i for i, n in enumerate(JOINT_NAMES)}
_R_HAND, _L_HAND, _HEAD = _J['RHand'], _J['LHand'], _J['HeadPitch']
_R_SHOULDER = _J['RShoulderPitch']
#: the recorded optimum and random-policy value of each task (scripts/humanoid_optimum.sh)
OPTIMA_PATH = package_file('data', 'humanoid_optima.json')


def check_params(theta, n_params: int = N_PARAMS) -> np.ndarray:
    """Return a parameter vector as floats (n_params,) in [-1, 1], or InvalidPolicyError."""
    arr = np.asarray(theta)
    if arr.dtype == object or not np.issubdtype(arr.dtype, np.number):
        raise InvalidPolicyError(f'parameters must be numbers, got dtype {arr.dtype}')
    if arr.shape != (n_params,):
        raise PolicyShapeError(f'parameters must have shape ({n_params},), got {arr.shape}')
    arr = arr.astype(float)
    if not np.all(np.isfinite(arr)):
        raise InvalidPolicyError('parameters hold NaN or infinite entries')
    if np.any(np.abs(arr) > 1.0):
        i = int(np.argmax(np.abs(arr)))
        raise InvalidPolicyError(f'parameter {i} = {arr[i]:.3g} is outside [-1, 1]')
    return arr


def joint_targets(theta: np.ndarray, t: float) -> np.ndarray:
    """Return the full joint set-point vector at time t for (checked) parameters theta."""
    offset, amp, phase = theta[:N_OSC], theta[N_OSC:2 * N_OSC], theta[2 * N_OSC:3 * N_OSC]
    freq = 0.25 + 0.75 * (theta[-1] + 1.0)
    u = np.clip(offset + amp * np.sin(2 * math.pi * freq * t + math.pi * phase), -1.0, 1.0)
    values: Dict[str, float] = {}
    for (name, lo, hi), uj in zip(OSC_RANGES, u):
        mid, half = (lo + hi) / 2, (hi - lo) / 2
        values[name] = mid + half * float(uj)
    lean = values.pop('TorsoLean')
    q = posture(values)
    for side in 'LR':
        q[_J[side + 'HipPitch']] += lean
        q[_J[side + 'AnklePitch']] -= 0.5 * lean
    return q


@dataclass
class Trajectory:
    """Raw samples of one demonstration, in the robot's start frame (m, s)."""

    t: List[float] = field(default_factory=list)
    r_hand: List[np.ndarray] = field(default_factory=list)
    l_hand: List[np.ndarray] = field(default_factory=list)
    head: List[np.ndarray] = field(default_factory=list)
    r_shoulder: List[np.ndarray] = field(default_factory=list)
    tilt_deg: List[float] = field(default_factory=list)
    effort: List[float] = field(default_factory=list)
    fallen: List[bool] = field(default_factory=list)

    def arrays(self) -> Dict[str, np.ndarray]:
        """Return the samples as numpy arrays."""
        return {k: np.asarray(v, dtype=float) for k, v in self.__dict__.items()}


@dataclass
class ContinuousRun:
    """One executed demonstration of a continuous task."""

    y: np.ndarray
    trajectory: Trajectory
    fell: bool = False
    error: Optional[str] = None
    sim_time: float = 0.0
    wall_time: float = 0.0
    utility: float = 0.0  # the task's hidden true utility of this run

    @property
    def ok(self) -> bool:
        """Return True when the simulation did not blow up."""
        return self.error is None

    @property
    def length(self) -> int:
        """Return the control ticks of the motion."""
        return len(self.trajectory.t)

    @property
    def falls(self) -> int:
        """Return 1 when the robot fell during the run (as a lattice run counts them)."""
        return int(self.fell)


def bump_features(traj: Trajectory, gamma_per_s: float) -> np.ndarray:
    """Discounted Gaussian-bump features of a trajectory (see the module docstring)."""
    a = traj.arrays()
    n = len(a['t'])
    if n == 0:
        return np.zeros(N_FEATURES)
    disc = gamma_per_s ** a['t']
    disc = disc / disc.sum()
    rows = []
    for key, sign in (('r_hand', -1.0), ('l_hand', 1.0)):
        pos = a[key]
        z, y = pos[:, 2][:, None, None], sign * pos[:, 1][:, None, None]
        cz, cy = np.array(_HAND_Z)[None, :, None], np.array(_HAND_Y)[None, None, :]
        b = np.exp(-((z - cz) ** 2 + (y - cy) ** 2) / (2 * _SIGMA ** 2)).reshape(n, -1)
        rows.append(b / np.maximum(1.0, b.sum(axis=1, keepdims=True)))
    hx = a['head'][:, 0][:, None] - a['head'][0, 0]
    b = np.exp(-(hx - np.array(_HEAD_X)[None]) ** 2 / (2 * _HEAD_SIGMA ** 2))
    rows.append(b / np.maximum(1.0, b.sum(axis=1, keepdims=True)))
    rows.append(np.stack([a['fallen'], np.clip(a['effort'], 0.0, 1.0)], axis=1))
    y = disc @ np.concatenate(rows, axis=1)
    return y / math.sqrt(4.0)  # four groups, each of norm <= 1: y in the unit ball


def true_utility(task: str, traj: Trajectory) -> float:
    """Return the hidden utility of a raw trajectory for a task, in [0, 1]."""
    a = traj.arrays()
    if len(a['t']) == 0:
        return 0.0
    upright = ~a['fallen'].astype(bool)
    if task == 'reach':
        head_top = a['head'][:, 2] + 0.09
        return float(np.mean((a['r_hand'][:, 2] > head_top) & upright))
    if task == 'wave':
        dt = np.diff(a['t'], prepend=a['t'][0] - 1e-3)
        vy = np.abs(np.diff(a['r_hand'][:, 1], prepend=a['r_hand'][0, 1])) / np.maximum(dt, 1e-6)
        high = a['r_hand'][:, 2] > a['r_shoulder'][:, 2]
        return float(np.mean(high * np.minimum(1.0, vy / 0.4) * upright))
    if task == 'balance':
        if not upright.all():
            return 0.0
        reach = 0.5 * (a['r_hand'][:, 0] + a['l_hand'][:, 0])
        steady = np.clip(1.0 - a['tilt_deg'] / 30.0, 0.0, 1.0)
        return float(np.mean(np.clip(reach / 0.25, 0.0, 1.0) * steady))
    raise ValueError(f'task must be one of {TASKS}, got {task!r}')


def recorded_optimum(task: str, duration: float) -> Dict[str, object]:
    """Return the recorded optimum of a task at a demonstration length; ValueError if none."""
    try:
        with open(OPTIMA_PATH, encoding='utf-8') as fh:
            entry = json.load(fh)['tasks'][task]
    except (OSError, ValueError, KeyError):
        entry = None
    if entry is None or abs(float(entry['duration_s']) - duration) > 1e-9:
        raise ValueError(f'no recorded optimum of {task!r} for {duration:g} s demonstrations '
                         f'in {OPTIMA_PATH}; record it with scripts/humanoid_optimum.sh')
    return entry


class ContinuousTask(SeededValue):
    """
    A continuous humanoid task: parameter vector in, features and hidden utility out.

    As a world of a scripted session or of the executor: run(theta, rng) is a demonstration,
    policy_value(theta) the mean true utility of n_eval runs from eval_seed (start phases),
    random_policy_value() and optimal_value() the recorded ends of the normalised scale.
    """

    n_eval = 3
    eval_seed = 20140621
    check_policies = staticmethod(lambda theta: check_params(theta)[None])
    parameterisations = {PARAMETERISATION: N_PARAMS}

    def __init__(self, task: str = 'reach', duration: float = 4.0, gamma_per_s: float = 0.9,
                 sim: SimConfig = SimConfig(), robot: Optional[Humanoid] = None):
        """Set up the task and its robot (DIRECT unless a robot is given)."""
        if task not in TASKS:
            raise ValueError(f'task must be one of {TASKS}, got {task!r}')
        if not duration > 0:
            raise ValueError('duration must be positive')
        self.task = task
        self.duration = float(duration)
        self.gamma_per_s = float(gamma_per_s)
        self.n_params = N_PARAMS
        self.dim = N_FEATURES
        self.bounds = (-np.ones(N_PARAMS), np.ones(N_PARAMS))
        self.robot = robot if robot is not None else Humanoid(sim)
        self.last_run: Optional[ContinuousRun] = None

    def _sample(self, traj: Trajectory, origin: np.ndarray, t: float, fallen: bool) -> None:
        robot = self.robot
        pos = robot.link_positions([_R_HAND, _L_HAND, _HEAD, _R_SHOULDER]) - origin
        torques = np.array([s[3] for s in p.getJointStates(
            robot.body, robot.joints, physicsClientId=robot.client)])
        traj.t.append(t)
        traj.r_hand.append(pos[0])
        traj.l_hand.append(pos[1])
        traj.head.append(pos[2])
        traj.r_shoulder.append(pos[3])
        traj.tilt_deg.append(robot.torso_tilt_deg())
        traj.effort.append(float(np.mean((torques / MAX_TORQUE) ** 2)))
        traj.fallen.append(fallen)

    def run(self, theta, rng: Optional[np.random.Generator] = None,
            recorder: Optional[Recorder] = None) -> ContinuousRun:
        """Execute parameters theta from the standing posture; never raises on physics."""
        theta = check_params(theta, self.n_params)
        robot = self.robot
        t0, sim0 = time.perf_counter(), robot.sim_time
        robot.place(posture())
        base, _ = robot.base_pose()
        origin = np.array([base[0], base[1], base[2]])
        traj = Trajectory()
        cfg = robot.config
        tick = cfg.time_step * cfg.control_every
        fell, error = False, None
        jitter = 0.0 if rng is None else float(rng.uniform(0.0, 1.0))
        try:
            for k in range(int(round(self.duration / tick))):
                t = (k + 1) * tick
                robot.command(joint_targets(theta, t + jitter * tick))
                robot.step(cfg.control_every)
                fell = fell or robot.check() == 'fallen'
                robot.check_joints()
                self._sample(traj, origin, t, fell)
                if recorder is not None:
                    recorder(robot)
        except SimulationError as exc:
            error = f'simulation blew up at t = {robot.sim_time - sim0:.2f} s: {exc}'
            robot.rebuild()
        y = bump_features(traj, self.gamma_per_s)
        run = ContinuousRun(y, traj, fell, error, robot.sim_time - sim0,
                            time.perf_counter() - t0, true_utility(self.task, traj))
        self.last_run = run
        return run

    def demonstrate(self, theta, rng: Optional[np.random.Generator] = None) -> np.ndarray:
        """Features of one executed run."""
        return self.run(theta, rng).y

    def describe(self, run: ContinuousRun) -> str:
        """Return where the motion's hands were and for how long, for a terminal (views)."""
        from pf_sim_bridge.views import motion
        return motion(run.trajectory.arrays(), run.fell)

    def utility_of(self, run: ContinuousRun) -> float:
        """Return the hidden true utility of an executed run (for scripted users)."""
        return true_utility(self.task, run.trajectory)

    def utilities(self, policies: np.ndarray, rng: np.random.Generator) -> np.ndarray:
        """Return the true utility of one run per row of policies (N, n_params) -> (N,)."""
        return np.array([self.run(x, rng).utility for x in policies])

    def random_policy_value(self) -> float:
        """Return the recorded mean true utility of uniformly random parameters."""
        return float(recorded_optimum(self.task, self.duration)['random_value'])

    def optimal_value(self) -> float:
        """Return the recorded optimum: the best true utility a long CMA-ES run found."""
        return float(recorded_optimum(self.task, self.duration)['optimum'])

    def close(self) -> None:
        """Release the simulator."""
        self.robot.close()


def example_params(kind: str) -> np.ndarray:
    """Hand-made parameter vectors: 'rest', 'raise_right', 'wave_right', 'reach_forward'."""
    theta = np.zeros(N_PARAMS)
    names = [n for n, _, _ in OSC_RANGES]

    def set_offset(name: str, value: float) -> None:
        theta[names.index(name)] = value

    rest = {'RShoulderPitch': 0.9, 'LShoulderPitch': 0.9, 'RShoulderRoll': 0.5,
            'LShoulderRoll': -0.5, 'RElbowRoll': -0.5, 'LElbowRoll': 0.5, 'TorsoLean': 0.0}
    for k, v in rest.items():
        set_offset(k, v)
    if kind == 'rest':
        return theta
    if kind == 'raise_right':
        set_offset('RShoulderPitch', -0.95)
        set_offset('RElbowRoll', -0.95)
        return theta
    if kind == 'wave_right':
        set_offset('RShoulderPitch', -0.7)
        set_offset('RShoulderRoll', 0.0)
        theta[N_OSC + names.index('RShoulderRoll')] = 0.8
        theta[N_OSC + names.index('RElbowRoll')] = 0.4
        theta[-1] = 0.2
        return theta
    if kind == 'reach_forward':
        set_offset('RShoulderPitch', 0.0)
        set_offset('LShoulderPitch', 0.0)
        set_offset('RElbowRoll', -0.95)
        set_offset('LElbowRoll', 0.95)
        set_offset('TorsoLean', -0.6)
        return theta
    raise ValueError(f'unknown example {kind!r}')
