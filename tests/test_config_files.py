"""The shipped parameter files.

Every shipped parameter file documents each declared parameter of each node, and only those; the
values it gives are ones the node accepts.
"""
import glob
import os

import pytest

from pf_ros.feedback_node import DEFAULTS as FEEDBACK
from pf_ros.learner_core import LearnerConfig
from pf_ros.learner_node import DEFAULTS as LEARNER
from pf_ros.runtime.params import load_params_file
from pf_ros.runtime.port import coerce
from pf_sim_bridge.executor_node import DEFAULTS as EXECUTOR

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FILES = sorted(glob.glob(os.path.join(ROOT, 'config', '*.yaml')))


@pytest.mark.parametrize('path', FILES, ids=os.path.basename)
@pytest.mark.parametrize('node,declared', [('learner', LEARNER), ('executor', EXECUTOR),
                                           ('feedback', FEEDBACK)])
def test_parameter_file_matches_the_declared_parameters(path, node, declared):
    given = load_params_file(path, node)
    assert set(given) == set(declared), os.path.basename(path)
    for k, v in given.items():
        coerce(v, declared[k], k)  # raises on a value of the wrong type
    if node == 'learner':
        LearnerConfig.from_params_file(path)  # raises on a value the learner refuses


def test_there_is_a_file_per_task():
    from pf_sim_bridge.executor_core import TASKS
    assert {os.path.basename(p) for p in FILES} == {f'{task}.yaml' for task in TASKS}
    for path in FILES:  # and each file's nodes run that task
        task = os.path.basename(path)[:-len('.yaml')]
        assert load_params_file(path, 'learner')['task'] == task
        assert load_params_file(path, 'executor')['task'] == task


@pytest.mark.parametrize('path', FILES, ids=os.path.basename)
def test_no_task_file_retunes_the_algorithm(path):
    """One default for every task: a file may set the task and the user's competence only."""
    given = LearnerConfig.from_params_file(path).pf_config()
    default = LearnerConfig().pf_config()
    for name in vars(default):
        if name != 'competence':
            assert getattr(given, name) == getattr(default, name) or \
                list(getattr(given, name)) == list(getattr(default, name)), name
