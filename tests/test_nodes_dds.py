"""The three nodes as real processes over the dds backend.

Malformed input on every topic is refused, counted in /pf/status and changes nothing; no node dies
of it; pf-say answers; a restarted learner resumes its session from the store.
"""
import json
import os
import signal
import subprocess
import sys
import time

import pytest

pytest.importorskip('cyclonedds')

from pf_msgs_py import (  # noqa: E402
    BestPolicy, Candidate, Command, decode, Demonstration, encode, MessageError, Preference,
    Query, Status, Transitions,
)
from pf_ros.graph import reader_qos, TOPICS  # noqa: E402
from pf_ros.runtime.dds import DdsRuntime  # noqa: E402

BIN = os.path.dirname(sys.executable)
FAST = ['-p', 'n_samples:=200', '-p', 'restarts:=2', '-p', 'max_steps:=3']


def command(name):
    exe = os.path.join(BIN, name)
    if os.path.exists(exe):
        return [exe]
    module = {'pf-learner': 'pf_ros.learner_node', 'pf-feedback': 'pf_ros.feedback_node',
              'pf-say': 'pf_ros.say', 'pf-executor': 'pf_sim_bridge.executor_node'}[name]
    return [sys.executable, '-m', module]


@pytest.fixture
def env(dds_domain):
    return dict(os.environ)


class Graph:
    """The nodes' processes of one test."""

    def __init__(self, env, cwd):
        self.env, self.cwd, self.procs = env, str(cwd), {}

    def start(self, name, exe, *args):
        log = open(os.path.join(self.cwd, name + '.log'), 'w')
        self.procs[name] = subprocess.Popen(
            command(exe) + ['--transport', 'dds', '--ros-args'] + list(args),
            cwd=self.cwd, env=self.env, stdout=log, stderr=subprocess.STDOUT)

    def stop(self, name):
        p = self.procs.pop(name)
        p.send_signal(signal.SIGTERM)
        return p.wait(timeout=20)

    def alive(self):
        return {n: p.poll() is None for n, p in self.procs.items()}

    def close(self):
        for name in list(self.procs):
            try:
                self.stop(name)
            except subprocess.TimeoutExpired:
                self.procs.get(name, None) and self.procs[name].kill()


class Probe:
    """A test-side node: latest status per node and the queries seen."""

    def __init__(self, namespace='/'):
        self.rt = DdsRuntime('probe', namespace)
        self.status = {}
        self.queries = []
        self.rt.create_subscription(TOPICS['status'][0], self._on_status, reader_qos('status'))
        self.rt.create_subscription(TOPICS['query'][0], self._on_query, reader_qos('query'))
        self.pubs = {}

    def _on_status(self, data):
        st = decode(data, Status)
        self.status[st.node] = st

    def _on_query(self, data):
        self.queries.append(decode(data, Query))

    def pub(self, key):
        if key not in self.pubs:  # depth 10: a burst must not overwrite undelivered samples
            self.pubs[key] = self.rt.create_publisher(TOPICS[key][0], reader_qos(key))
            assert self.rt.wait_for_subscribers(self.pubs[key], 1, timeout_s=10), key
            self.rt.spin(timeout_s=0.2)  # all the readers of the topic, not just the first
        return self.pubs[key]

    def wait(self, cond, timeout=30.0):
        return self.rt.spin(until=cond, timeout_s=timeout)

    def rejected(self, node):
        st = self.status.get(node)
        return st.rejected if st else {}


def answer(graph, text, timeout=20):
    return subprocess.run(command('pf-say') + [text, '--transport', 'dds', '--timeout',
                                               str(timeout)],
                          cwd=graph.cwd, env=graph.env, capture_output=True, text=True,
                          timeout=timeout + 20)


