"""ROS 2 command line and YAML parameter files, shared by every backend."""
import array
import os

import pytest

from pf_ros.runtime import make_runtime
from pf_ros.runtime.parameters import ParamSpec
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
                      '--params-file', 'f.yaml', '-r', '__node:=lrn', '-r', '__ns:=/robot',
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


#: node keys of every form rcl accepts, and what rclpy (Jazzy) applies for each namespace: seen
#: with ROS 2 Jazzy's rclpy, and checked again against it where it imports (the test below)
KEYS_YAML = """
learner: {ros__parameters: {root_only: 1, order: 1}}
/s2/learner: {ros__parameters: {absolute: 2}}
s3/learner: {ros__parameters: {relative: 3}}
/**: {ros__parameters: {everyone: 4, order: 4}}
/**/learner: {ros__parameters: {any_namespace: 5}}
/*/learner: {ros__parameters: {one_deep: 6}}
/s1/*: {ros__parameters: {all_of_s1: 7}}
"""
RCLPY_APPLIES = {
    '/': {'root_only': 1, 'order': 4, 'everyone': 4, 'any_namespace': 5},
    '/s1': {'everyone': 4, 'order': 4, 'any_namespace': 5, 'one_deep': 6, 'all_of_s1': 7},
    '/s2': {'absolute': 2, 'everyone': 4, 'order': 4, 'any_namespace': 5, 'one_deep': 6},
    '/s3': {'relative': 3, 'everyone': 4, 'order': 4, 'any_namespace': 5, 'one_deep': 6},
    '/a/b': {'everyone': 4, 'order': 4, 'any_namespace': 5},
}


@pytest.mark.parametrize('namespace', list(RCLPY_APPLIES))
def test_params_file_keys_match_as_rcl_matches_them(tmp_path, namespace):
    """A key is rooted (``learner`` is ``/learner``), ``*`` one name, ``/**`` any; file order."""
    f = tmp_path / 'keys.yaml'
    f.write_text(KEYS_YAML)
    assert load_params_file(str(f), 'learner', namespace) == RCLPY_APPLIES[namespace]


def test_params_file_keys_agree_with_rclpy_where_it_imports(tmp_path, rclpy_context):
    from rclpy.node import Node
    f = tmp_path / 'keys.yaml'
    f.write_text(KEYS_YAML)
    for namespace in RCLPY_APPLIES:
        with rclpy_context('--params-file', str(f), '-r', f'__ns:={namespace}') as ctx:
            node = Node('learner', context=ctx,
                        automatically_declare_parameters_from_overrides=True)
            seen = {k: p.value for k, p in node.get_parameters_by_prefix('').items()
                    if k not in ('use_sim_time', 'start_type_description_service')}
            node.destroy_node()
        assert seen == load_params_file(str(f), 'learner', namespace), namespace


@pytest.mark.parametrize('key', ['/**/executor*', 'exec*tor', 'a//b', '/1st', 'a-b', '3'])
def test_params_file_keys_rcl_refuses_are_refused(tmp_path, key):
    f = tmp_path / 'bad.yaml'
    f.write_text(f'{key!r}: {{ros__parameters: {{a: 1}}}}\n'.replace("'", '"'))
    with pytest.raises(ValueError, match='not a node name rcl accepts'):
        load_params_file(str(f), 'executor')


def test_bad_params_file(tmp_path):
    f = tmp_path / 'bad.yaml'
    f.write_text('learner: {task: x}\n')
    with pytest.raises(ValueError, match='ros__parameters'):
        load_params_file(str(f), 'learner')


@pytest.mark.parametrize('text, says', [
    ('learner: {ros__parameters: [1, 2]}\n', 'ros__parameters must be a mapping'),
    ('learner: {ros__parameters: ' + '{a: ' * 40 + '1' + '}' * 40 + '}\n', 'nests deeper'),
    ('[' * 20000 + ']' * 20000 + '\n', 'not a parameter file'),
    (b'learner:\n  ros__parameters: {task: "\xff\xfe"}\n', 'not valid YAML'),
])
def test_damaged_params_files_are_refused_with_the_files_name(tmp_path, text, says):
    f = tmp_path / 'damaged.yaml'
    f.write_bytes(text if isinstance(text, bytes) else text.encode())
    with pytest.raises(ValueError, match=says) as refused:
        load_params_file(str(f), 'learner')
    assert str(f) in str(refused.value)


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


