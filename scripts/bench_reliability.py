"""Reliability benchmark: kills, restarts, failover, hostile input, resume time and a soak.

Every section runs the real node processes over the dds backend (loopback, a domain of its
own) on the gridworld with its shipped parameters (config/gridworld.yaml):

- kills: the learner SIGKILLed at --kills random points; each must resume (state back, no
  answer lost), and the store must hold exactly the answers the feedback side sent, equal to
  those of the same session run uninterrupted in one process (``resume_exact``);
- restart subsets: each of the 7 non-empty sets of {learner, executor, feedback} SIGKILLed at
  once mid-session and restarted in a random order; recovered = 2 more answers stored;
- executor failovers: two executors, the one that ran the last demonstration SIGKILLed
  (--failovers times); a failover = the session goes on with the other one's demonstrations;
- malformed: pf_ros.hostile's corpus on every subscribed topic plus a flood, each payload
  to be counted once by every node reading it;
- soak: --soak-answers scripted answers; latency = an answer (as the probe sees it) to the
  learner's next candidate; learner RSS at answer 100 and at the last; the store copied at
  --resume-at answers, then a learner process restarted on the copy and timed to its first
  action (its status with the session loaded), and the same restore timed in one process.
Prints a table and writes JSON (--json).
"""
import argparse
import bisect
import itertools
import json
import os
import sqlite3
import statistics
import sys
import tempfile
import time
from typing import Any, Dict, List

import numpy as np

from pf_ros import hostile
from pf_ros.domain import free_domain
from pf_sim_bridge.benchmark import print_figures
from pf_sim_bridge.chaos import (
    audit, kill_round, NodeProcs, SessionProbe, stored_answers, uninterrupted,
)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CONFIG = os.path.join(ROOT, 'config', 'gridworld.yaml')
NODES = ('learner', 'executor', 'feedback')


def fresh_domain() -> None:
    """Use a domain of our own in the safe range (the nodes inherit the environment)."""
    os.environ['ROS_DOMAIN_ID'] = str(free_domain(os.getpid()))  # claimed while we live
    os.environ.setdefault('CYCLONEDDS_URI', 'file://' + os.path.join(
        ROOT, 'config', 'cyclonedds_loopback.xml'))


def node_args(session: str, extra: Dict[str, List[str]] = None) -> Dict[str, List[str]]:
    base = ['--params-file', CONFIG]
    args = {'learner': base + ['-p', f'session_dir:={session}'], 'executor': list(base),
            'feedback': base + ['-p', 'mode:=scripted']}
    for name, more in (extra or {}).items():
        args[name] = args.get(name, list(base)) + more
    return args


def rss_mb(pid: int) -> float:
    with open(f'/proc/{pid}/status', encoding='ascii') as fh:
        for line in fh:
            if line.startswith('VmRSS:'):
                return int(line.split()[1]) / 1024.0
    return float('nan')


def kills(workdir: str, n: int, rng: Any) -> Dict[str, Any]:
    fresh_domain()
    answers = n + 6
    session = os.path.join(workdir, 'kills')
    procs = NodeProcs(dict(os.environ), workdir, node_args(session))
    probe = SessionProbe()
    resumed, crashes = 0, []
    try:
        for name in ('executor', 'learner', 'feedback'):
            procs.start(name)
        for point in sorted(rng.integers(0, answers - 2, size=n)):
            probe.wait(lambda: probe.answers() >= point, 120)
            probe.rt.spin(timeout_s=float(rng.uniform(0.0, 0.5)))
            at = probe.answers()
            procs.kill('learner')
            probe.status.pop('learner', None)
            procs.start('learner')
            if probe.wait(lambda: probe.status.get('learner') is not None
                          and probe.status['learner'].state != 'waiting_world'
                          and probe.answers() >= at, 60):
                resumed += 1
        probe.wait(lambda: probe.answers() >= answers, 300)
        crashes = procs.crashed()
        procs.stop('feedback')
        probe.rt.spin(timeout_s=1.0)
    finally:
        procs.close()
        probe.close()
    store = os.path.join(session, 'session.sqlite')
    report = audit(store, probe.prefs)
    _, ref = uninterrupted({'learner': {}, 'executor': {}, 'feedback': {}}, answers)
    return {'kills_tried': n, 'kills_resumed': resumed, 'lost': len(report['lost']),
            'doubled': len(report['doubled']),
            'resume_exact': stored_answers(store)[:answers] == ref, 'crashes': len(crashes)}


