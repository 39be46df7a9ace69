"""Continuous humanoid tasks and offscreen rendering."""
import os

import numpy as np
from PIL import Image
import pybullet as p
import pytest

from pf_ros.mdp import InvalidPolicyError
from pf_sim_bridge.frames import save_gif, side_by_side
from pf_sim_bridge.humanoid.continuous import ContinuousTask, example_params, N_FEATURES
from pf_sim_bridge.humanoid.continuous import N_PARAMS, true_utility
from pf_sim_bridge.humanoid.lattice import PostureLattice
from pf_sim_bridge.humanoid.render import FrameRecorder, render_lattice_pair


@pytest.fixture(scope='module')
def runs(robot):
    task = ContinuousTask('reach', duration=3.0, robot=robot)
    rng = np.random.default_rng(0)
    return {k: task.run(example_params(k), rng)
            for k in ('rest', 'raise_right', 'wave_right', 'reach_forward')}


def test_features_are_in_the_unit_ball_and_tell_behaviours_apart(runs):
    for run in runs.values():
        assert run.ok and run.y.shape == (N_FEATURES,)
        assert np.all(run.y >= 0) and np.linalg.norm(run.y) <= 1.0 + 1e-9
    assert np.linalg.norm(runs['rest'].y - runs['raise_right'].y) > 0.1


@pytest.mark.parametrize('task,winner', [('reach', 'raise_right'), ('wave', 'wave_right'),
                                         ('balance', 'reach_forward')])
def test_each_hidden_utility_prefers_its_behaviour(runs, task, winner):
    scores = {k: true_utility(task, r.trajectory) for k, r in runs.items()}
    assert all(0.0 <= v <= 1.0 for v in scores.values())
    assert max(scores, key=scores.get) == winner
    assert scores[winner] > scores['rest'] + 0.2


def test_a_motion_reads_as_where_its_hands_were_and_for_how_long(runs):
    from pf_sim_bridge.views import motion
    raise_right = motion(runs['raise_right'].trajectory.arrays(), False).split('\n')
    held = float(raise_right[0].split('above the head ')[1].split(' s')[0])
    # the reach utility is the share of the motion with the right hand above the head
    assert held == pytest.approx(3.0 * true_utility('reach', runs['raise_right'].trajectory),
                                 abs=0.06)
    assert raise_right[0].endswith('of 3.0 s') and raise_right[1].startswith('left hand: ')
    rest = motion(runs['rest'].trajectory.arrays(), False)
    assert 'right hand: above the head 0.0 s' in rest and rest.endswith('no fall')
    assert motion(runs['rest'].trajectory.arrays(), True).endswith('it fell')


def test_utility_comes_from_the_trajectory_not_the_features(runs):
    traj = runs['raise_right'].trajectory
    before = true_utility('reach', traj)
    traj_low = type(traj)(**{k: list(v) for k, v in traj.__dict__.items()})
    traj_low.r_hand = [q - np.array([0, 0, 0.5]) for q in traj.r_hand]
    assert true_utility('reach', traj_low) == 0.0 < before


@pytest.mark.parametrize('bad,match', [
    (np.zeros(N_PARAMS - 1), 'shape'), (np.full(N_PARAMS, 1.5), 'outside'),
    (np.array([np.nan] + [0.0] * (N_PARAMS - 1)), 'NaN'), (np.array(['x'] * N_PARAMS), 'numbers'),
])
def test_bad_parameters_are_rejected_before_the_simulator(robot, bad, match):
    task = ContinuousTask('wave', duration=0.5, robot=robot)
    steps0 = robot.steps
    with pytest.raises(InvalidPolicyError, match=match):
        task.run(bad)
    assert robot.steps == steps0


def test_blow_up_is_an_error_flag_not_a_crash(robot):
    task = ContinuousTask('reach', duration=1.0, robot=robot)
    calls = []

    def sink(r):
        calls.append(1)
        if len(calls) == 10:
            p.resetBasePositionAndOrientation(r.body, [0, 0, -2.0], [0, 0, 0, 1],
                                              physicsClientId=r.client)

    run = task.run(example_params('rest'), recorder=sink)
    assert not run.ok and 'floor' in run.error
    assert len(run.trajectory.t) == 10 and np.isfinite(run.y).all()
    assert task.run(example_params('rest')).ok


def test_frames_and_side_by_side_gif(robot, tmp_path):
    world = PostureLattice(13, robot=robot)
    out = render_lattice_pair(world, world.intended_policy(), np.full(13, 2), str(tmp_path),
                              np.random.default_rng(0), width=64, height=64, every=10)
    gif = Image.open(out['side_by_side_gif'])
    assert gif.size == (64 * 2 + 6, 64) and gif.n_frames > 5
    assert len(os.listdir(tmp_path / 'new')) > 5
    png = np.asarray(Image.open(sorted((tmp_path / 'new').iterdir())[-1]).convert('RGB'))
    assert png.std() > 10  # a picture, not a blank
    # the raised-hand run and the standing run end in visibly different pictures
    gif.seek(gif.n_frames - 1)
    last = np.asarray(gif.convert('RGB')).astype(int)
    assert np.abs(last[:, :64] - last[:, 70:]).mean() > 1.0
    assert out['new_run'].ok and world.target in out['new_run'].states


def test_side_by_side_pads_the_shorter_run_and_rejects_empty():
    a = [np.zeros((8, 8, 3), np.uint8)] * 3
    b = [np.full((8, 8, 3), 200, np.uint8)]
    frames = side_by_side(a, b, gap=2)
    assert len(frames) == 3 and frames[0].shape == (8, 18, 3)
    with pytest.raises(ValueError):
        side_by_side([], b)
    with pytest.raises(ValueError):
        save_gif([], '/tmp/never.gif')
    with pytest.raises(ValueError):
        FrameRecorder(width=4)
