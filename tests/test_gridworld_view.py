"""What a person sees of a gridworld run: the text map, the animation, and the executor's files."""
import numpy as np
from PIL import Image
import pytest

from pf_msgs_py import Candidate, Query
from pf_ros.mdp import table_to_actions
from pf_sim_bridge import gridworld_view as view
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
    frames = view.frames(3, states, start=0, gamma=0.95, cell=20, every_step=60, rest=20)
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
        assert len(grid.split('\n')) == world.size and legend == view.LEGEND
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
