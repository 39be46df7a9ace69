"""Self-healing over the dds backend: every set of nodes SIGKILLed mid-session and restarted.

One scripted gridworld session (real processes); each of the 7 non-empty subsets of
{learner, executor, feedback} is killed at once and restarted in a random order, and the
session must go on by itself (two more answers stored within seconds). At the end the store
holds exactly the answers the feedback side sent: none lost, none doubled.
"""
import itertools
import os

import numpy as np
import pytest

pytest.importorskip('cyclonedds')

from pf_sim_bridge.chaos import audit, kill_round, NodeProcs, SessionProbe  # noqa: E402

FAST = ['-p', 'n_samples:=200', '-p', 'restarts:=2', '-p', 'max_steps:=3']
NODES = ('learner', 'executor', 'feedback')


def node_args(session):
    return {'learner': FAST + ['-p', f'session_dir:={session}',
                               '-p', 'demonstration_timeout_s:=3.0'],
            'executor': ['-p', 'n_triplets:=300'],
            'feedback': ['-p', 'mode:=scripted']}


def test_every_subset_of_nodes_killed_and_restarted_the_session_goes_on(dds_domain, tmp_path):
    env = dict(os.environ)
    session = str(tmp_path / 'session')
    procs = NodeProcs(env, tmp_path, node_args(session))
    probe = SessionProbe()
    rng = np.random.default_rng(10)
    subsets = [list(s) for k in (1, 2, 3) for s in itertools.combinations(NODES, k)]
    try:
        for name in NODES:
            procs.start(name)
        assert probe.wait(lambda: probe.answers() >= 2, 60), probe.status
        took = {}
        for subset in subsets:
            probe.rt.spin(timeout_s=float(rng.uniform(0.0, 0.5)))  # mid-session, anywhere
            took[tuple(subset)] = kill_round(procs, probe, subset, rng)
            assert took[tuple(subset)] is not None, (subset, probe.status, procs.crashed())
            assert not procs.crashed(), procs.crashed()
        assert max(took.values()) < 20.0, took
        n = probe.answers()
        procs.stop('feedback')            # no answer in flight while the store is read
        probe.rt.spin(timeout_s=1.0)
    finally:
        procs.close()
        probe.close()
    report = audit(os.path.join(session, 'session.sqlite'), probe.prefs)
    assert report['lost'] == [] and report['doubled'] == [], report
    # (an answer the probe missed, sent by a feedback node SIGKILLed as it sent it, may be
    # stored: 'unsent_stored' is the probe's blind spot, not a doubled answer)
    assert report['stored'] >= n, report
    # every policy id went out as one candidate, however often it was re-sent
    assert all(len(v) == 1 for v in probe.candidates.values()), probe.candidates
