"""
scripts/teach.sh on a pseudo-terminal over real processes (gridworld, dds).

A person sees both runs of each question as text maps, keys answer, undo, Ctrl-C while an
answer is in flight, a restart resumes, and the session's SQLite archive holds exactly the
answers the terminal showed as taken.
"""
import os
import signal
import sqlite3
import subprocess
import sys
import time

import pytest

pytest.importorskip('cyclonedds')
ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, 'scripts'))
from teach_driver import TeachDriver  # noqa: E402, I100, I202

TAKEN = r'taken: query #(\d+): (NEW is better|BEST stays|a tie|skipped)'
WORD = {'NEW is better': 'new', 'BEST stays': 'best', 'a tie': 'tie', 'skipped': 'skip'}


def standing_answers(db_path):
    """
    Return query id -> answer of the answers that stand.

    A retracted one, if the store keeps it flagged, does not.
    """
    db = sqlite3.connect(db_path)
    try:
        cols = [r[1] for r in db.execute('PRAGMA table_info(answers)')]
        flag = next((c for c in ('retracted', 'undone') if c in cols), None)
        rows = db.execute('SELECT query_id, answer' + (f', {flag}' if flag else '')
                          + ' FROM answers ORDER BY t').fetchall()
    finally:
        db.close()
    return {r[0]: r[1] for r in rows if not (flag and r[2])}


def answer(d, key, expected):
    d.key(key)
    m = d.expect(TAKEN, 30)
    expected[int(m.group(1))] = WORD[m.group(2)]
    return int(m.group(1))


def test_teach_keys_undo_ctrl_c_and_resume_keep_exactly_the_answers(dds_domain, tmp_path):
    env = dict(os.environ, PF_NO_VIEWER='1', PF_TRANSPORT='dds')
    env.pop('CYCLONEDDS_URI', None)  # teach.sh sets the loopback config itself
    folder = tmp_path / 'teach'
    args = ['--dir', str(folder), '--transport', 'dds']
    expected = {}
    d = TeachDriver('gridworld', args, env=env, log=str(tmp_path / 'screen1.log'))
    try:
        d.expect(r'pf-say --session \S+ new', 60)
        d.expect(r'== query #1 ==', 120)
        # both runs as text maps under their titles, the legend once (the GIFs beside them)
        d.expect(r'NEW \(policy \d+\) +BEST so far \(policy \d+\)', 10)
        d.expect(r'time spent \(early steps count more\)', 10)
        assert (folder / 'render' / 'policy_0.txt').exists()
        assert (folder / 'render' / 'policy_0.gif').exists()
        answer(d, 'n', expected)
        d.expect(r'== query #2 ==', 60)
        answer(d, 'b', expected)
        d.expect(r'== query #3 ==', 60)
        before_undo = d.pos
        d.key('u')
        m = d.expect(r'undone: your answer to query #2|NOT taken by the learner: (.*)', 30)
        undone = m.group(0).startswith('undone')
        if undone:
            del expected[2]
            d.pos = before_undo  # the re-opened query may show before the acknowledgement
            d.expect(r'== query #2 ==', 60)  # asked again
            after_query = d.pos
            d.pos = before_undo              # or after it
            d.expect(r'undone', 30)
            d.pos = max(d.pos, after_query)
        else:  # the learner-side undo is not on this branch: refused, with the reason
            assert 'undo' in m.group(1)
        answer(d, 't', expected)
        d.expect(r'== query #\d+ ==', 60)
        # a second terminal, with none of the session's settings but its folder
        other = dict(env, ROS_DOMAIN_ID='0')
        say = subprocess.run([sys.executable, '-P', '-m', 'pf_ros.say', '--session', str(folder),
                              'new'], env=other, capture_output=True, text=True, timeout=60)
        assert say.returncode == 0, say.stdout + say.stderr
        status = subprocess.run([sys.executable, '-P', '-m', 'pf_ros.status_cli', '--session',
                                 str(folder)], env=other, capture_output=True, text=True,
                                timeout=60)
        assert status.returncode == 0 and 'learner    waiting_' in status.stdout, \
            status.stdout + status.stderr
        assert '  executor ' in status.stdout and 'session:  ' in status.stdout
        d.expect(r'from another terminal \(pf-say\): new', 10)
        m = d.expect(TAKEN, 30)
        expected[int(m.group(1))] = WORD[m.group(2)]
        d.expect(r'== query #\d+ ==', 60)
        d.key('s')
        d.expect(r'sent: query #\d+: skipped', 10)
        d.interrupt()  # Ctrl-C with the answer in flight
        m = d.expect(TAKEN, 30)
        expected[int(m.group(1))] = 'skip'
        d.expect(rf'session left with {len(expected)} answers stored', 30)
        assert d.wait(60) == 130  # teach.sh ends as interrupted, after storing
    finally:
        d.close()
    assert standing_answers(str(folder / 'session.sqlite')) == expected
    if undone:  # the learner keeps the retracted answer as a fact of its own
        db = sqlite3.connect(str(folder / 'session.sqlite'))
        assert db.execute('SELECT query_id, answer FROM retracted').fetchall() == [(2, 'best')]
        db.close()

    d = TeachDriver('gridworld', args, env=env, log=str(tmp_path / 'screen2.log'))
    try:
        d.expect(r'\(resuming\)', 60)
        d.expect(r'== query #\d+ ==', 120)
        d.pos = 0  # the learner's status (resumed) may come just before or after its query
        d.expect(rf'resumed session \w+: {len(expected)} answers already stored', 30)
        answer(d, 'n', expected)
        time.sleep(0.2)
        d.key('q')
        d.expect(r'bye', 30)
        assert d.wait(60) == 0
    finally:
        d.close()
    assert standing_answers(str(folder / 'session.sqlite')) == expected
    for pid in (folder / 'pids').read_text().split():  # every node stopped
        assert not os.path.exists(f'/proc/{pid}') or \
            open(f'/proc/{pid}/stat').read().split(')')[-1].split()[0] == 'Z'


def test_teach_tells_the_person_when_a_node_stops(dds_domain, tmp_path):
    env = dict(os.environ, PF_NO_VIEWER='1', PF_TRANSPORT='dds')
    env.pop('CYCLONEDDS_URI', None)
    folder = tmp_path / 'teach'
    d = TeachDriver('gridworld', ['--dir', str(folder), '--transport', 'dds'], env=env,
                    log=str(tmp_path / 'screen.log'))
    try:
        d.expect(r'== query #1 ==', 120)
        learner = int((folder / 'pids').read_text().split()[1])  # executor, learner
        os.kill(learner, signal.SIGKILL)  # as the kernel's OOM killer would
        m = d.expect(r'the learner node stopped; its log \((\S+)\) ends: (.*)', 10)
        assert m.group(1) == str(folder / 'learner.log') and 'learner ready' in m.group(2)
        d.expect(rf'q quits, and the same command with --dir {folder} resumes', 5)
        d.key('q')
        d.expect(r'bye', 30)
        assert d.wait(60) == 0
    finally:
        d.close()