def subsets(workdir: str, rng: Any) -> Dict[str, Any]:
    fresh_domain()
    session = os.path.join(workdir, 'subsets')
    procs = NodeProcs(dict(os.environ), workdir, node_args(
        session, {'learner': ['-p', 'demonstration_timeout_s:=3.0']}))
    probe = SessionProbe()
    took: Dict[str, Any] = {}
    crashes: List[str] = []
    try:
        for name in NODES:
            procs.start(name)
        probe.wait(lambda: probe.answers() >= 2, 120)
        for k in (1, 2, 3):
            for subset in itertools.combinations(NODES, k):
                probe.rt.spin(timeout_s=float(rng.uniform(0.0, 0.5)))
                took['+'.join(subset)] = kill_round(procs, probe, list(subset), rng)
                crashes += procs.crashed()
        procs.stop('feedback')
        probe.rt.spin(timeout_s=1.0)
    finally:
        procs.close()
        probe.close()
    report = audit(os.path.join(session, 'session.sqlite'), probe.prefs)
    ok = [v for v in took.values() if v is not None]
    return {'restart_subsets_tried': len(took), 'restart_subsets_recovered': len(ok),
            'recover_s_max': round(max(ok), 2) if ok else None,
            'recover_s': {k: (round(v, 2) if v is not None else None) for k, v in took.items()},
            'lost': len(report['lost']), 'doubled': len(report['doubled']),
            'crashes': len(crashes)}


def failovers(workdir: str, n: int) -> Dict[str, Any]:
    fresh_domain()
    session = os.path.join(workdir, 'failover')
    store = os.path.join(session, 'session.sqlite')
    args = node_args(session, {'learner': ['-p', 'demonstration_timeout_s:=2.0']})
    for name in ('executor_a', 'executor_b'):
        args[name] = args['executor'] + ['-r', f'__node:={name}']
    procs = NodeProcs(dict(os.environ), workdir, args)
    probe = SessionProbe()
    done, crashes = 0, []

    def ran() -> List[str]:
        db = sqlite3.connect(store)
        try:
            return [json.loads(i).get('executor') for (i,) in
                    db.execute('SELECT info FROM demonstrations ORDER BY policy_id')]
        finally:
            db.close()

    try:
        for name in ('executor_a', 'executor_b', 'learner', 'feedback'):
            procs.start(name)
        probe.wait(lambda: probe.answers() >= 3, 120)
        for _ in range(n):
            victim = ran()[-1]
            other = 'executor_b' if victim == 'executor_a' else 'executor_a'
            procs.kill(victim)
            probe.rt.spin(timeout_s=0.5)  # a demonstration the victim sent as it died is stored
            before = len(ran())
            reached = probe.answers()
            if probe.wait(lambda: probe.answers() >= reached + 3, 60) and \
                    set(ran()[before:]) == {other}:
                done += 1
            procs.start(victim)
            probe.rt.spin(timeout_s=2.0)
        crashes = procs.crashed()
    finally:
        procs.close()
        probe.close()
    return {'executor_failovers_tried': n, 'executor_failovers': done, 'crashes': len(crashes)}


def malformed(workdir: str, flood: int) -> Dict[str, Any]:
    fresh_domain()
    args = node_args(os.path.join(workdir, 'malformed'))
    args['feedback'] = ['--params-file', CONFIG, '-p', 'mode:=topic']
    procs = NodeProcs(dict(os.environ), workdir, args)
    probe = SessionProbe()
    try:
        for name in NODES:
            procs.start(name)

        def asking(qid: int) -> bool:
            st, fb = probe.status.get('learner'), probe.status.get('feedback')
            return st is not None and st.open_query_id == qid and fb is not None \
                and fb.open_query_id == qid and 'executor' in probe.status

        probe.wait(lambda: asking(1), 120)
        probe.publisher('feedback').publish('new')
        probe.wait(lambda: asking(2), 60)
        st = probe.status['learner']
        items = hostile.corpus(st.session, 2, st.best_policy_id + 2, st.best_policy_id)
        result = hostile.send(probe, items, flood=flood, timeout=120)
        crashes = procs.crashed()
    finally:
        procs.close()
        probe.close()
    return {'malformed_tried': result['tried'], 'malformed_counted': result['counted'],
            'malformed_by_node': result['by_node'], 'crashes': len(crashes)}


