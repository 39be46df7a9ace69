"""
Offscreen rendering of the humanoid's demonstrations (PyBullet TinyRenderer, DIRECT mode).

``FrameRecorder`` is a ``recorder`` for ``PostureLattice.run`` / ``ContinuousTask.run``: it
grabs an RGB frame every few control ticks; ``render_lattice_pair`` runs and renders two
tabular policies of a lattice (PNGs, GIFs and the two side by side, with
``pf_sim_bridge.frames``). ``LivePacer`` slows a run to real time for the PyBullet GUI.
"""
import os
import time
from typing import List, Optional, Sequence

import numpy as np
import pybullet as p

from pf_sim_bridge.frames import save_frames, save_gif, side_by_side
from pf_sim_bridge.humanoid.robot import Humanoid


class FrameRecorder:
    """Collects frames of a robot every ``every`` control ticks (TinyRenderer, offscreen)."""

    def __init__(self, width: int = 240, height: int = 240, every: int = 5,
                 yaw: float = 35.0, pitch: float = -10.0, distance: float = 0.9):
        """Frame size (pixels), frame interval (control ticks) and camera placement."""
        if width < 16 or height < 16 or every < 1:
            raise ValueError('frames must be at least 16 x 16 pixels, every >= 1 tick')
        self.width, self.height, self.every = width, height, every
        self.yaw, self.pitch, self.distance = yaw, pitch, distance
        self.frames: List[np.ndarray] = []
        self._ticks = 0

    def grab(self, robot: Humanoid) -> np.ndarray:
        """One RGB frame (H, W, 3) uint8, the camera looking at the torso."""
        pos, _ = robot.base_pose()
        target = [float(pos[0]), float(pos[1]), 0.25]
        view = p.computeViewMatrixFromYawPitchRoll(target, self.distance, self.yaw, self.pitch,
                                                   0.0, 2, physicsClientId=robot.client)
        proj = p.computeProjectionMatrixFOV(50.0, self.width / self.height, 0.05, 5.0,
                                            physicsClientId=robot.client)
        img = p.getCameraImage(self.width, self.height, view, proj,
                               renderer=p.ER_TINY_RENDERER, physicsClientId=robot.client)
        rgba = np.reshape(np.asarray(img[2], dtype=np.uint8), (self.height, self.width, 4))
        return rgba[:, :, :3].copy()

    def __call__(self, robot: Humanoid) -> None:
        """Keep a frame every ``every`` ticks (the recorder hook)."""
        if self._ticks % self.every == 0:
            self.frames.append(self.grab(robot))
        self._ticks += 1


class LivePacer:
    """A recorder that sleeps so that a GUI run plays at ``speed`` times real time."""

    def __init__(self, speed: float = 1.0):
        """Pace a run at ``speed`` (> 0) times real time."""
        if not speed > 0:
            raise ValueError('speed must be positive')
        self.speed = speed
        self._t0: Optional[float] = None
        self._sim0 = 0.0

    def __call__(self, robot: Humanoid) -> None:
        """Sleep until wall time catches up with simulated time."""
        if self._t0 is None:
            self._t0, self._sim0 = time.perf_counter(), robot.sim_time
        ahead = (robot.sim_time - self._sim0) / self.speed - (time.perf_counter() - self._t0)
        if ahead > 0:
            time.sleep(ahead)


def render_lattice_pair(world, new_policy, best_policy, folder: str,
                        rng: Optional[np.random.Generator] = None,
                        width: int = 200, height: int = 200, every: int = 5) -> dict:
    """
    Run and render two tabular policies of a PostureLattice; write PNGs and three GIFs.

    Returns the paths and both runs (their features and errors) so that a caller can publish
    the demonstrations it showed.
    """
    rng = rng if rng is not None else np.random.default_rng()
    out = {}
    frames = {}
    for name, policy in (('new', new_policy), ('best', best_policy)):
        rec = FrameRecorder(width, height, every)
        out[name + '_run'] = world.run(policy, rng, recorder=rec)
        frames[name] = rec.frames or [rec.grab(world.robot)]
        save_frames(frames[name], os.path.join(folder, name))
        out[name + '_gif'] = save_gif(frames[name], os.path.join(folder, f'{name}.gif'))
    both = side_by_side(frames['new'], frames['best'])
    out['side_by_side_gif'] = save_gif(both, os.path.join(folder, 'side_by_side.gif'))
    return out


def main(argv: Optional[Sequence[str]] = None) -> int:
    """
    Render the shortest-path policy of a lattice next to 'hold still' (or play it live).

    python -m pf_sim_bridge.humanoid.render --states 13 --target crouch --out results/render
    python -m pf_sim_bridge.humanoid.render --gui   (on a desktop: a live PyBullet window)
    """
    import argparse

    from pf_sim_bridge.humanoid.lattice import PostureLattice
    from pf_sim_bridge.humanoid.lattice_spec import TARGETS
    ap = argparse.ArgumentParser(description='Render humanoid lattice demonstrations.')
    ap.add_argument('--states', type=int, default=13, choices=(13, 20))
    ap.add_argument('--target', default='right_hand_up', choices=sorted(TARGETS))
    ap.add_argument('--out', default='results/render')
    ap.add_argument('--seed', type=int, default=0)
    ap.add_argument('--gui', action='store_true', help='play live in the PyBullet GUI')
    args = ap.parse_args(argv)
    rng = np.random.default_rng(args.seed)
    if args.gui:
        world = PostureLattice(args.states, target=args.target, robot=Humanoid(gui=True))
        run = world.run(world.intended_policy(), rng, recorder=LivePacer())
        print('states visited:', [world.spec.names[s] for s in run.states])
        world.close()
        return 0
    world = PostureLattice(args.states, target=args.target)
    out = render_lattice_pair(world, world.intended_policy(), np.full(world.n_states, 2),
                              args.out, rng)
    print('wrote', out['new_gif'], out['best_gif'], out['side_by_side_gif'])
    world.close()
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
