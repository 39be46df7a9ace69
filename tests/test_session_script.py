"""The session script, scripts/session.sh (and teach.sh's options, checked alike).

scripts/session.sh: three real processes over the dds backend; success within the budget on the
13-posture humanoid lattice, the paper's cartpole and bicycle and the humanoid's reach, failure
exit on a spent budget, children always stopped, an unknown task refused.
"""
import json
import os
import subprocess

import pytest

pytest.importorskip('cyclonedds')
pytestmark = pytest.mark.usefixtures('dds_domain')

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def run_session(tmp_path, task, *args, timeout=600):
    env = dict(os.environ, PF_TRANSPORT='dds')  # ROS_DOMAIN_ID: the dds_domain fixture's
    env.pop('CYCLONEDDS_URI', None)  # session.sh sets the loopback config itself
    folder = tmp_path / task
    proc = subprocess.run(['bash', os.path.join(ROOT, 'scripts', 'session.sh'), task,
                           '--dir', str(folder), '--transport', 'dds'] + list(args),
                          cwd=str(tmp_path), env=env, capture_output=True, text=True,
                          timeout=timeout)
    pids = [int(p) for p in (folder / 'pids').read_text().split()]
    for pid in pids:  # every child is gone
        assert not os.path.exists(f'/proc/{pid}') or \
            open(f'/proc/{pid}/stat').read().split(')')[-1].split()[0] == 'Z'
    assert len(pids) == 3
    assert (folder / 'summary.json').exists(), proc.stdout + proc.stderr
    summary = json.loads((folder / 'summary.json').read_text())
    return proc, summary


def test_session_timeout_fails_and_stops_children(tmp_path):
    # the lattice's executor needs a minute before its first demonstration: a sure timeout
    proc, summary = run_session(tmp_path, 'nao_lattice13', '--budget', '30', '--timeout', '1')
    assert proc.returncode == 3, proc.stdout + proc.stderr
    assert summary['result'] == 'timeout' and 'summary: timeout' in proc.stdout


def test_session_humanoid_lattice13_succeeds_within_budget(tmp_path):
    proc, summary = run_session(tmp_path, 'nao_lattice13', '--budget', '30', '--timeout', '500')
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert summary['result'] == 'success'
    assert 1 <= summary['queries_to_success'] <= 30
    assert summary['rejected'] == {}
    lines = [ln for ln in proc.stdout.splitlines() if ln.startswith('query')]
    assert len(lines) == summary['queries'] and 'SUCCESS' in lines[-1]


def test_session_humanoid_reach_over_three_processes_improves(tmp_path):
    """nao_reach: vectors over dds, the learner's plugin model, scores on the recorded optimum."""
    quick = ['--learner-param', 'n_samples:=200', '--learner-param', 'restarts:=1',
             '--learner-param', 'max_steps:=2',
             '--learner-param', 'optimiser_options:="{budget: 12, processes: 1}"']
    proc, summary = run_session(tmp_path, 'nao_reach', '--budget', '3', '--timeout', '240',
                                *quick)
    assert summary['result'] in ('success', 'budget_spent'), proc.stdout + proc.stderr
    assert summary['rejected'] == {}
    scores = [line['normalised'] for line in summary['lines']]
    assert len(scores) == summary['queries'] >= 1
    # the first demonstration is optimal for a prior draw; an answer later the recommendation
    # is better than random parameters (0) and holds the hand up (reach optimum is 1)
    assert max(scores) > 0.5, summary['lines']


@pytest.mark.parametrize('task', ['cartpole', 'bicycle'])
def test_the_paper_continuous_worlds_run_over_three_processes(tmp_path, task):
    """The task files' defaults: LSPI (cartpole) and CMA-ES (bicycle) in the learner's plugin."""
    proc, summary = run_session(tmp_path, task, '--budget', '3', '--timeout', '240')
    assert summary['result'] in ('success', 'budget_spent'), proc.stdout + proc.stderr
    assert summary['rejected'] == {}
    scores = [line['normalised'] for line in summary['lines']]
    assert len(scores) == summary['queries'] >= 1
    # within three answers a recommendation keeps the pole up or rides upright for most of
    # the demonstration, where random actions score 0
    assert max(scores) > 0.5, summary['lines']


