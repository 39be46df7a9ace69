"""
The Nao-like humanoid in PyBullet: loading, PD position control, read-back, fall detection.

``Humanoid`` owns one PyBullet client (DIRECT by default, GUI on request where a display
exists). Postures are full joint vectors in the order of ``JOINT_NAMES`` (the published
order). The physics step is fixed (``SimConfig.time_step``); control targets are set once per
control tick, so the Python overhead per physics step stays small.
"""
from dataclasses import dataclass
import math
import os
from typing import Callable, Dict, Mapping, Optional, Sequence, Tuple

import numpy as np
import pybullet as p
import pybullet_data

from pf_sim_bridge.humanoid.facts import NAO_H25
from pf_sim_bridge.humanoid.urdf import urdf_path

JOINT_NAMES: Tuple[str, ...] = tuple(j['name'] for j in NAO_H25['joints'])
N_JOINTS = len(JOINT_NAMES)
LOWER = np.array([j['lower_rad'] for j in NAO_H25['joints']])
UPPER = np.array([j['upper_rad'] for j in NAO_H25['joints']])
MAX_TORQUE = np.array([j['max_torque_nm'] for j in NAO_H25['joints']])
MAX_VELOCITY = np.array([j['max_velocity_rad_s'] for j in NAO_H25['joints']])

#: The standing posture every task starts from: knees slightly bent, arms down at the sides.
STAND: Dict[str, float] = {
    'LShoulderPitch': 1.45, 'RShoulderPitch': 1.45, 'LShoulderRoll': 0.15,
    'RShoulderRoll': -0.15, 'LElbowYaw': -1.2, 'RElbowYaw': 1.2, 'LElbowRoll': -0.4,
    'RElbowRoll': 0.4, 'LHipPitch': -0.4, 'RHipPitch': -0.4, 'LKneePitch': 0.8,
    'RKneePitch': 0.8, 'LAnklePitch': -0.4, 'RAnklePitch': -0.4,
}

#: Torso tilt (degrees from upright) beyond which the robot counts as fallen.
FALL_TILT_DEG = 45.0


class SimulationError(RuntimeError):
    """The physics blew up (NaN state, robot through the floor, runaway velocities)."""


def posture(overrides: Optional[Mapping[str, float]] = None,
            base: Optional[Mapping[str, float]] = None) -> np.ndarray:
    """Return a joint vector: ``base`` (default STAND) with ``overrides``, clipped to limits."""
    values = dict(STAND if base is None else base)
    for name, value in (overrides or {}).items():
        if name not in JOINT_NAMES:
            raise KeyError(f'unknown joint {name!r}')
        values[name] = float(value)
    q = np.array([values.get(n, 0.0) for n in JOINT_NAMES])
    return np.clip(q, LOWER, UPPER)


@dataclass(frozen=True)
class SimConfig:
    """Physics settings. The defaults trade accuracy for speed, tested to stand for 30 s."""

    time_step: float = 1.0 / 200.0
    solver_iterations: int = 20
    position_gain: float = 0.3
    velocity_gain: float = 1.0
    friction: float = 1.0
    self_collision: bool = True
    control_every: int = 4  # physics steps per control tick


def _has_display() -> bool:
    return bool(os.environ.get('DISPLAY') or os.environ.get('WAYLAND_DISPLAY'))


