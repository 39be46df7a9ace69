"""A node given a bad command line stops with its reason and status 2, not a traceback."""
import subprocess
import sys

import pytest

from pf_ros.runtime import rclpy_available

try:
    import cyclonedds  # noqa: F401
    DDS = True
except ImportError:
    DDS = False

BACKENDS = [
    'local', pytest.param('dds', marks=pytest.mark.skipif(not DDS, reason='no cyclonedds')),
    pytest.param('rclpy', marks=pytest.mark.skipif(
        not rclpy_available(), reason='rclpy (ROS 2) is not installed')),
]
pytestmark = pytest.mark.usefixtures('dds_domain')  # never domain 0, a user's graph
L, F, E = 'pf_ros.learner_node', 'pf_ros.feedback_node', 'pf_sim_bridge.executor_node'
CASES = [
    (L, ['-p', 'competence:=abc'], 'parameter competence: expected a double, got string'),
    (L, ['-p', 'competence:=1'], 'parameter competence: expected a double, got integer 1'),
    (L, ['-p', 'smoothness:=[0]'], 'parameter smoothness: expected a double array, got integer'),
    (L, ['-p', 'smoothness:=[0.0, -4.0]'], 'smoothness'),
    (L, ['-p', 'prior:=bogus'], "parameter prior: 'bogus' is not one of"),
    (L, ['-p', 'n_samples:=0'], 'parameter n_samples: 0 is outside'),
    (E, ['--params-file', '/no/such.yaml'], 'no/such.yaml'),
    (E, ['-p', 'task:=nosuch'], "parameter task: 'nosuch' is not one of"),
    (E, ['-p', 'task:=nao_lattice13', '-p', 'target:=moonwalk'], 'target must be one of'),
    (F, ['-p', 'mode:=shouting'], "parameter mode: 'shouting' is not one of"),
    (L, ['--params-file', '{bad_yaml}'], 'not valid YAML'),
]


@pytest.mark.parametrize('backend', BACKENDS)
@pytest.mark.parametrize('module,ros_args,reason', CASES)
def test_bad_parameter_exits_2_with_the_reason(module, ros_args, reason, backend, tmp_path):
    bad_yaml = tmp_path / 'bad.yaml'
    bad_yaml.write_text('learner:\n  ros__parameters: [unclosed\n')
    ros_args = [a.format(bad_yaml=bad_yaml) for a in ros_args]
    argv = ['--transport', backend, '--ros-args'] + ros_args
    code = f'import sys; from {module} import main; sys.exit(main({argv!r}))'
    proc = subprocess.run([sys.executable, '-P', '-c', code], capture_output=True, text=True,
                          timeout=60, cwd=str(tmp_path))
    assert proc.returncode == 2, proc.stderr
    assert reason in proc.stderr
    assert 'Traceback' not in proc.stderr


def test_bad_transport_exits_2():
    code = ('import sys; from pf_ros.feedback_node import main; '
            'sys.exit(main(["--transport", "x"]))')
    proc = subprocess.run([sys.executable, '-P', '-c', code], capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 2 and '--transport' in proc.stderr


def test_an_unreadable_session_file_stops_the_learner_and_is_left_untouched(tmp_path):
    garbage = b"not a database, but somebody's file"
    (tmp_path / 'session.sqlite').write_bytes(garbage)
    argv = ['--transport', 'local', '--ros-args', '-p', f'session_dir:={tmp_path}']
    code = f'import sys; from pf_ros.learner_node import main; sys.exit(main({argv!r}))'
    proc = subprocess.run([sys.executable, '-P', '-c', code], capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 2 and 'not a usable session database' in proc.stderr
    assert 'Traceback' not in proc.stderr
    assert (tmp_path / 'session.sqlite').read_bytes() == garbage


@pytest.mark.parametrize('text', [
    'new #' + '9' * 5000, '{"winner": ' + '[' * 50000 + ']' * 50000 + '}', 'x' * 100000,
    'new\x00', '{"winner": "new", "query_id": 1e400}', '#-3 new', 'NaN'])
def test_pf_say_refuses_hostile_answers_with_a_reason(text, capsys):
    from pf_ros import say
    assert say.main([text, '--transport', 'local', '--timeout', '0.1']) == 1
    err = capsys.readouterr().err
    assert err.startswith('pf-say: ') and 'Traceback' not in err