def soak(workdir: str, answers: int, resume_at: int) -> Dict[str, Any]:
    fresh_domain()
    session = os.path.join(workdir, 'soak')
    snap = os.path.join(workdir, 'snapshot')
    procs = NodeProcs(dict(os.environ), workdir, node_args(session))
    probe = SessionProbe()
    rss: Dict[int, float] = {}
    t0 = time.monotonic()
    try:
        for name in ('executor', 'learner', 'feedback'):
            procs.start(name)
        for mark in sorted({100, resume_at, answers}):
            if not probe.wait(lambda: probe.answers() >= mark, 3 * 3600):
                break
            rss[mark] = rss_mb(procs.procs['learner'].pid)
            if mark == resume_at:
                os.makedirs(snap, exist_ok=True)
                src = sqlite3.connect(os.path.join(session, 'session.sqlite'))
                dst = sqlite3.connect(os.path.join(snap, 'session.sqlite'))
                src.backup(dst)
                src.close()
                dst.close()
        crashes = procs.crashed()
    finally:
        procs.close()
        probe.close()
    wall = time.monotonic() - t0
    firsts: Dict[int, float] = {}
    for t, p in probe.prefs:
        firsts.setdefault(p.query_id, t)
    cand = sorted(probe.candidate_times.values())
    lat = []
    for qid, t in sorted(firsts.items()):
        i = bisect.bisect_left(cand, t)
        if i < len(cand):
            lat.append(cand[i] - t)
    n = probe.answers()
    q = statistics.quantiles(lat, n=100) if len(lat) >= 2 else [float('nan')] * 99
    out = {'soak_answers': n, 'soak_wall_s': round(wall, 1),
           'soak_p50_latency_s': round(statistics.median(lat), 4) if lat else None,
           'soak_p99_latency_s': round(q[98], 4), 'soak_max_latency_s': round(max(lat), 4)
           if lat else None, 'learner_rss_mb': {k: round(v, 1) for k, v in rss.items()},
           'rss_growth_ratio': round(rss[answers] / rss[100], 4)
           if answers in rss and 100 in rss else None, 'crashes': len(crashes)}
    if os.path.exists(os.path.join(snap, 'session.sqlite')):
        out.update(resume(workdir, snap, resume_at))
    return out


def resume(workdir: str, snap: str, at: int) -> Dict[str, Any]:
    """Time a learner restart on a stored session of ``at`` answers to its first action."""
    import dataclasses
    import shutil
    from pf_ros.learner_core import LearnerConfig, LearnerCore
    from pf_ros.runtime.params import load_params_file
    from pf_ros.session_store import SessionStore
    from pf_sim_bridge.executor_core import ExecutorConfig, ExecutorCore
    copy = snap + '_inprocess'
    shutil.copytree(snap, copy)
    given = load_params_file(CONFIG, 'executor')
    fields = {f.name for f in dataclasses.fields(ExecutorConfig)}
    world = ExecutorCore(ExecutorConfig(**{k: v for k, v in given.items()
                                           if k in fields})).describe()
    config = dataclasses.replace(LearnerConfig.from_params_file(CONFIG), session_dir=copy)
    t0 = time.perf_counter()
    core = LearnerCore(config, SessionStore(copy))
    first = core.on_transitions(world)
    inproc = time.perf_counter() - t0
    assert core.loop.n_answers == at and any(k in ('query', 'candidate') for k, _ in first)
    fresh_domain()
    procs = NodeProcs(dict(os.environ), workdir, node_args(snap))
    probe = SessionProbe()
    try:
        procs.start('executor')
        probe.wait(lambda: 'executor' in probe.status
                   and probe.status['executor'].state == 'ready', 120)
        probe.rt.spin(timeout_s=1.0)
        t0 = time.monotonic()
        procs.start('learner')
        probe.wait(lambda: probe.status.get('learner') is not None
                   and probe.status['learner'].state != 'waiting_world'
                   and probe.answers() >= at, 120)
        took = time.monotonic() - t0
    finally:
        procs.close()
        probe.close()
    return {'resume_s_at_1000' if at == 1000 else f'resume_s_at_{at}': round(took, 3),
            'resume_inprocess_s': round(inproc, 3), 'resume_answers': at}