class Humanoid:
    """One simulated robot on a flat floor, in its own PyBullet client."""

    def __init__(self, config: SimConfig = SimConfig(), gui: bool = False,
                 urdf: Optional[str] = None):
        """Connect (DIRECT, or GUI when asked and a display exists) and load the robot."""
        if gui and not _has_display():
            raise RuntimeError('GUI mode needs a display (DISPLAY is not set); use DIRECT')
        self.config = config
        self.gui = gui
        self.client = p.connect(p.GUI if gui else p.DIRECT)
        self._urdf = urdf or urdf_path()
        self._load()
        self.sim_time = 0.0
        self.steps = 0
        self.target = posture()
        self.place(self.target)

    def _load(self) -> None:
        """(Re)build the world in this client: floor, robot, physics settings."""
        config = self.config
        cid = self.client
        p.resetSimulation(physicsClientId=cid)
        p.setGravity(0.0, 0.0, -9.81, physicsClientId=cid)
        p.setTimeStep(config.time_step, physicsClientId=cid)
        p.setPhysicsEngineParameter(numSolverIterations=config.solver_iterations,
                                    physicsClientId=cid)
        p.setAdditionalSearchPath(pybullet_data.getDataPath(), physicsClientId=cid)
        self.plane = p.loadURDF('plane.urdf', physicsClientId=cid)
        flags = p.URDF_USE_INERTIA_FROM_FILE
        if config.self_collision:
            flags |= p.URDF_USE_SELF_COLLISION | p.URDF_USE_SELF_COLLISION_EXCLUDE_ALL_PARENTS
        self.body = p.loadURDF(self._urdf, [0.0, 0.0, 0.4], flags=flags,
                               physicsClientId=cid)
        n = p.getNumJoints(self.body, physicsClientId=cid)
        names = [p.getJointInfo(self.body, i, physicsClientId=cid)[1].decode() for i in range(n)]
        if tuple(names) != JOINT_NAMES:
            raise RuntimeError(f'URDF joints {names} differ from the published order')
        self.joints = list(range(n))
        for i in [-1] + self.joints:
            p.changeDynamics(self.body, i, lateralFriction=config.friction,
                             physicsClientId=cid)
        # PyBullet's joint velocity cap is per body: set it to the fastest joint's limit; the
        # per-joint limits are enforced by the set-point ramps of move().
        p.changeDynamics(self.body, -1, maxJointVelocity=float(MAX_VELOCITY.max()),
                         physicsClientId=cid)
        p.changeDynamics(self.plane, -1, lateralFriction=config.friction, physicsClientId=cid)

    def rebuild(self) -> None:
        """Throw the physics state away and load the world afresh (after a blow-up)."""
        self._load()
        self.target = posture()
        self.place(self.target)

    # -- state ---------------------------------------------------------------------------
    def place(self, q: np.ndarray, yaw: float = 0.0) -> None:
        """Teleport to joint vector q, upright, feet on the floor, at rest; hold q."""
        q = np.asarray(q, dtype=float)
        cid = self.client
        orn = p.getQuaternionFromEuler((0.0, 0.0, yaw))
        p.resetBasePositionAndOrientation(self.body, [0.0, 0.0, 1.0], orn, physicsClientId=cid)
        p.resetBaseVelocity(self.body, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0], physicsClientId=cid)
        for i in self.joints:
            p.resetJointState(self.body, i, float(q[i]), 0.0, physicsClientId=cid)
        low = min(p.getAABB(self.body, i, physicsClientId=cid)[0][2] for i in [-1] + self.joints)
        p.resetBasePositionAndOrientation(self.body, [0.0, 0.0, 1.0 - low + 1e-3], orn,
                                          physicsClientId=cid)
        self.command(q)

    def command(self, q: np.ndarray, torque_scale: Optional[np.ndarray] = None) -> None:
        """Set PD position targets q, with torques limited to (scaled) published maxima."""
        self.target = np.clip(np.asarray(q, dtype=float), LOWER, UPPER)
        forces = MAX_TORQUE if torque_scale is None else MAX_TORQUE * torque_scale
        n = N_JOINTS
        p.setJointMotorControlArray(
            self.body, self.joints, p.POSITION_CONTROL, targetPositions=self.target.tolist(),
            forces=forces.tolist(), positionGains=[self.config.position_gain] * n,
            velocityGains=[self.config.velocity_gain] * n, physicsClientId=self.client)

    def step(self, n: int = 1) -> None:
        """Advance the physics n fixed steps."""
        for _ in range(n):
            p.stepSimulation(physicsClientId=self.client)
        self.steps += n
        self.sim_time += n * self.config.time_step

    def joint_positions(self) -> np.ndarray:
        """Measured joint angles (rad), published order."""
        states = p.getJointStates(self.body, self.joints, physicsClientId=self.client)
        return np.array([s[0] for s in states])

    def joint_velocities(self) -> np.ndarray:
        """Measured joint velocities (rad/s), published order."""
        states = p.getJointStates(self.body, self.joints, physicsClientId=self.client)
        return np.array([s[1] for s in states])

    def base_pose(self) -> Tuple[np.ndarray, np.ndarray]:
        """Torso position (m) and orientation quaternion (x, y, z, w)."""
        pos, orn = p.getBasePositionAndOrientation(self.body, physicsClientId=self.client)
        return np.array(pos), np.array(orn)

    def torso_tilt_deg(self) -> float:
        """Angle between the torso's z axis and the world vertical, degrees."""
        _, orn = self.base_pose()
        x, y = orn[0], orn[1]
        cos_tilt = 1.0 - 2.0 * (x * x + y * y)
        return math.degrees(math.acos(max(-1.0, min(1.0, cos_tilt))))

    def link_positions(self, links: Sequence[int]) -> np.ndarray:
        """World positions (m) of the link frames of the given link (= joint) indices."""
        states = p.getLinkStates(self.body, list(links), physicsClientId=self.client)
        return np.array([s[4] for s in states])

    def check(self) -> str:
        """'ok', 'fallen' (torso tilt beyond FALL_TILT_DEG), or raise SimulationError."""
        pos, orn = self.base_pose()
        if not (np.all(np.isfinite(pos)) and np.all(np.isfinite(orn))):
            raise SimulationError('non-finite torso state')
        if pos[2] < 0.0:
            raise SimulationError(f'torso below the floor (z = {pos[2]:.3f} m)')
        if np.linalg.norm(pos[:2]) > 50.0 or pos[2] > 10.0:
            raise SimulationError(f'torso flew away to {pos.round(2).tolist()}')
        return 'fallen' if self.torso_tilt_deg() > FALL_TILT_DEG else 'ok'

    def check_joints(self) -> np.ndarray:
        """Measured joint angles, or SimulationError if they are not finite."""
        q = self.joint_positions()
        if not np.all(np.isfinite(q)):
            raise SimulationError('non-finite joint state')
        return q

    def close(self) -> None:
        """Disconnect the client (idempotent)."""
        if self.client is not None and p.isConnected(self.client):
            p.disconnect(self.client)
        self.client = None

    def __enter__(self) -> 'Humanoid':
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def __del__(self):
        try:
            self.close()
        except Exception:  # noqa: BLE001 - interpreter shutdown
            pass


