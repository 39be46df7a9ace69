"""What a person sees of a run without a camera (gridworld, cartpole, bicycle), and its files."""
import numpy as np
from PIL import Image
import pytest

from pf_msgs_py import Candidate, Query
from pf_ros.mdp import table_to_actions
from pf_sim_bridge import views as view
from pf_sim_bridge.executor_core import ExecutorConfig, ExecutorCore
from pf_sim_bridge.gridworld import GridWorld
from pf_sim_bridge.world import run_triplets


def test_states_are_read_back_from_the_moves():
    states = np.array([0, 0, 1, 6, 6])
    moves = run_triplets(states, np.array([1, 2, 3, 0]))
    assert view.states_of(moves).tolist() == states.tolist()
    with pytest.raises(ValueError, match='nothing to show'):
        view.states_of(np.zeros((0, 3)))


@pytest.mark.parametrize('share,char', [(0.0, '.'), (0.01, ':'), (0.1, '+'), (0.2, '#'),
                                        (0.5, '@'), (1.0, '@')])
def test_a_cell_is_shaded_by_its_share_of_the_time(share, char):
    assert view.shade(share) == char


def test_the_map_marks_start_and_end_and_shades_the_time_shares():
    y = np.zeros(9)
    y[[0, 1, 4, 8]] = [0.6, 0.01, 0.1, 0.29]
    rows = view.text_map(3, y, start=0, end=8).split('\n')
    assert rows == ['[@] :  . ', ' .  +  . ', ' .  . (#)']
    with pytest.raises(ValueError, match='needs 9 shares'):
        view.text_map(3, np.ones(4), 0, 0)


def test_the_animation_follows_the_run_and_ends_where_it_ended():
    states = np.array([0] * 3 + [1] * 3 + [2] * 194)
    frames = view.grid_frames(3, states, start=0, gamma=0.95, cell=20, every_step=60, rest=20)
    assert 60 < len(frames) <= 80 and frames[0].shape == (18 + 61, 61, 3)
    robot = (220, 30, 30)
    last = frames[-1][18:]
    assert tuple(last[10, 50]) == robot and tuple(last[10, 10]) != robot  # at cell 2 now
    assert tuple(frames[0][18 + 10, 10]) == robot  # at the start first
    assert last[30, 50].tolist() == [255, 255, 255]  # a cell never visited stays white
    assert last[3, 43].sum() < last[3, 23].sum() < 3 * 255  # more time, deeper tint


def test_the_executor_writes_each_runs_animation_and_map_and_each_querys_pair(tmp_path):
    folder = tmp_path / 'render'
    world = GridWorld()
    core = ExecutorCore(ExecutorConfig(task='gridworld', render_dir=str(folder)), world=world)
    stay = np.zeros((1, world.n_states), dtype=int)  # 'up' everywhere: into the start's wall
    for policy_id, table in ((0, stay), (1, world.optimal_policy())):
        acts, steps = table_to_actions(table)
        demo = dict(core.on_candidate(Candidate(policy_id=policy_id, task='gridworld',
                                                actions=acts, steps=steps)))['demonstration']
        assert demo.frames_path == str(folder / f'policy_{policy_id}.gif') and not demo.errors
        with Image.open(demo.frames_path) as gif:
            assert gif.n_frames > 10
        text = (folder / f'policy_{policy_id}.txt').read_text()
        grid, legend = text.rstrip('\n').split('\n\n')
        assert len(grid.split('\n')) == world.size and legend == view.GRID_LEGEND
        end = int(view.states_of(np.asarray(demo.transitions))[-1])
        row, col = divmod(end, world.size)
        assert grid.split('\n')[row][3 * col] == '('  # the end is marked
        assert (end == world.start) == (policy_id == 0)
    assert assert_no_temporaries(folder)
    assert core.on_query(Query(query_id=1, new_policy_id=1, best_policy_id=0)) == []
    with Image.open(folder / 'pair_1_0.gif') as gif:
        assert gif.size[0] > 2 * (world.size * 32)


def assert_no_temporaries(folder):
    return not [p for p in folder.iterdir() if '.tmp' in p.name]


def test_without_a_render_dir_the_gridworld_writes_nothing(tmp_path):
    core = ExecutorCore(ExecutorConfig(task='gridworld'))
    demo = dict(core.on_candidate(Candidate(policy_id=0, task='gridworld',
                                            actions=[0] * 25)))['demonstration']
    assert demo.frames_path == '' and not list(tmp_path.iterdir())