def main(argv: List[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--kills', type=int, default=10,
                        help='sessions whose nodes are killed at random moments (default 10)')
    parser.add_argument('--failovers', type=int, default=3,
                        help='executor failovers with two executors (default 3)')
    parser.add_argument('--flood', type=int, default=200,
                        help='malformed messages sent on each topic (default 200)')
    parser.add_argument('--soak-answers', type=int, default=2000,
                        help='answers of the long session (default 2000)')
    parser.add_argument('--resume-at', type=int, default=None,
                        help='answers at which the soak restarts the learner (default 1000, '
                             'or --soak-answers if fewer)')
    parser.add_argument('--first-seed', '--seed', dest='seed', type=int, default=0,
                        help='seed of the kill moments and the sessions (default 0)')
    parser.add_argument('--only', default='', help='comma-separated sections: kills, '
                        'subsets, failovers, malformed, soak')
    parser.add_argument('--keep', default='', metavar='DIR',
                        help='work (session folders, node logs) in DIR and keep it')
    parser.add_argument('--json', default='', help='write the figures as JSON here')
    opts = parser.parse_args(argv)
    everything = {'kills', 'subsets', 'failovers', 'malformed', 'soak'}
    only = set(filter(None, opts.only.split(','))) or everything
    if only - everything:
        parser.error(f'--only: unknown section {sorted(only - everything)[0]!r}; known: '
                     f'{", ".join(sorted(everything))}')
    if opts.resume_at is None:
        opts.resume_at = min(1000, opts.soak_answers)
    if min(opts.kills, opts.failovers, opts.flood, opts.resume_at) < 1 or opts.seed < 0 \
            or opts.soak_answers < 100 or opts.resume_at > opts.soak_answers:
        parser.error('--kills, --failovers, --flood and --resume-at must be positive, '
                     '--soak-answers at least 100 (memory growth counts from answer 100) and '
                     'at least --resume-at, --first-seed non-negative')
    rng = np.random.default_rng(opts.seed)
    result: Dict[str, Any] = {}
    t0 = time.monotonic()
    crashes = lost = doubled = 0
    with tempfile.TemporaryDirectory(prefix='pf_bench_reliability_') as tmp:
        workdir = opts.keep or tmp
        os.makedirs(workdir, exist_ok=True)
        sections = [('kills', lambda: kills(workdir, opts.kills, rng)),
                    ('subsets', lambda: subsets(workdir, rng)),
                    ('failovers', lambda: failovers(workdir, opts.failovers)),
                    ('malformed', lambda: malformed(workdir, opts.flood)),
                    ('soak', lambda: soak(workdir, opts.soak_answers, opts.resume_at))]
        done: List[str] = []
        for name, run in sections:
            if name not in only:
                continue
            t = time.monotonic()
            try:
                part = run()
            except KeyboardInterrupt:  # the finished sections' figures are kept
                print(f'\ninterrupted during {name}: the figures of {", ".join(done) or "none"}'
                      ' follow', file=sys.stderr)
                break
            print(f'[{name}: {time.monotonic() - t:.0f} s]', file=sys.stderr, flush=True)
            crashes += part.pop('crashes', 0)
            lost += part.pop('lost', 0)
            doubled += part.pop('doubled', 0)
            result.update(part)
            done.append(name)
    complete = set(done) == only
    result = {'answers_lost': lost, 'answers_doubled': doubled, 'node_crashes': crashes,
              **result, 'sections': done, 'complete': complete,
              'wall_s': round(time.monotonic() - t0, 1),
              'config': os.path.relpath(CONFIG, ROOT), 'backend': 'dds (loopback)'}
    print_figures(result, opts.json)
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
