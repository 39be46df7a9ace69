"""
The posture lattices of the paper's Nao experiment: postures, actions, hidden utilities.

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

This module is the lattice's definition only (no physics): ``lattice.PostureLattice`` runs it
on the simulated robot, ``replay.ReplayLattice`` on its reference model.
"""
from dataclasses import dataclass
from typing import Dict, List, Tuple

import numpy as np
from scipy.sparse.csgraph import shortest_path

from pf_sim_bridge.humanoid.robot import JOINT_NAMES, posture, STAND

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
        """Return the number of postures."""
        return len(self.names)


def build_lattice(n_states: int = 13) -> LatticeSpec:
    """Build the 13- or 20-posture lattice (see the module docstring)."""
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


def successor_graph(successors: np.ndarray) -> np.ndarray:
    """Adjacency (S, S) of the intended moves: 1 where some action leads from s to s'."""
    n = successors.shape[0]
    graph = np.zeros((n, n))
    graph[np.repeat(np.arange(n), successors.shape[1]), successors.ravel()] = 1.0
    np.fill_diagonal(graph, 0.0)
    return graph


def graph_distances(adjacency: np.ndarray, source: int, reverse: bool = False) -> np.ndarray:
    """
    Return distances in moves from `source` over a directed graph (to it, with reverse).

    -1 where unreachable. The one graph search of the lattices.
    """
    graph = np.asarray(adjacency, dtype=float) > 0
    d = shortest_path(graph.T if reverse else graph, unweighted=True, indices=source)
    return np.where(np.isfinite(d), d, -1).astype(int)


def shortest_path_lengths(successors: np.ndarray, start: int) -> np.ndarray:
    """Distances (in actions) from start over the intended successors."""
    return graph_distances(successor_graph(successors), start)


def model_shortest_path(transitions: np.ndarray, start: int, threshold: float = 0.0) -> np.ndarray:
    """Distances from start over a transition model P[a, s, s'] (edges where P > threshold)."""
    reach = (np.asarray(transitions) > threshold).any(axis=0).astype(float)
    np.fill_diagonal(reach, 0.0)
    return graph_distances(reach, start)


def intended_policy(spec: LatticeSpec, target: int) -> np.ndarray:
    """Return the shortest-path stationary policy toward target on the intended successors."""
    dist_to = graph_distances(successor_graph(spec.successors), target, reverse=True)
    dist_to = np.where(dist_to < 0, spec.n_states + 1, dist_to)
    return np.argmin(dist_to[spec.successors], axis=1).astype(int)


def true_weights(spec: LatticeSpec, target: int, sharpness: float = 4.0) -> np.ndarray:
    """
    Return hidden utility weights from each posture's closeness to the target.

    Closeness c = 1 - d / d_max of each posture to the target in joint space (1 at the target,
    0 at the farthest posture), raised to ``sharpness`` (a person cares mostly about the target
    itself, a little about getting close), normalised to unit length.
    """
    if not sharpness > 0:
        raise ValueError('sharpness must be positive')
    d = np.linalg.norm(spec.postures - spec.postures[target], axis=1)
    w = (1.0 - d / d.max()) ** sharpness
    return w / np.linalg.norm(w)