Recorder = Callable[['Humanoid'], None]


def move(robot: Humanoid, target: np.ndarray, move_time: float, settle_time: float,
         torque_scale: Optional[np.ndarray] = None, recorder: Optional[Recorder] = None) -> str:
    """
    Drive the robot by PD control to ``target``.

    A linear ramp of set-points over ``move_time`` (longer if a joint would exceed its
    published velocity limit) then a hold for ``settle_time``. Returns 'ok' or 'fallen' (stops
    early on a fall); raises SimulationError on a blow-up. Checks the torso every control tick
    and calls ``recorder(robot)`` after it (frames for rendering, live pacing in the GUI).
    """
    cfg = robot.config
    start = robot.target.copy()
    target = np.clip(np.asarray(target, dtype=float), LOWER, UPPER)
    tick = cfg.time_step * cfg.control_every
    ramp = max(move_time, float(np.max(np.abs(target - start) / MAX_VELOCITY)))
    ticks_move = max(1, int(math.ceil(ramp / tick - 1e-9)))
    ticks_hold = max(0, int(round(settle_time / (cfg.time_step * cfg.control_every))))
    for k in range(1, ticks_move + ticks_hold + 1):
        frac = min(1.0, k / ticks_move)
        robot.command(start + frac * (target - start), torque_scale)
        robot.step(cfg.control_every)
        if robot.check() == 'fallen':
            return 'fallen'
        if recorder is not None:
            recorder(robot)
    return 'ok'