def test_bad_input_never_kills_and_session_resumes(env, tmp_path):
    graph = Graph(env, tmp_path)
    session = str(tmp_path / 'session')
    probe = Probe()
    try:
        graph.start('executor', 'pf-executor', '-p', 'n_triplets:=1000')
        graph.start('learner', 'pf-learner', '-p', f'session_dir:={session}', *FAST)
        graph.start('feedback', 'pf-feedback', '-p', 'mode:=topic')
        assert probe.wait(lambda: probe.status.get('learner') is not None
                          and probe.status['learner'].state == 'waiting_answer', 60), \
            open(tmp_path / 'learner.log').read()
        before = probe.status['learner']
        qid = before.open_query_id
        nan_demo = ('{"schema": "pf_msgs/Demonstration", "version": 1, "policy_id": 1, '
                    '"task": "gridworld", "features": [NaN]}')
        bad = {
            'demonstration': ['{{{', '"just a string"',
                              json.dumps({'schema': 'pf_msgs/Demonstration', 'version': 4}),
                              json.dumps({'schema': 'pf_msgs/Demonstration', 'version': 1}),
                              nan_demo,
                              encode(Demonstration(policy_id=0, task='gridworld',
                                                   features=[0.04] * 25)),
                              encode(Demonstration(policy_id=77, task='gridworld',
                                                   features=[0.1, 0.9]))],
            'preference': ['nope', encode(Preference(query_id=qid + 10, winner='new')),
                           encode(Preference(query_id=0, winner='best')),
                           json.dumps({'schema': 'pf_msgs/Preference', 'version': 1,
                                       'query_id': qid, 'winner': 'maybe'})],
            'transitions': ['[]', encode(Transitions(task='other', n_states=1, n_actions=1,
                                                     triplets=[[0, 0, 0]]))],
            'candidate': ['x', encode(Candidate(policy_id=90, task='gridworld', actions=[9]))],
            'best_policy': [encode(BestPolicy(iteration=1, task='gridworld', actions=[0]))],
            'command': ['reset please', json.dumps({'schema': 'pf_msgs/Command', 'version': 1,
                                                    'command': 'format_disk'})],
            'feedback': ['perhaps', f'new #{qid + 3}', '', 'best #'],
        }
        for key, payloads in bad.items():
            for payload in payloads:
                probe.pub(key).publish(payload)
        n_cmd = len(bad['command'])  # every node reads /pf/command
        n_bad_learner = sum(len(bad[k]) for k in ('demonstration', 'preference', 'transitions'))
        counts = {'learner': n_bad_learner + n_cmd, 'executor': 3 + n_cmd,
                  'feedback': len(bad['feedback']) + n_cmd}

        def all_counted():
            return all(probe.status.get(n) is not None
                       and probe.status[n].rejected_total >= c for n, c in counts.items())

        assert probe.wait(all_counted, 30), {n: s.rejected for n, s in probe.status.items()}
        time.sleep(0.5)
        probe.rt.spin(timeout_s=0.5)
        learner = probe.status['learner']
        for reason in ('demonstration:not_json', 'demonstration:not_object',
                       'demonstration:wrong_version', 'demonstration:missing_field',
                       'demonstration:not_finite', 'demonstration:stale_policy',
                       'demonstration:unknown_policy', 'preference:not_json',
                       'preference:unknown_query', 'preference:bad_value',
                       'transitions:not_object', 'transitions:wrong_task',
                       'command:not_json', 'command:bad_value'):
            assert learner.rejected.get(reason, 0) >= 1, (reason, learner.rejected)
        assert 'preference:stale_query' in learner.rejected or \
            'preference:unknown_query' in learner.rejected
        assert learner.n_answers == 0 and learner.open_query_id == qid  # nothing changed
        assert learner.best_policy_id == before.best_policy_id
        assert probe.rejected('executor').keys() >= {'candidate:not_json',
                                                     'candidate:wrong_dimension',
                                                     'best_policy:wrong_dimension'}
        assert probe.rejected('feedback').keys() >= {'feedback:bad_feedback',
                                                     'feedback:unknown_query'}
        assert all(graph.alive().values()), graph.alive()

        # a person answers from the CLI; a repeat for the same query is refused
        done = answer(graph, f'new #{qid}')
        assert done.returncode == 0, done.stdout + done.stderr
        assert probe.wait(lambda: probe.status['learner'].n_answers == 1, 30)
        again = answer(graph, f'best #{qid}')
        assert again.returncode == 1 and 'duplicate_answer' in again.stdout, again.stdout
        assert probe.wait(lambda: probe.status['learner'].state == 'waiting_answer', 30)
        open_after = probe.status['learner'].open_query_id
        assert open_after > qid

        # restart the learner on the same session folder: it resumes with the stored answer
        assert graph.stop('learner') == 0
        graph.start('learner', 'pf-learner', '-p', f'session_dir:={session}', *FAST)
        probe.status.pop('learner')
        assert probe.wait(lambda: probe.status.get('learner') is not None
                          and probe.status['learner'].state == 'waiting_answer', 60)
        resumed = probe.status['learner']
        assert resumed.n_answers == 1 and resumed.session == learner.session
        done = answer(graph, 'tie')
        assert done.returncode == 0, done.stdout + done.stderr
        assert probe.wait(lambda: probe.status['learner'].n_answers == 2, 30)
        assert all(graph.alive().values())
    finally:
        graph.close()
        probe.rt.shutdown()
    with pytest.raises(MessageError):
        decode('{}', Command)


