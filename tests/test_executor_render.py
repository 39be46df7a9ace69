"""The executor renders humanoid demonstrations as GIFs and their postures as text (render_dir)."""
import json
import os
import subprocess
import sys

import numpy as np
from PIL import Image
import pytest

from pf_msgs_py import Candidate, Query, to_dict
from pf_ros.mdp import table_to_actions
from pf_sim_bridge.executor_core import ExecutorConfig, ExecutorCore
from pf_sim_bridge.humanoid.lattice import PostureLattice


@pytest.fixture(scope='module')
def world():
    w = PostureLattice(13)
    yield w
    w.close()


def _demonstrate(world, render_dir):
    core = ExecutorCore(ExecutorConfig(task='nao_lattice13', seed=4, render_dir=render_dir),
                        world=world)
    msg = Candidate(policy_id=3, task='nao_lattice13', kind='tabular',
                    actions=[int(a) for a in world.intended_policy()])
    return dict(core.on_candidate(msg))['demonstration']


def test_rendered_demonstration_is_the_same_run_and_writes_a_gif(world, tmp_path):
    plain = _demonstrate(world, '')
    rendered = _demonstrate(world, str(tmp_path / 'frames'))
    assert plain.frames_path == ''
    np.testing.assert_allclose(rendered.features, plain.features)
    assert rendered.frames_path == str(tmp_path / 'frames' / 'policy_3.gif')
    with Image.open(rendered.frames_path) as gif:
        assert gif.n_frames > 5
    # and the postures it took, for a terminal without a viewer
    text = (tmp_path / 'frames' / 'policy_3.txt').read_text()
    assert text.startswith('start, ') and 'right_hand_up' in text and text.rstrip().endswith(
        'fall)')


def test_an_unwritable_render_dir_is_an_error_in_the_result_not_a_crash(world, tmp_path):
    blocker = tmp_path / 'file'
    blocker.write_text('not a folder')
    demo = _demonstrate(world, str(blocker / 'frames'))
    assert demo.frames_path == '' and any('rendering failed' in e for e in demo.errors)
    assert len(demo.features) == world.n_states and not os.path.exists(blocker / 'frames')


def test_a_run_that_cannot_be_described_still_has_its_gif(world, tmp_path, monkeypatch):
    def broken(run):
        raise ValueError('no such posture')
    monkeypatch.setattr(world, 'describe', broken)
    demo = _demonstrate(world, str(tmp_path))
    assert demo.frames_path == str(tmp_path / 'policy_3.gif')
    assert 'describing the run failed: no such posture' in demo.errors
    assert not (tmp_path / 'policy_3.txt').exists()


def test_each_query_gets_a_captioned_side_by_side_gif(world, tmp_path):
    folder = tmp_path / 'render'
    core = ExecutorCore(ExecutorConfig(task='nao_lattice13', seed=4, render_dir=str(folder)),
                        world=world)
    frames = [Image.new('RGB', (40, 30), (200, 0, 0)), Image.new('RGB', (40, 30), (0, 0, 200))]
    folder.mkdir()
    frames[0].save(folder / 'policy_1.gif', save_all=True, append_images=frames[1:])  # new
    frames[1].save(folder / 'policy_0.gif')  # best: one blue frame
    assert core.on_query(Query(query_id=1, new_policy_id=1, best_policy_id=0)) == []
    with Image.open(folder / 'pair_1_0.gif') as gif:
        assert gif.n_frames == 2 and gif.size[0] > 80  # both side by side, the longer's frames
        left = np.asarray(gif.convert('RGB'))
    assert left[25, 5, 0] > 150 and left[25, 75, 2] > 150  # new (red) left, best right
    assert left[5, 5].min() > 200  # the caption's white box
    # a query whose demonstrations were not rendered: nothing, no error
    assert core.on_query(Query(query_id=2, new_policy_id=9, best_policy_id=0)) == []
    assert not (folder / 'pair_9_0.gif').exists() and core.rejected == {}


def test_a_new_run_under_an_id_retires_the_pairs_composed_from_its_old_one(world, tmp_path):
    """A reset session (or another in the same folder) numbers its policies afresh."""
    folder = tmp_path / 'render'
    folder.mkdir()
    for name in ('pair_3_0.gif', 'pair_1_3.gif', 'pair_13_0.gif', 'pair_1_0.gif'):
        Image.new('RGB', (4, 4)).save(folder / name)
    _demonstrate(world, str(folder))  # policy 3, run again
    assert sorted(p.name for p in folder.glob('pair_*')) == ['pair_13_0.gif', 'pair_1_0.gif']


def test_live_replay_runs_candidates_and_refuses_a_bad_file(world, tmp_path):
    acts, steps = table_to_actions(world.intended_policy())
    good = tmp_path / 'c.json'
    good.write_text(json.dumps([to_dict(Candidate(policy_id=5, task='nao_lattice13',
                                                  actions=acts, steps=steps))]))
    run = [sys.executable, '-P', '-m', 'pf_sim_bridge.humanoid.live_replay']
    proc = subprocess.run(run + [str(good), '--direct'], capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0 and 'policy 5: start ->' in proc.stdout, proc.stderr
    bad = tmp_path / 'bad.json'
    bad.write_text('[{"policy_id": 1}]')
    proc = subprocess.run(run + [str(bad), '--direct'], capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 2 and 'missing_field' in proc.stderr