def test_whole_number_competences_reach_the_nodes_as_doubles(tmp_path):
    """--learner-competence 0 learns M_A online; --competence 1 is the scripted user's M_E."""
    proc, summary = run_session(tmp_path, 'gridworld', '--budget', '2', '--timeout', '120',
                                '--competence', '1', '--learner-competence', '0')
    logs = {n: (tmp_path / 'gridworld' / f'{n}.log').read_text()
            for n in ('learner', 'feedback')}
    assert summary['queries'] == 2 and summary['rejected'] == {}, proc.stdout + proc.stderr
    assert 'M_A=None' in logs['learner'] and 'refused' not in logs['learner']
    assert 'refused' not in logs['feedback']
    # learned: the estimate moves with the answers, where an assumed M_A would stay at 0.25
    assert all(line['noise_estimate'] != 0.25 for line in summary['lines'])


def test_an_unknown_task_is_refused_with_the_known_ones(tmp_path):
    proc = subprocess.run(['bash', os.path.join(ROOT, 'scripts', 'session.sh'), 'cartpol'],
                          cwd=str(tmp_path), capture_output=True, text=True, timeout=60)
    assert proc.returncode == 2
    assert "unknown task 'cartpol'" in proc.stderr and 'cartpole' in proc.stderr
    assert 'gridworld' in proc.stderr and not (tmp_path / 'sessions').exists()


@pytest.mark.parametrize('script', ['session.sh', 'teach.sh'])
def test_help_prints_the_scripts_header_and_no_task_prints_the_usage(tmp_path, script):
    path = os.path.join(ROOT, 'scripts', script)
    shown = subprocess.run(['bash', path, '--help'], cwd=str(tmp_path), capture_output=True,
                           text=True, timeout=30)
    assert shown.returncode == 0 and shown.stdout.startswith(
        open(path).read().splitlines()[1].lstrip('# '))
    assert 'TASK: ' in shown.stdout and '#' not in shown.stdout.split('\n')[0]
    for argv in ([], ['--seed', '3']):
        done = subprocess.run(['bash', path] + argv, cwd=str(tmp_path), capture_output=True,
                              text=True, timeout=30)
        assert done.returncode == 2 and done.stderr.startswith(f'usage: {script} TASK [')
        assert '--help for more' in done.stderr and done.stdout == ''
    assert not (tmp_path / 'sessions').exists()


@pytest.mark.parametrize('script, argv, says', [
    ('session.sh', ['--budget', 'x'], "--budget must be a whole number >= 1, got 'x'"),
    ('session.sh', ['--confirm', '0'], "--confirm must be a whole number >= 1, got '0'"),
    ('session.sh', ['--seed', '1.5'], "--seed must be a whole number >= 0, got '1.5'"),
    ('session.sh', ['--timeout', '-5'], "--timeout must be positive, got '-5'"),
    ('session.sh', ['--competence', 'abc'], "--competence must be a number, got 'abc'"),
    ('session.sh', ['--competence', '0'], "--competence must be positive, got '0'"),
    ('session.sh', ['--learner-competence', '-1'], '--learner-competence must be >= 0'),
    ('session.sh', ['--json'], '--json needs a value'),
    ('teach.sh', ['--seed', 'x'], "--seed must be a whole number >= 0, got 'x'"),
    ('teach.sh', ['--learner-competence', 'abc'], '--learner-competence must be a number'),
    ('teach.sh', ['--seed'], '--seed needs a value'),
    ('session.sh', ['--transport', 'local'], "must be auto, rclpy or dds, got 'local'"),
    ('teach.sh', ['--transport', 'foo'], "--transport must be auto, rclpy or dds, got 'foo'"),
])
def test_bad_options_are_refused_before_a_node_starts(tmp_path, script, argv, says):
    folder = tmp_path / 'never'
    done = subprocess.run(['bash', os.path.join(ROOT, 'scripts', script), 'gridworld',
                           '--dir', str(folder)] + argv, capture_output=True, text=True,
                          timeout=30)
    assert done.returncode == 2 and says in done.stderr
    assert not folder.exists()


def test_demo_help_prints_its_header_and_starts_nothing(tmp_path):
    path = os.path.join(ROOT, 'scripts', 'demo.sh')
    for flag in ('-h', '--help'):
        shown = subprocess.run(['bash', path, flag], cwd=str(tmp_path), capture_output=True,
                               text=True, timeout=30)
        assert shown.returncode == 0 and shown.stdout.startswith('Set up .venv')
        assert 'Usage: scripts/demo.sh' in shown.stdout and '#' not in shown.stdout
    assert not (tmp_path / 'sessions').exists()
