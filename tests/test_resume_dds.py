"""The learner SIGKILLed at 10 random points of a three-process session (dds backend).

After every restart the session resumes from its store: the archive holds exactly the answers
the feedback side sent (none lost, none doubled) and, the random state being stored with the
belief, every candidate (the next one after each resume included) and every answer equal
those of the same session run uninterrupted in one process.
"""
import os
import random

import numpy as np
import pytest

pytest.importorskip('cyclonedds')

from pf_sim_bridge.chaos import (  # noqa: E402
    audit, NodeProcs, SessionProbe, stored_answers, uninterrupted,
)

FAST = {'n_samples': 200, 'restarts': 2, 'max_steps': 3}
ANSWERS = 16


def ros_args(params):
    out = []
    for k, v in params.items():
        out += ['-p', f'{k}:={v}']
    return out


def test_learner_killed_at_10_random_points_resumes_exactly(dds_domain, tmp_path):
    params = {'learner': dict(FAST), 'executor': {'n_triplets': 300},
              'feedback': {'mode': 'scripted'}}
    ref_candidates, ref_answers = uninterrupted(params, ANSWERS)
    session = str(tmp_path / 'session')
    args = {n: ros_args(p) for n, p in params.items()}
    args['learner'] += ['-p', f'session_dir:={session}']
    procs = NodeProcs(dict(os.environ), tmp_path, args)
    probe = SessionProbe()
    rng = np.random.default_rng(int(random.SystemRandom().randint(0, 2 ** 31)))
    points = sorted(rng.integers(0, ANSWERS - 2, size=10))
    try:
        for name in ('executor', 'learner', 'feedback'):
            procs.start(name)
        for point in points:
            assert probe.wait(lambda: probe.status.get('learner') is not None
                              and probe.status['learner'].state != 'waiting_world'
                              and probe.answers() >= point, 60), (point, probe.status)
            probe.rt.spin(timeout_s=float(rng.uniform(0.0, 0.4)))  # anywhere between events
            procs.kill('learner')
            probe.status.pop('learner', None)
            procs.start('learner')
        assert probe.wait(lambda: probe.answers() >= ANSWERS, 90), probe.status
        assert not procs.crashed(), procs.crashed()
        procs.stop('feedback')
        probe.rt.spin(timeout_s=1.0)
    finally:
        procs.close()
        probe.close()
    assert procs.starts['learner'] == 11
    store = os.path.join(session, 'session.sqlite')
    report = audit(store, probe.prefs)
    assert report['lost'] == [] and report['doubled'] == [] and report['reasked'] == [], report
    assert stored_answers(store)[:ANSWERS] == ref_answers, (points, report)
    for pid, actions in probe.candidates.items():
        if pid in ref_candidates:
            assert actions == {ref_candidates[pid]}, (pid, points)
    assert set(ref_candidates) <= set(probe.candidates)