def test_terminal_mode_prompts_and_takes_typed_answers(env, tmp_path):
    graph = Graph(env, tmp_path)
    probe = Probe()
    try:
        graph.start('executor', 'pf-executor')
        graph.start('learner', 'pf-learner', *FAST)
        term = subprocess.Popen(command('pf-feedback') + ['--transport', 'dds', '--ros-args',
                                                          '-p', 'mode:=terminal'],
                                cwd=str(tmp_path), env=env, stdin=subprocess.PIPE,
                                stdout=subprocess.PIPE, stderr=subprocess.DEVNULL, text=True)
        graph.procs['feedback'] = term
        assert probe.wait(lambda: probe.status.get('learner') is not None
                          and probe.status['learner'].state == 'waiting_answer', 60)
        qid = probe.status['learner'].open_query_id
        lines = iter(term.stdout.readline, '')
        assert 'one word a line' in ''.join(next(lines) for _ in range(2))  # not a tty
        assert any(f'== query #{qid} ==' in line for line in lines)
        term.stdin.write('what?\n')
        term.stdin.write(f'best #{qid}\n')
        term.stdin.flush()
        assert probe.wait(lambda: probe.status['learner'].n_answers == 1, 30)
        assert probe.wait(lambda: probe.rejected('feedback').get('terminal:bad_feedback') == 1,
                          10)
        assert all(graph.alive().values())
        probe.pub('command').publish(encode(Command(command='stop')))  # every node stops
        for name in list(graph.procs):
            assert graph.procs.pop(name).wait(timeout=20) == 0, name
    finally:
        graph.close()
        probe.rt.shutdown()


def test_two_sessions_in_two_namespaces_do_not_cross_talk(env, tmp_path):
    """Two whole scripted sessions on one domain, under -r __ns:=/s1 and /s2."""
    graph = Graph(env, tmp_path)
    probes = {}
    try:
        for ns in ('/s1', '/s2'):
            remap = ['-r', f'__ns:={ns}']
            graph.start(f'executor{ns[1:]}', 'pf-executor', *remap, '-p', 'n_triplets:=300')
            graph.start(f'learner{ns[1:]}', 'pf-learner', *remap, *FAST)
            graph.start(f'feedback{ns[1:]}', 'pf-feedback', *remap, '-p', 'mode:=scripted')
            probes[ns] = Probe(namespace=ns)

        def answered(p, n):
            return p.status.get('learner') is not None and p.status['learner'].n_answers >= n

        for p in probes.values():
            assert p.wait(lambda: answered(p, 3), 60), (graph.alive(), p.status)
        sessions = {ns: p.status['learner'].session for ns, p in probes.items()}
        assert sessions['/s1'] != sessions['/s2']
        for ns, p in probes.items():
            p.rt.spin(timeout_s=0.3)
            for node in ('learner', 'executor', 'feedback'):
                assert p.status[node].rejected_total == 0, (ns, node, p.status[node].rejected)
            assert p.status['feedback'].session == sessions[ns]
            assert {q.session for q in p.queries} == {sessions[ns]}
        assert all(graph.alive().values()), graph.alive()
    finally:
        graph.close()
        for p in probes.values():
            p.rt.shutdown()


def test_two_executors_serve_one_learner_and_one_dies(env, tmp_path):
    """Candidates go to a live executor; when one is killed its work is taken over."""
    import sqlite3
    graph = Graph(env, tmp_path)
    session = str(tmp_path / 'session')
    probe = Probe()
    try:
        for name in ('executor_a', 'executor_b'):
            graph.start(name, 'pf-executor', '-r', f'__node:={name}', '-p', 'n_triplets:=300')
        graph.start('learner', 'pf-learner', *FAST, '-p', f'session_dir:={session}',
                    '-p', 'demonstration_timeout_s:=2.0')
        graph.start('feedback', 'pf-feedback', '-p', 'mode:=scripted')

        def answers():
            st = probe.status.get('learner')
            return st.n_answers if st is not None else 0

        def ran():
            if not os.path.exists(os.path.join(session, 'session.sqlite')):
                return []
            db = sqlite3.connect(os.path.join(session, 'session.sqlite'))
            try:
                return [json.loads(info).get('executor') for (info,) in
                        db.execute('SELECT info FROM demonstrations ORDER BY policy_id')]
            except sqlite3.OperationalError:  # the learner has not made its tables yet
                return []
            finally:
                db.close()

        # whichever executor describes the world first serves first; once both are known the
        # work goes to executor_a (name order): kill it once it has served
        assert probe.wait(lambda: answers() >= 3 and 'executor_a' in ran(), 60), (
            graph.alive(), probe.status, ran())
        graph.procs['executor_a'].kill()          # SIGKILL: no goodbye
        graph.procs.pop('executor_a').wait(timeout=10)
        before = len(ran())
        reached = answers()
        assert probe.wait(lambda: answers() >= reached + 3, 60), probe.status.get('learner')
        after = ran()[before + 1:]  # (the one after the kill may be a's last, in flight)
        assert after and set(after) == {'executor_b'}, ran()  # the survivor took the work over
    finally:
        graph.close()
        probe.rt.shutdown()