@pytest.mark.parametrize('steps,dt,says', [(3000, 0.1, '5 min'), (22, 0.1, '2.2 s'),
                                           (48, 0.01, '0.5 s'), (150, 0.1, '15 s'),
                                           (2524, 0.1, '4 min 12 s')])
def test_durations_read_as_minutes_and_seconds(steps, dt, says):
    assert view.duration(steps, dt) == says


def test_the_paper_worlds_record_the_states_of_the_very_run_they_report():
    from pf_sim_bridge.bicycle import Bicycle
    from pf_sim_bridge.cartpole import CartPole
    for world, policy in ((CartPole(), np.array([0.5, 0.5, 0.0])), (Bicycle(), np.zeros(205))):
        run = world.run(policy, np.random.default_rng(3))
        y = world.simulate(policy[None], np.random.default_rng(3))[0][0]
        np.testing.assert_allclose(run.y * (1 if world.dim == 9 else world.n_steps), y)
        assert len(run.states) == run.length


def test_a_cartpole_view_says_how_long_the_pole_stayed_up_and_how_far_it_leaned():
    up = np.zeros((3000, 2))
    up[:, 0] = np.radians(2.0) * np.sin(np.arange(3000))
    frames, text = view.cartpole(up, 3000, 0.1)
    lines = text.split('\n')
    assert lines[0] == 'kept the pole up 5 min of 5 min (3000 of 3000 steps)'
    assert lines[1].startswith('pole angle: mean 1.3 deg, at most 2.0 deg')
    assert text.endswith('\n\n' + view.CONTINUOUS_LEGEND)
    assert len(frames) == 100 and frames[0].shape == (138, 160, 3)  # the first 20 s
    fell, _ = view.cartpole(up[:22], 3000, 0.1)
    assert len(fell) == 22
    assert 'kept the pole up 2.2 s of 5 min (22 of 3000 steps), then it fell' in \
        view.cartpole(up[:22], 3000, 0.1)[1]
    left = np.zeros((5, 2))
    left[:, 0] = -0.5  # leaning left: the pole's tip left of its pivot
    img = view.cartpole(left, 3000, 0.1)[0][0]
    red = np.argwhere((img[..., 0] > 150) & (img[..., 1] < 80))
    assert red[:, 1].min() < 60 and red[:, 1].max() <= 82


def test_a_bicycle_view_says_how_long_the_ride_lasted_and_its_tilt():
    ride = np.zeros((166, 4))
    ride[:, 0] = np.linspace(0, np.radians(11.0), 166)
    frames, text = view.bicycle(ride, 30000, 0.01, np.radians(12.0))
    assert text.split('\n')[:2] == [
        'rode 1.7 s of 5 min (166 of 30000 steps), then it fell',
        'tilt: mean 5.5 deg, at most 11.0 deg (it falls past 12)']
    assert len(frames) == 100 and frames[-1].shape == frames[0].shape


@pytest.mark.parametrize('task,family,params,says', [
    ('cartpole', 'cartpole_feedback_3', [0.5, 0.5, 0.0], 'kept the pole up'),
    ('bicycle', 'bicycle_net_4_29_2', [0.0] * 205, 'rode')])
def test_the_executor_writes_the_paper_worlds_views(tmp_path, task, family, params, says):
    core = ExecutorCore(ExecutorConfig(task=task, render_dir=str(tmp_path)))
    demo = dict(core.on_candidate(Candidate(policy_id=4, task=task, kind='vector',
                                            params=params, parameterisation=family)))[
        'demonstration']
    assert demo.frames_path == str(tmp_path / 'policy_4.gif') and not demo.errors
    assert (tmp_path / 'policy_4.txt').read_text().startswith(says)
    with Image.open(demo.frames_path) as gif:
        assert gif.n_frames > 1


def test_a_lattice_run_reads_as_its_postures_in_order():
    names = ['start', 'ready', 'right_hand_up1', 'right_hand_up']
    assert view.postures(names, [0, 1, 2, 3, 3, 3], 0) == \
        'start, ready, right_hand_up1, right_hand_up x3 (no fall)'
    assert view.postures(names, [0, 1, 0, 0], 1) == 'start, ready, start x2 (1 fall)'
    assert view.postures(names, [0], 2).endswith('(2 falls)')
    assert view.postures(names, [], 0) == 'no posture recorded'
    with pytest.raises(ValueError, match='outside the lattice'):
        view.postures(names, [0, 7], 0)
