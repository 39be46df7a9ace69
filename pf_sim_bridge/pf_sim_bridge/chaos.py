"""
A session's nodes as separate processes over dds, killed and restarted on purpose.

For the self-healing tests and ``scripts/bench_reliability.py``: :class:`NodeProcs` starts,
SIGKILLs and restarts the learner, executor and feedback node; :class:`SessionProbe` is a
test-side node that records every status, the answers the feedback side sent and the
candidates the learner sent; :func:`audit` compares a session store with those answers
(none lost, none doubled).
"""
import os
import signal
import sqlite3
import subprocess
import sys
import time
from typing import Any, Callable, Dict, List, Optional, Sequence, Set, Tuple

from pf_msgs_py import Candidate, decode, MessageError, Preference, Status
from pf_ros.graph import reader_qos, TOPICS
from pf_ros.runtime import QosProfile

#: console script -> module, when the scripts are not installed beside the interpreter
MODULES = {'pf-learner': 'pf_ros.learner_node', 'pf-feedback': 'pf_ros.feedback_node',
           'pf-say': 'pf_ros.say', 'pf-executor': 'pf_sim_bridge.executor_node'}
#: node name -> console script
EXES = {'learner': 'pf-learner', 'executor': 'pf-executor', 'feedback': 'pf-feedback'}


def command(exe: str) -> List[str]:
    """Return the command line that runs a console script of the suite."""
    path = os.path.join(os.path.dirname(sys.executable), exe)
    return [path] if os.path.exists(path) else [sys.executable, '-m', MODULES[exe]]


class NodeProcs:
    """The nodes of one session as processes: ``args[name]`` are each one's ROS arguments."""

    def __init__(self, env: Dict[str, str], cwd: str, args: Dict[str, Sequence[str]]):
        self.env, self.cwd, self.args = env, str(cwd), {k: list(v) for k, v in args.items()}
        self.procs: Dict[str, subprocess.Popen] = {}
        self.starts: Dict[str, int] = {}

    def start(self, name: str) -> None:
        """Start (or restart) a node; its output goes to ``cwd/<name>.log`` (appended)."""
        exe = EXES[name.split('_')[0]]  # executor_a: an executor
        with open(os.path.join(self.cwd, name + '.log'), 'a') as log:
            self.procs[name] = subprocess.Popen(
                command(exe) + ['--transport', 'dds', '--ros-args'] + self.args[name],
                cwd=self.cwd, env=self.env, stdout=log, stderr=subprocess.STDOUT)
        self.starts[name] = self.starts.get(name, 0) + 1

    def kill(self, name: str) -> None:
        """SIGKILL a node (no goodbye) and reap it."""
        p = self.procs.pop(name)
        p.kill()
        p.wait(timeout=10)

    def stop(self, name: str, timeout: float = 20.0) -> Optional[int]:
        """Stop a node with SIGTERM; return its exit status (None if it had to be killed)."""
        p = self.procs.pop(name)
        p.send_signal(signal.SIGTERM)
        try:
            return p.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            p.kill()
            p.wait(timeout=10)
            return None

    def crashed(self) -> List[str]:
        """Return the nodes that exited by themselves."""
        return [n for n, p in self.procs.items() if p.poll() is not None]

    def close(self) -> None:
        for name in list(self.procs):
            self.stop(name)


class SessionProbe:
    """A test-side node: the latest status per node, answers sent, candidates sent."""

    def __init__(self, name: str = 'probe', namespace: str = '/'):
        from pf_ros.runtime.dds import DdsRuntime
        self.rt = DdsRuntime(name, namespace)
        self.status: Dict[str, Status] = {}
        self.prefs: List[Tuple[float, Preference]] = []
        self.candidates: Dict[int, Set[int]] = {}  # policy id -> hashes of the actions sent
        self.candidate_times: Dict[int, float] = {}
        self._pubs: Dict[str, Any] = {}
        self._sub('status', Status, self._on_status)
        self._sub('preference', Preference, lambda m: self.prefs.append((time.monotonic(), m)))
        self._sub('candidate', Candidate, self._on_candidate)

    def _sub(self, key: str, cls: Any, handler: Callable[[Any], None]) -> None:
        def callback(data: str) -> None:
            try:
                handler(decode(data, cls))
            except MessageError:
                pass  # the tests' own malformed samples
        # KEEP_LAST, deep: a probe busy elsewhere must never hold up the nodes' writers
        qos = reader_qos(key)
        self.rt.create_subscription(TOPICS[key][0], callback, QosProfile(
            reliable=True, transient_local=qos.transient_local, depth=1000))

    def _on_status(self, st: Status) -> None:
        self.status[st.node] = st

    def _on_candidate(self, c: Candidate) -> None:
        self.candidates.setdefault(c.policy_id, set()).add(hash(tuple(c.actions)))
        self.candidate_times.setdefault(c.policy_id, time.monotonic())

    def publisher(self, key: str) -> Any:
        """Return a publisher on a topic of the graph, matched with every reader."""
        if key not in self._pubs:  # KEEP_ALL: a burst (a corpus, a flood) arrives whole
            qos = reader_qos(key)
            self._pubs[key] = self.rt.create_publisher(TOPICS[key][0], QosProfile(
                reliable=True, transient_local=qos.transient_local, depth=qos.depth,
                keep_all=True))
            self.rt.wait_for_subscribers(self._pubs[key], 1, timeout_s=10)
            self.rt.spin(timeout_s=0.3)  # all the readers of the topic, not just the first
        return self._pubs[key]

    def answers(self) -> int:
        """Return how many answers the learner has stored; 0 before its first status."""
        st = self.status.get('learner')
        return st.n_answers if st is not None else 0

    def wait(self, cond: Callable[[], bool], timeout: float = 30.0) -> bool:
        return self.rt.spin(until=cond, timeout_s=timeout)

    def close(self) -> None:
        self.rt.shutdown()


