"""A node given a bad command line stops with its reason and status 2, not a traceback."""
import subprocess
import sys

import pytest

CASES = [
    ('pf_ros.learner_node', ['--ros-args', '-p', 'competence:=abc'], 'competence'),
    ('pf_ros.learner_node', ['--transport', 'local', '--ros-args', '-p',
                             'smoothness:=[0.0, -4.0]'], 'smoothness'),
    ('pf_ros.feedback_node', ['--transport', 'bogus'], '--transport'),
    ('pf_sim_bridge.executor_node', ['--ros-args', '--params-file', '/no/such.yaml'],
     'no/such.yaml'),
    ('pf_sim_bridge.executor_node', ['--transport', 'local', '--ros-args', '-p',
                                     'task:=nosuch'], 'unknown task'),
    ('pf_sim_bridge.executor_node', ['--transport', 'local', '--ros-args', '-p',
                                     'task:=nao_lattice13', '-p', 'target:=moonwalk'],
     'target must be one of'),
    ('pf_ros.learner_node', ['--transport', 'local', '--ros-args', '--params-file',
                             '{bad_yaml}'], 'not valid YAML'),
    ('pf_ros.learner_node', ['--transport', 'local', '--ros-args', '-p', 'prior:=bogus'],
     'prior must be one of'),
]


@pytest.mark.parametrize('module,argv,reason', CASES)
def test_bad_command_line_exits_2_with_the_reason(module, argv, reason, tmp_path):
    bad_yaml = tmp_path / 'bad.yaml'
    bad_yaml.write_text('learner:\n  ros__parameters: [unclosed\n')
    argv = [a.format(bad_yaml=bad_yaml) for a in argv]
    code = f'import sys; from {module} import main; sys.exit(main({argv!r}))'
    proc = subprocess.run([sys.executable, '-P', '-c', code], capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 2, proc.stderr
    assert reason in proc.stderr
    assert 'Traceback' not in proc.stderr


def test_an_unreadable_session_file_stops_the_learner_and_is_left_untouched(tmp_path):
    garbage = b'not a database, but somebody\'s file'
    (tmp_path / 'session.sqlite').write_bytes(garbage)
    argv = ['--transport', 'local', '--ros-args', '-p', f'session_dir:={tmp_path}']
    code = f'import sys; from pf_ros.learner_node import main; sys.exit(main({argv!r}))'
    proc = subprocess.run([sys.executable, '-P', '-c', code], capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 2 and 'not a usable session database' in proc.stderr
    assert 'Traceback' not in proc.stderr
    assert (tmp_path / 'session.sqlite').read_bytes() == garbage
