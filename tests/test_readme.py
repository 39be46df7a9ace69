"""
Every no-ROS shell example in README.md works as printed.

Each names a script or console command that exists, parses (bash -n) and uses only options
it knows; the cheap ones run. Sourcing scripts/setup.sh leaves the caller's shell options as
they were.
"""
import os
import re
import shlex
import subprocess
import sys

import pytest

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
#: console script -> its module
CONSOLE = {'pf-say': 'pf_ros.say', 'pf-status': 'pf_ros.status_cli', 'pf-report': 'pf_ros.report'}


def examples():
    """
    Return (line, words) of each command in the README's ```bash blocks.

    Outside the ROS sections (the ones that need ros2 are not run here).
    """
    text = open(os.path.join(ROOT, 'README.md'), encoding='utf-8').read()
    out = []
    for block in re.findall(r'```bash\n(.*?)```', text, re.S):
        if 'ros2 ' in block or 'colcon' in block:
            continue
        for line in block.splitlines():
            line = line.split('  #')[0].split(' # ')[0].strip()
            if line and not line.startswith('#'):
                out.append((line, shlex.split(line)))
    return out


EXAMPLES = examples()


def test_the_readme_has_the_examples_it_promises():
    commands = {w[0] for _, w in EXAMPLES}
    for name in ('scripts/demo.sh', 'scripts/test.sh', 'scripts/session.sh', 'source',
                 'pf-say', 'pf-status'):
        assert name in commands, commands


@pytest.mark.parametrize('line,words', EXAMPLES, ids=[line for line, _ in EXAMPLES])
def test_each_example_names_a_real_command_with_known_options(line, words):
    if words[0] == 'source':
        words = words[1:]
    if words[0].startswith('scripts/'):
        path = os.path.join(ROOT, words[0])
        assert os.access(path, os.X_OK) or words[0].endswith('setup.sh'), path
        assert subprocess.run(['bash', '-n', path]).returncode == 0
        known = open(path, encoding='utf-8').read()
        if 'exec "$ROOT/scripts/session.sh"' in known:  # demo.sh passes options through
            known += open(os.path.join(ROOT, 'scripts', 'session.sh'), encoding='utf-8').read()
        flags = [w for w in words[1:] if w.startswith('--')]
        for flag in flags:
            assert f'{flag})' in known, f'{words[0]} does not take {flag}'
    else:
        assert words[0] in CONSOLE, f'unknown command {words[0]}'
        proc = subprocess.run([sys.executable, '-P', '-m', CONSOLE[words[0]], '--transport',
                               'local', '--help'], capture_output=True, text=True, timeout=60)
        assert proc.returncode == 0 and 'usage:' in proc.stdout, proc.stderr
        for flag in (w for w in words[1:] if w.startswith('--')):
            assert flag in proc.stdout, f'{words[0]} does not take {flag}'


def test_sourcing_setup_keeps_the_callers_shell_options():
    script = ('set +e +u; set -o | sort > "$T/before"; source scripts/setup.sh >/dev/null 2>&1; '
              'echo "rc=$?"; set -o | sort > "$T/after"; diff "$T/before" "$T/after" && '
              'echo same; command -v pf-say')
    proc = subprocess.run(['bash', '-c', script], cwd=ROOT, capture_output=True, text=True,
                          env=dict(os.environ, T=os.environ.get('TMPDIR', '/tmp')),
                          timeout=600)
    assert 'rc=0' in proc.stdout and 'same' in proc.stdout, proc.stdout + proc.stderr
    assert proc.stdout.strip().endswith('pf-say')


def test_the_gridworld_session_example_runs_as_printed(dds_domain, tmp_path):
    pytest.importorskip('cyclonedds')
    (line, words), = [(ln, w) for ln, w in EXAMPLES if w[:2] == ['scripts/session.sh',
                                                                 'gridworld']]
    env = dict(os.environ, PF_TRANSPORT='dds')
    env.pop('CYCLONEDDS_URI', None)  # session.sh sets the loopback config itself
    proc = subprocess.run(['bash', os.path.join(ROOT, words[0])] + words[1:]
                          + ['--dir', str(tmp_path / 's')], cwd=ROOT, env=env,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-2000:]
    assert 'summary: success' in proc.stdout


def test_the_readme_gives_every_schemas_current_version():
    from pf_msgs_py.schemas import VERSIONS
    text = ' '.join(open(os.path.join(ROOT, 'README.md'), encoding='utf-8').read().split())
    said = re.search(r'Current versions: (.*?)\.(?: |$)', text).group(1)
    said = re.sub(r'\([^)]*\)', '', said)  # what each version added
    stated = {}
    for names, version in re.findall(r'((?:[A-Z]\w*(?:, | and )?)+) (\d+)', said):
        for name in re.split(r', | and ', names.strip(', ')):
            stated[f'pf_msgs/{name}'] = int(version)
    assert stated == VERSIONS
