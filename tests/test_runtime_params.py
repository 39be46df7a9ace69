"""ROS 2 command line and YAML parameter files, shared by every backend."""
import array
import os

import pytest

from pf_ros.runtime import make_runtime
from pf_ros.runtime.params import load_params_file, parse_args, resolve_parameters
from pf_ros.runtime.port import coerce

CONFIG = os.path.join(os.path.dirname(__file__), '..', 'config')

YAML = """
/**:
  ros__parameters:
    seed: 7
    shared: {a: 1, b: [1, 2]}
learner:
  ros__parameters:
    task: gridworld
    competence: 0.5
/robot/executor:
  ros__parameters:
    task: nao_lattice13
"""


def test_parse_ros_args():
    ros = parse_args(['--transport', 'local', 'pos', '--ros-args', '-p', 'seed:=3',
                      '-p', 'name:=abc', '--param', 'flag:=true', '-p', 'xs:=[1, 2.5]',
                      '--params-file', 'f.yaml', '-r', '__node:=lrn', '-r', '__ns:=robot',
                      '--log-level', 'debug', '--', 'tail'])
    assert ros.transport == 'local'
    assert ros.params == {'seed': 3, 'name': 'abc', 'flag': True, 'xs': [1, 2.5]}
    assert ros.params_files == ['f.yaml']
    assert ros.node_name == 'lrn' and ros.namespace == '/robot'
    assert ros.rest == ['pos', 'tail']
    assert ros.ros_args[0] == '--ros-args' and '--transport' not in ros.ros_args


def test_transport_validated_and_env(monkeypatch):
    with pytest.raises(ValueError):
        parse_args(['--transport', 'zenoh'])
    monkeypatch.setenv('PF_TRANSPORT', 'local')
    assert parse_args([]).transport == 'local'
    assert parse_args(['--transport=dds']).transport == 'dds'


def test_params_file_wildcards_exact_and_namespace(tmp_path):
    f = tmp_path / 'p.yaml'
    f.write_text(YAML)
    learner = load_params_file(str(f), 'learner')
    assert learner == {'seed': 7, 'shared.a': 1, 'shared.b': [1, 2], 'task': 'gridworld',
                       'competence': 0.5}
    assert 'task' not in load_params_file(str(f), 'executor')
    assert load_params_file(str(f), 'executor', '/robot')['task'] == 'nao_lattice13'
    ros = parse_args(['--ros-args', '--params-file', str(f), '-p', 'competence:=1.0'])
    assert resolve_parameters(ros, 'learner')['competence'] == 1.0  # -p wins over the file


def test_bad_params_file(tmp_path):
    f = tmp_path / 'bad.yaml'
    f.write_text('learner: {task: x}\n')
    with pytest.raises(ValueError, match='ros__parameters'):
        load_params_file(str(f), 'learner')


def test_shipped_config_files_cover_declared_parameters():
    from pf_ros.feedback_node import DEFAULTS as FEEDBACK
    from pf_ros.learner_node import DEFAULTS as LEARNER
    from pf_sim_bridge.executor_node import DEFAULTS as EXECUTOR
    for task in ('gridworld', 'nao_lattice13', 'nao_lattice20'):
        path = os.path.join(CONFIG, task + '.yaml')
        for node, defaults in (('learner', LEARNER), ('executor', EXECUTOR),
                               ('feedback', FEEDBACK)):
            params = load_params_file(path, node)
            assert set(params) == set(defaults), (task, node)
            for name, value in params.items():
                coerce(value, defaults[name], name)  # types fit the declared defaults
        assert load_params_file(path, 'learner')['task'] == task


def test_declare_parameter_override_and_coercion():
    rt, _ = make_runtime('learner', ['--transport', 'local', '--ros-args', '-p', 'seed:=4',
                                     '-p', 'competence:=1', '-p', 'flag:=false'])
    assert rt.backend == 'local'
    assert rt.declare_parameter('seed', 0) == 4
    assert rt.declare_parameter('competence', 0.25) == 1.0
    assert isinstance(rt.get_parameter('competence'), float)
    assert rt.declare_parameter('flag', True) is False
    assert rt.declare_parameter('other', 'x') == 'x'
    with pytest.raises(ValueError):
        coerce('abc', 3, 'seed')
    # lists: any sequence (rclpy may hand back array.array), never a string
    assert coerce(array.array('d', [1.0, 2.0]), [0.0], 'smoothness') == [1.0, 2.0]
    assert coerce((3.0,), [0.0], 'smoothness') == [3.0]
    for bad in ('0.0, 4.0', 4.0):
        with pytest.raises(ValueError):
            coerce(bad, [0.0], 'smoothness')
    rt.shutdown()