def kill_round(procs: NodeProcs, probe: SessionProbe, subset: Sequence[str], rng: Any,
               more: int = 2, timeout: float = 40.0) -> Optional[float]:
    """
    SIGKILL ``subset`` at once, restart it in a random order; return the seconds to recover.

    Recovered means ``more`` answers stored beyond what was stored at the kill; None if not
    within ``timeout``.
    """
    base = probe.answers()
    for name in subset:
        procs.kill(name)
        probe.status.pop(name, None)
    t0 = time.monotonic()
    for i in rng.permutation(len(subset)):
        probe.rt.spin(timeout_s=float(rng.uniform(0.0, 0.3)))
        procs.start(subset[int(i)])
    if probe.wait(lambda: probe.answers() >= base + more, timeout):
        return time.monotonic() - t0
    return None


def audit(store_path: str, prefs: Sequence[Tuple[float, Preference]]) -> Dict[str, Any]:
    """
    Compare a session store's answers with the answers the feedback side sent.

    ``lost``: queries answered (sent) but not stored; ``doubled``: queries stored twice, or
    stored with an answer that was never sent; ``reasked``: queries sent with two different
    answers (an answer lost with the nodes that held it, asked again: only one is stored);
    ``unsent_stored``: stored answers the probe did not see sent (the probe's blind spot: a
    feedback node SIGKILLed while sending reaches the learner and not the probe).
    """
    db = sqlite3.connect(store_path)
    try:
        rows = db.execute('SELECT query_id, answer FROM answers').fetchall()
        undone = {q for (q,) in db.execute('SELECT query_id FROM retracted')}
    finally:
        db.close()
    stored: Dict[int, List[str]] = {}
    for q, a in rows:
        stored.setdefault(int(q), []).append(str(a))
    sent: Dict[int, Set[str]] = {}
    for _, p in prefs:
        if p.winner != 'undo':
            sent.setdefault(p.query_id, set()).add(p.winner)
    lost = sorted(q for q in sent if q not in stored and q not in undone)
    doubled = sorted(q for q, a in stored.items()
                     if len(a) > 1 or (q in sent and a[0] not in sent[q]))
    return {'stored': len(stored), 'sent': len(sent), 'lost': lost, 'doubled': doubled,
            'reasked': sorted(q for q, w in sent.items() if len(w) > 1),
            'unsent_stored': sorted(q for q in stored if q not in sent)}


def uninterrupted(params: Dict[str, Dict[str, Any]], answers: int,
                  timeout_s: float = 300.0) -> Tuple[Dict[int, int], List[str]]:
    """
    Run the same session in one process (local backend), never interrupted.

    ``params[name]``: each node's parameters. Returns the candidates sent (policy id ->
    hash of its actions) and the first ``answers`` answers, the reference a killed and
    resumed session is compared with.
    """
    from pf_ros.feedback_node import FeedbackNode
    from pf_ros.learner_node import LearnerNode
    from pf_ros.runtime.local import LocalBus, LocalRuntime, spin_all
    from pf_sim_bridge.executor_node import ExecutorNode
    bus = LocalBus()
    rts = {n: LocalRuntime(n, bus, parameters=dict(params.get(n, {})))
           for n in ('executor', 'learner', 'feedback', 'probe')}
    sent: Dict[int, int] = {}

    def on_candidate(data: str) -> None:
        c = decode(data, Candidate)
        sent.setdefault(c.policy_id, hash(tuple(c.actions)))

    rts['probe'].create_subscription(TOPICS['candidate'][0], on_candidate,
                                     reader_qos('candidate'))
    ExecutorNode(rts['executor'])
    learner = LearnerNode(rts['learner']).core
    FeedbackNode(rts['feedback'])
    spin_all(list(rts.values()), lambda: learner.loop is not None
             and learner.loop.n_answers >= answers and learner.loop.pending is None
             and learner.loop.open_query is not None, timeout_s=timeout_s)
    return sent, [a.answer for a in learner.loop.archive.answers][:answers]


def stored_answers(store_path: str) -> List[str]:
    """Return a session store's answers in query order."""
    db = sqlite3.connect(store_path)
    try:
        return [a for (a,) in db.execute('SELECT answer FROM answers ORDER BY query_id')]
    finally:
        db.close()
