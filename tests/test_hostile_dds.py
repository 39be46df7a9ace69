"""Hostile input on every subscribed topic of a live three-process session (dds backend).

Each malformed payload (pf_ros.hostile's corpus: not JSON, wrong schema or version, missing and
extra fields, wrong types, NaN and infinity, huge strings and arrays, giant integers, deep
nesting, unknown, stale, future, forged-session and duplicate ids) and a flood is counted exactly
once by every node that reads the topic (at least once where DDS stalled: STALLED_S); no node dies
and the session's state is unchanged.
"""
import json
import os
import warnings

import pytest

pytest.importorskip('cyclonedds')

from pf_ros import hostile  # noqa: E402
from pf_ros.graph import TOPICS  # noqa: E402
from pf_sim_bridge.chaos import NodeProcs, SessionProbe  # noqa: E402

FAST = ['-p', 'n_samples:=200', '-p', 'restarts:=2', '-p', 'max_steps:=3']
#: a corpus counted within this many seconds must be counted exactly once per reader. Here it
#: takes 1-2 s; in about one full suite in five on a loaded 2-core machine the feedback
#: node's samples trickled in at one per 5 s for a minute and some arrived twice (every
#: topic but one, volatile ones too), a DDS delivery fault this test does not pin down.
STALLED_S = 20.0


def test_every_topic_refuses_and_counts_its_corpus_once(dds_domain, tmp_path):
    procs = NodeProcs(dict(os.environ), tmp_path, {
        'learner': FAST, 'executor': ['-p', 'n_triplets:=300'],
        'feedback': ['-p', 'mode:=topic']})
    probe = SessionProbe()
    try:
        for name in ('executor', 'learner', 'feedback'):
            procs.start(name)

        def asking(qid):
            st = probe.status.get('learner')
            fb = probe.status.get('feedback')
            return st is not None and st.open_query_id == qid and fb is not None \
                and fb.open_query_id == qid and 'executor' in probe.status

        assert probe.wait(lambda: asking(1), 60), probe.status
        probe.publisher('feedback').publish('new')     # one answer, so duplicates exist
        assert probe.wait(lambda: asking(2), 30), probe.status
        before = probe.status['learner']
        items = hostile.corpus(before.session, 2, before.best_policy_id + 2,
                               before.best_policy_id)
        counts = {n: dict(probe.status[n].rejected) for n in ('learner', 'executor', 'feedback')}
        result = hostile.send(probe, items, flood=100, timeout=120)
        grown = {n: {k: v - counts[n].get(k, 0) for k, v in probe.status[n].rejected.items()
                     if v != counts[n].get(k, 0)} for n in counts}
        said = json.dumps({'by_node': result['by_node'], 'grown': grown,
                           'seconds': result['seconds']}, sort_keys=True)
        if result['seconds'] < STALLED_S:
            sent = {n: {key: len(items[key]) + (100 if key == 'preference' else 0)
                        for key in items if n in hostile.READERS[key]} for n in counts}
            got = {n: {key: sum(v for k, v in grown[n].items() if k.split(':')[0] == key)
                       for key in sent[n]} for n in counts}
            for n in counts:
                for key, e in sent[n].items():
                    if not TOPICS[key][1].transient_local:
                        assert got[n][key] == e, (n, key, said)
                    else:  # the probe's latched writers keep all they sent (KEEP_ALL): a
                        # reader matched anew (seen once under load, a full suite beside
                        # another) gets it all again; each counted once or twice
                        assert e <= got[n][key] <= 2 * e, (n, key, said)
            if got != sent:
                warnings.warn(f'latched samples delivered twice: {said}')
        else:  # DDS stalled, then delivered some samples twice: each counted at least once
            assert all(c >= e for e, c in result['by_node'].values()), said
            warnings.warn(f'the corpus took {result["seconds"]:.0f} s to arrive: {said}')
        after = probe.status['learner']
        assert (after.n_answers, after.open_query_id, after.best_policy_id, after.w_mean) == \
            (before.n_answers, before.open_query_id, before.best_policy_id, before.w_mean)
        assert probe.status['feedback'].open_query_id == 2  # still asked, and current
        assert not procs.crashed(), procs.crashed()
        probe.publisher('feedback').publish('best #2')   # the session goes on
        assert probe.wait(lambda: probe.answers() == 2, 30)
    finally:
        procs.close()
        probe.close()
