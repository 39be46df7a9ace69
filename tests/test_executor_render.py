"""The executor renders humanoid demonstrations to GIFs when render_dir is set."""
import os

import numpy as np
from PIL import Image
import pytest

from pf_msgs_py import Candidate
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


def test_an_unwritable_render_dir_is_an_error_in_the_result_not_a_crash(world, tmp_path):
    blocker = tmp_path / 'file'
    blocker.write_text('not a folder')
    demo = _demonstrate(world, str(blocker / 'frames'))
    assert demo.frames_path == '' and any('rendering failed' in e for e in demo.errors)
    assert len(demo.features) == world.n_states and not os.path.exists(blocker / 'frames')
