"""A node given a bad command line stops with its reason and status 2, not a traceback."""
import os
import select
import subprocess
import sys
import time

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


@pytest.mark.parametrize('backend', BACKENDS)
def test_a_parameter_the_node_does_not_have_is_refused_with_the_reason(backend, tmp_path):
    argv = ['--transport', backend, '--ros-args', '-p', 'competance:=0.5',
            '-p', 'use_sim_time:=false']  # a typo, and a parameter every ROS 2 node has
    code = f'import sys; from pf_ros.learner_node import main; sys.exit(main({argv!r}))'
    proc = subprocess.Popen([sys.executable, '-P', '-c', code], stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, cwd=str(tmp_path))
    out, fd = b'', proc.stdout.fileno()

    def read(wait_s):  # raw reads: a buffered readline may hold lines select cannot see
        nonlocal out
        if select.select([fd], [], [], wait_s)[0]:
            out += os.read(fd, 65536)
            return True
        return False

    deadline = time.monotonic() + 60
    try:
        while time.monotonic() < deadline and b'refused' not in out:
            read(1.0)
        time.sleep(0.5)  # and nothing refused after it (use_sim_time)
        while read(0.5) and proc.poll() is None:
            pass
    finally:
        proc.terminate()
        proc.wait(timeout=30)
    seen = out.decode(errors='replace').splitlines(keepends=True)
    refused = [s for s in seen if 'refused to set parameter' in s]
    assert len(refused) == 1, ''.join(seen)
    assert 'parameter competance: learner has no such parameter (a typo?)' in refused[0]
    assert ' competence,' in refused[0]  # the parameters it has, to find the right one
    assert sum('no such parameter' in s for s in seen) == 1, ''.join(seen)  # logged once


def test_only_undeclared_names_are_refused_and_each_is_counted():
    from pf_ros.runtime.local import LocalBus, LocalRuntime
    rt = LocalRuntime('n', LocalBus(), parameters={'a': 1, 'b_typo': 2, 'use_sim_time': True})
    refused = []
    rt.add_on_refused_parameter(lambda name, reason: refused.append(name))
    assert rt.declare_parameter('a', 0) == 1
    assert rt.refuse_undeclared(['a', 'b_typo', 'use_sim_time']) == ['b_typo']
    assert refused == ['b_typo'] and rt.parameters() == {'a': 1}


@pytest.mark.parametrize('module', [L, F, E])
def test_help_lists_every_parameter_and_starts_no_node(module, capsys, monkeypatch):
    import importlib
    mod = importlib.import_module(module)
    monkeypatch.setattr('pf_ros.graph.make_runtime', None)  # calling it would fail the test
    assert mod.main(['--help']) == 0
    out = capsys.readouterr().out
    name = module.split('.')[-1].replace('_node', '')
    assert out.startswith(f'usage: pf-{name} [--transport auto|rclpy|dds|local] [--ros-args')
    assert mod.__doc__.strip().splitlines()[0] in out
    listed = [line.split(':')[0].strip() for line in out.splitlines()
              if line.startswith('  ') and not line.startswith('   ')]
    assert listed == list(mod.PARAMS)
    flat = ' '.join(out.split())
    for spec in mod.PARAMS.values():  # each description, as wrapped for the terminal
        assert ' '.join(spec.description.split()) in flat


@pytest.mark.parametrize('argv', [['--bogus'], ['positional'], ['--transport', 'dds', 'x']])
def test_an_argument_nothing_takes_is_refused_before_a_node_starts(argv, capsys, monkeypatch):
    from pf_ros import learner_node
    monkeypatch.setattr('pf_ros.graph.make_runtime', None)
    assert learner_node.main(argv) == 2
    err = capsys.readouterr().err
    assert f'learner: unknown argument {argv[-1]!r} (pf-learner --help' in err


def test_pf_say_takes_only_refusals_of_answers_for_its_own():
    """A re-sent query the feedback node finds stale meanwhile is not the answer's refusal."""
    from pf_msgs_py import Status
    from pf_ros import say

    def status(last='query:stale_query: #1: the learner is past it', **rejected):
        return Status(node='feedback', state='ready', last_rejection=last,
                      rejected={k.replace('__', ':'): n for k, n in rejected.items()})

    before = say._ours(status(feedback__not_last_answer=1))
    assert say._ours(status(feedback__not_last_answer=1, query__stale_query=1)) == before
    ours = status(feedback__not_last_answer=1, feedback__duplicate_answer=1,
                  query__stale_query=2)
    assert say._ours(ours) != before
    assert say._new_refusal(before, ours) == 'feedback:duplicate_answer'
    ours.last_rejection = 'feedback:duplicate_answer: query 1 was answered'
    assert say._new_refusal(before, ours) == 'feedback:duplicate_answer: query 1 was answered'