def test_declare_parameter_strict_types_as_rclpy():
    rt, _ = make_runtime('learner', ['--transport', 'local', '--ros-args', '-p', 'seed:=4',
                                     '-p', 'competence:=1', '-p', 'flag:=false',
                                     '-p', 'xs:=[0]', '-p', 'm:=1.5'])
    assert rt.backend == 'local'
    assert rt.declare_parameter('seed', 0) == 4
    with pytest.raises(ValueError, match='expected a double, got integer 1'):
        rt.declare_parameter('competence', 0.25)  # rclpy: InvalidParameterTypeException
    with pytest.raises(ValueError, match='expected a double array, got integer array'):
        rt.declare_parameter('xs', [0.0, 4.0])
    assert rt.declare_parameter('flag', True) is False
    assert rt.declare_parameter('other', 'x') == 'x'
    with pytest.raises(ValueError, match='outside'):
        rt.declare_parameter('m', 0.5, ParamSpec(0.5, low=0.0, high=1.0))
    with pytest.raises(ValueError, match='not one of'):
        rt.declare_parameter('prior', 'z', ParamSpec('z', choices=('a', 'b')))
    assert rt.declare_parameter('arr', [1.0], ParamSpec([1.0])) == [1.0]
    rt.shutdown()


def test_live_parameter_set_rules():
    rt, _ = make_runtime('n', ['--transport', 'local'])
    rt.declare_parameter('fixed', 3, ParamSpec(3, 'a start-up value'))
    rt.declare_parameter('live', 0.5, ParamSpec(0.5, 'a live value', read_only=False, low=0.0,
                                                high=1.0))
    seen = []
    rt.add_on_set_parameter(lambda n, v: 'no odd tenths' if v == 0.3 else seen.append(v))
    assert rt.set_parameter('fixed', 4) == (False, 'parameter fixed is read-only: it is used '
                                                   'at start-up only')
    assert rt.set_parameter('nope', 1)[0] is False
    ok, why = rt.set_parameter('live', 1)
    assert not ok and 'expected a double' in why
    ok, why = rt.set_parameter('live', 2.0)
    assert not ok and 'outside' in why
    assert rt.set_parameter('live', 0.3) == (False, 'no odd tenths')
    assert rt.get_parameter('live') == 0.5
    assert rt.set_parameter('live', 0.75) == (True, '') and rt.get_parameter('live') == 0.75
    assert seen == [0.75]
    rt.shutdown()


def test_a_set_refused_part_way_is_set_back_whole():
    rt, _ = make_runtime('n', ['--transport', 'local'])
    for name in ('a', 'b'):
        rt.declare_parameter(name, 0.5, ParamSpec(0.5, read_only=False, low=0.0, high=1.0))
    core = {}
    rt.add_on_set_parameter(lambda n, v: 'b may not be 0' if (n, v) == ('b', 0.0)
                            else core.__setitem__(n, v))
    ok, why = rt.set_parameters_atomically([('a', 0.25), ('b', 0.0)])
    assert (ok, why) == (False, 'b may not be 0')
    assert rt.get_parameter('a') == 0.5 and core == {'a': 0.5}  # the node was set back too
    assert rt.set_parameters_atomically([('a', 0.25), ('b', 0.75)]) == (True, '')
    assert core == {'a': 0.25, 'b': 0.75} and rt.get_parameter('b') == 0.75
    rt.shutdown()


def test_double_arrays_hold_finite_numbers_only():
    rt, _ = make_runtime('n', ['--transport', 'local', '--ros-args', '-p', 'xs:=[0.0, .inf]'])
    with pytest.raises(ValueError, match='not finite'):
        rt.declare_parameter('xs', [0.0], ParamSpec([0.0]))
    rt.shutdown()


def test_lenient_coerce_for_benchmarks():
    with pytest.raises(ValueError):
        coerce('abc', 3, 'seed')
    # lists: any sequence (rclpy may hand back array.array), never a string
    assert coerce(array.array('d', [1.0, 2.0]), [0.0], 'smoothness') == [1.0, 2.0]
    assert coerce((3.0,), [0.0], 'smoothness') == [3.0]
    for bad in ('0.0, 4.0', 4.0):
        with pytest.raises(ValueError):
            coerce(bad, [0.0], 'smoothness')


def test_every_node_parameter_has_a_descriptor():
    from pf_ros.feedback_node import PARAMS as FEEDBACK
    from pf_ros.learner_node import PARAMS as LEARNER
    from pf_sim_bridge.executor_node import PARAMS as EXECUTOR
    for node, params in (('learner', LEARNER), ('executor', EXECUTOR), ('feedback', FEEDBACK)):
        bare = sorted(name for name, spec in params.items() if not spec.description)
        assert not bare, f'{node}: parameters without a ParamSpec (description, range): {bare}'
