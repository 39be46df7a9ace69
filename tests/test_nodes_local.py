"""Node cores and shells wired over the local backend.

A whole scripted session, and every kind of malformed input refused with a reason, counted,
changing nothing.
"""
import json
import pathlib
import subprocess
import sys

import numpy as np
import pytest

from pf_msgs_py import (
    BestPolicy, Candidate, Command, decode, Demonstration, encode, Preference, Query, Score,
    Status,
)
from pf_ros.feedback_core import FeedbackConfig, FeedbackCore
from pf_ros.feedback_node import FeedbackNode
from pf_ros.learner_core import LearnerConfig, LearnerCore
from pf_ros.learner_node import LearnerNode
from pf_ros.mdp import policy_iteration
from pf_ros.runtime.local import LocalBus, LocalRuntime, spin_all
from pf_sim_bridge.executor_core import ExecutorConfig, ExecutorCore, make_world, TASKS
from pf_sim_bridge.executor_node import ExecutorNode

FAST = {'n_samples': 200, 'restarts': 2, 'max_steps': 3}


def graph(learner_params=None, feedback_params=None):
    bus = LocalBus()
    rts = {name: LocalRuntime(name, bus, parameters=params) for name, params in (
        ('executor', {}), ('learner', dict(FAST, **(learner_params or {}))),
        ('feedback', feedback_params or {}), ('probe', {}))}
    nodes = {'executor': ExecutorNode(rts['executor']), 'learner': LearnerNode(rts['learner']),
             'feedback': FeedbackNode(rts['feedback'])}
    return bus, rts, nodes


def collect(rt, topic, cls, depth=50):
    from pf_ros.runtime import latched
    out = []
    rt.create_subscription(topic, lambda d: out.append(decode(d, cls)), latched(depth))
    return out


def test_scripted_session_over_local_backend():
    bus, rts, nodes = graph()
    scores = collect(rts['probe'], '/pf/score', Score, 500)
    learner = nodes['learner'].core
    assert spin_all(list(rts.values()), lambda: len(
        [s for s in scores if s.subject == 'recommendation']) >= 5, timeout_s=60)
    recs = [s for s in scores if s.subject == 'recommendation'][:5]
    assert [s.iteration for s in recs] == [1, 2, 3, 4, 5]
    assert all(-1.5 <= s.normalised <= 1.0 + 1e-9 for s in recs)
    st = learner.status()
    assert st.state in ('waiting_demonstration', 'waiting_answer') and st.rejected_total == 0
    assert len(st.w_mean) == 25 and st.noise_estimate == pytest.approx(0.25)


def test_malformed_inputs_refused_and_counted():
    bus, rts, nodes = graph(feedback_params={'mode': 'topic'})
    learner = nodes['learner'].core
    everyone = list(rts.values())
    assert spin_all(everyone, lambda: learner.state == 'waiting_answer', timeout_s=30)
    archive = (dict(learner.loop.archive.demos), list(learner.loop.archive.answers))
    open_q = learner.loop.open_query
    probe = rts['probe']
    pubs = {t: probe.create_publisher('/pf/' + t) for t in
            ('demonstration', 'preference', 'feedback', 'candidate')}
    bad = [
        ('demonstration', 'not json at all', 'demonstration:not_json'),
        ('demonstration', json.dumps({'schema': 'pf_msgs/Demonstration', 'version': 9}),
         'demonstration:wrong_version'),
        ('demonstration', json.dumps({'schema': 'pf_msgs/Query', 'version': 1}),
         'demonstration:wrong_schema'),
        ('demonstration', json.dumps({'schema': 'pf_msgs/Demonstration', 'version': 1,
                                      'task': 'gridworld', 'features': [0.1]}),
         'demonstration:missing_field'),
        ('demonstration', '{"schema": "pf_msgs/Demonstration", "version": 1, "policy_id": 0,'
         ' "task": "gridworld", "features": [NaN]}', 'demonstration:not_finite'),
        ('demonstration', encode(Demonstration(policy_id=0, task='gridworld',
                                               features=[0.5, 0.5])),
         'demonstration:stale_policy'),
        ('demonstration', encode(Demonstration(policy_id=99, task='gridworld',
                                               features=[0.04] * 25)),
         'demonstration:unknown_policy'),
        ('preference', encode(Preference(query_id=999, winner='new')),
         'preference:unknown_query'),
        ('preference', '{"schema": "pf_msgs/Preference", "version": 1, "query_id": 1, '
         '"winner": "perhaps"}', 'preference:bad_value'),
    ]
    for topic, payload, _ in bad:
        pubs[topic].publish(payload)
    spin_all(everyone, lambda: all(r.pending() == 0 for r in everyone), timeout_s=10)
    st = learner.status()
    for _, _, key in bad:
        assert st.rejected.get(key, 0) >= 1, (key, st.rejected)
    assert st.rejected_total == len(bad)
    assert learner.loop.open_query == open_q  # nothing changed
    assert (dict(learner.loop.archive.demos).keys() == archive[0].keys()
            and learner.loop.archive.answers == archive[1])

    # a person's text through the topic-mode feedback node
    fb = nodes['feedback'].core
    for text in ('perhaps', f'new #{open_q.query_id + 5}', f'new #{open_q.query_id - 1}'):
        pubs['feedback'].publish(text)
    spin_all(everyone, lambda: all(r.pending() == 0 for r in everyone), timeout_s=10)
    assert set(fb.rejected) == {'feedback:bad_feedback', 'feedback:unknown_query',
                                'feedback:stale_query'}
    assert learner.loop.n_answers == 0
    pubs['feedback'].publish(f'best #{open_q.query_id}')
    assert spin_all(everyone, lambda: learner.loop.n_answers == 1, timeout_s=30)
    pubs['feedback'].publish(f'new #{open_q.query_id}')  # the same query again
    spin_all(everyone, lambda: all(r.pending() == 0 for r in everyone), timeout_s=10)
    assert fb.rejected.get('feedback:duplicate_answer') == 1
    # and a duplicate strict preference straight to the learner
    pubs['preference'].publish(encode(Preference(query_id=open_q.query_id, winner='new')))
    spin_all(everyone, lambda: all(r.pending() == 0 for r in everyone), timeout_s=10)
    assert learner.status().rejected.get('preference:duplicate_answer') == 1
    assert learner.loop.n_answers == 1
    # the executor refuses a candidate it cannot run
    pubs['candidate'].publish(encode(Candidate(policy_id=50, task='gridworld',
                                               actions=[0, 1])))
    pubs['candidate'].publish(encode(Candidate(policy_id=51, task='cartpole', actions=[0])))
    spin_all(everyone, lambda: all(r.pending() == 0 for r in everyone), timeout_s=10)
    assert set(nodes['executor'].core.rejected) == {'candidate:wrong_dimension',
                                                    'candidate:wrong_task'}


def test_learner_core_wrong_dimension_and_before_world():
    core = LearnerCore(LearnerConfig(**FAST))
    # before the world: held (a restarted learner gets latched samples first), then handled
    assert core.on_demonstration(Demonstration(policy_id=0, task='gridworld',
                                               features=[1.0])) == []
    assert core.status().rejected == {}
    ex = ExecutorCore(ExecutorConfig())
    out = core.on_transitions(ex.describe())
    cand = [m for k, m in out if k == 'candidate'][0]
    assert out[-1][1].rejected == {'demonstration:wrong_dimension': 1}  # the held one
    out = core.on_demonstration(Demonstration(policy_id=cand.policy_id, task='gridworld',
                                              features=[0.5] * 24))
    assert out[0][1].rejected['demonstration:wrong_dimension'] == 2
    assert core.loop.pending.policy_id == cand.policy_id  # still waiting for it


@pytest.mark.parametrize('change, says', [
    ({'start': 99}, 'start must be a state'),
    ({'gamma': 1.0, 'horizon': 0}, 'gamma 1 needs a finite horizon'),
    ({'gamma': 5.0}, 'gamma must be in (0, 1]'),
    ({'horizon': 1}, 'horizon must be >= 2'),
    ({'horizon': 10 ** 9}, 'a model beyond'),
    ({'n_states': 10 ** 6, 'state_features': []}, 'a model beyond'),
    ({'n_actions': 10 ** 7}, 'a model beyond'),
    ({'state_features': [[] for _ in range(25)]}, 'must have shape (25, d >= 1)'),
    ({'state_features': [[1e308] * 25] * 25}, 'finite and within'),
])
def test_a_world_that_cannot_be_one_is_refused_and_the_learner_waits(change, says):
    from dataclasses import replace
    core = LearnerCore(LearnerConfig(**FAST))
    world = ExecutorCore(ExecutorConfig()).describe()
    out = core.on_transitions(replace(world, **change))
    assert [k for k, _ in out] == ['status'] and core.state == 'waiting_world'
    assert core.rejected == {'transitions:bad_value': 1} and says in core.last_rejection
    assert [k for k, _ in core.on_transitions(world)] == ['candidate', 'status']


def test_feedback_core_scripted_waits_for_both_scores():
    fb = FeedbackCore(FeedbackConfig(mode='scripted', competence=0.05, seed=1))
    out = fb.on_query(Query(query_id=1, new_policy_id=1, best_policy_id=0), 10.0)
    assert [k for k, _ in out] == ['status'] and out[0][1].open_query_id == 1  # current
    assert fb.on_score(Score(policy_id=1, task='g', true_utility=0.9), 10.5) == []
    out = fb.on_score(Score(policy_id=0, task='g', true_utility=0.1), 11.0)
    pref = out[0][1]
    assert (pref.query_id, pref.winner, pref.source) == (1, 'new', 'scripted')
    assert pref.latency_s == pytest.approx(1.0)
    assert fb.on_query(Query(query_id=1, new_policy_id=1, best_policy_id=0), 12.0) == []
    assert fb.on_text('new', 12.0)[0][1].rejected == {'feedback:scripted_mode': 1}


def _optimal_actions(world) -> list:
    """Return the gridworld's optimal stationary policy for its hidden utility, as actions."""
    return [int(a) for a in policy_iteration(world.transitions, world.features @ world.w_star,
                                             world.gamma)]


def test_executor_core_demonstration_score_and_recommendation():
    ex = ExecutorCore(ExecutorConfig(seed=3))
    world = ex.world
    policy = [3] * world.n_states
    out = dict(ex.on_candidate(Candidate(policy_id=4, task='gridworld', actions=policy)))
    demo, score = out['demonstration'], out['score']
    assert demo.policy_id == 4 and len(demo.features) == 25
    assert sum(demo.features) == pytest.approx(1.0, abs=1e-6)
    assert score.true_utility == pytest.approx(world.true_utility(np.array(demo.features)))
    again = dict(ex.on_candidate(Candidate(policy_id=4, task='gridworld', actions=policy)))
    assert again['demonstration'] == demo  # re-delivered candidate: same demonstration
    best = world.optimal_value()
    rec = ex.on_best_policy(BestPolicy(iteration=3, task='gridworld', best_policy_id=4,
                                       actions=_optimal_actions(world)))[0][1]
    assert rec.subject == 'recommendation' and rec.success
    assert rec.true_utility == pytest.approx(best) and rec.normalised == pytest.approx(1.0)
    ok, text = ex.replay_best()
    assert ok and 'iteration 3' in text
    assert set(TASKS) >= {'gridworld', 'nao_lattice13', 'nao_lattice20'}
    with pytest.raises(ValueError, match='known'):
        make_world('nope')


def test_a_recommendation_waits_for_the_evaluator_and_never_holds_up_a_demonstration():
    ex = ExecutorCore(ExecutorConfig(seed=3))
    world = ex.world
    steps = []
    world.build_reference = lambda budget_s: steps.append(budget_s) or len(steps) >= 2
    ex.start()
    while ex.collecting:
        ex.collect()
    assert ex.preparing
    best = world.optimal_value()
    opt = _optimal_actions(world)
    assert ex.on_best_policy(BestPolicy(iteration=1, task='gridworld', best_policy_id=4,
                                        actions=opt)) == []
    out = dict(ex.on_candidate(Candidate(policy_id=5, task='gridworld', actions=opt)))
    assert out['demonstration'].policy_id == 5  # the robot did not wait for the evaluator
    assert ex.on_best_policy(BestPolicy(iteration=2, task='gridworld', best_policy_id=5,
                                        actions=[0] * world.n_states)) == []
    assert ex.collect() == [] and ex.preparing  # the first of two chunks
    held = ex.collect()
    assert not ex.preparing and len(steps) == 2
    assert [(k, m.iteration) for k, m in held] == [('score', 1), ('score', 2)]
    assert held[0][1].true_utility == pytest.approx(best) and held[0][1].success
    assert not held[1][1].success
    rec, = ex.on_best_policy(BestPolicy(iteration=3, task='gridworld', best_policy_id=4,
                                        actions=opt))
    assert rec[1].iteration == 3  # ready: scored at once


def test_commands_reset_and_save(tmp_path):
    bus, rts, nodes = graph(learner_params={'session_dir': str(tmp_path / 's')},
                            feedback_params={'mode': 'topic'})
    learner = nodes['learner'].core
    everyone = list(rts.values())
    say = rts['probe'].create_publisher('/pf/feedback')
    for n, text in ((1, 'new'), (2, '0')):
        assert spin_all(everyone, lambda: learner.state == 'waiting_answer', timeout_s=30)
        say.publish(text)
        assert spin_all(everyone, lambda: learner.loop.n_answers == n, timeout_s=30)
    statuses = collect(rts['probe'], '/pf/status', Status)
    cmd = rts['probe'].create_publisher('/pf/command')
    cmd.publish(encode(Command(command='save')))
    spin_all(everyone, lambda: all(r.pending() == 0 for r in everyone), timeout_s=10)
    export = json.loads((tmp_path / 's' / 'session.json').read_text())
    assert len(export['answers']) >= 2
    old = learner.session
    cmd.publish(encode(Command(command='reset')))
    assert spin_all(everyone, lambda: learner.session != old, timeout_s=10)
    assert learner.loop.n_answers == 0
    assert bus.call('/learner/save')[0] is True  # Trigger service on the local bus
    assert any(s.node == 'learner' for s in statuses)
    # a reset through the service alone (the executor is not told): policy ids start again,
    # and the executor must run the new session's policy 0, not replay the old one
    ran = nodes['executor'].core.n_demonstrations
    assert spin_all(everyone, lambda: learner.state == 'waiting_answer', timeout_s=30)
    ok, text = bus.call('/learner/reset')
    assert ok and 'new session' in text
    assert spin_all(everyone, lambda: learner.state == 'waiting_answer', timeout_s=30)
    assert nodes['executor'].core.n_demonstrations >= ran + 2
    first = learner.loop.archive.features(0)
    demo, _ = nodes['executor'].core.done[(learner.session, 0)]
    assert list(first) == demo.features


@pytest.mark.parametrize('scales,n_bases', [([0.0, 2.0], 2), ([0.0], None)])
def test_learner_smoothness_parameter_shapes_the_prior(scales, n_bases):
    core = LearnerCore(LearnerConfig(smoothness=scales, **FAST))
    core.on_transitions(ExecutorCore(ExecutorConfig()).describe())
    bases = core.loop.posterior.bases
    assert (bases is None) if n_bases is None else bases.shape == (n_bases, 25, 25)


def test_live_competence_reaches_the_posterior():
    bus, rts, nodes = graph()
    learner = nodes['learner'].core
    assert spin_all(list(rts.values()), lambda: learner.loop is not None, timeout_s=30)
    assert rts['learner'].set_parameter('competence', 0.5) == (True, '')
    assert np.all(learner.loop.posterior.competences == 0.5)
    assert learner.status().noise_estimate == pytest.approx(0.5)
    ok, why = rts['learner'].set_parameter('prior', 'sphere')
    assert not ok and 'read-only' in why
    assert learner.rejected == {'parameter:refused': 1}  # counted, in /pf/status
    assert 'read-only' in learner.last_rejection
    assert rts['feedback'].set_parameter('competence', 2.0) == (True, '')
    assert nodes['feedback'].core.user.competence == 2.0
    assert rts['executor'].set_parameter('render_dir', '/tmp/x') == (True, '')
    assert nodes['executor'].core.config.render_dir == '/tmp/x'
    ok, why = rts['executor'].set_parameter('render_dir', '/etc/passwd/frames')
    assert not ok and 'cannot be made' in why
    assert nodes['executor'].core.config.render_dir == '/tmp/x'
    assert nodes['executor'].core.rejected == {'parameter:refused': 1}


def test_a_flood_of_bad_input_is_counted_in_full_and_logged_rate_limited(caplog):
    from pf_ros.rejections import LOG_EVERY, LOG_FIRST
    bus, rts, nodes = graph()
    pub = rts['probe'].create_publisher('/pf/preference')
    spin_all(list(rts.values()), lambda: False, timeout_s=0.2)
    caplog.clear()
    n = 2 * LOG_EVERY + 7
    with caplog.at_level('WARNING'):
        for i in range(n):
            pub.publish('not json' if i % 2 else encode(Preference(query_id=9999, winner='new')))
        spin_all(list(rts.values()), lambda: sum(nodes['learner'].core.rejected.values()) >= n,
                 timeout_s=20)
    counts = nodes['learner'].core.rejected
    assert counts == {'preference:not_json': n // 2, 'preference:unknown_query': n - n // 2}
    logged = [r.getMessage() for r in caplog.records if 'refused preference' in r.getMessage()]
    assert all(any(k in line for line in logged) for k in counts)   # every kind is logged
    expected = sum(min(c, LOG_FIRST) + c // LOG_EVERY for c in counts.values())
    assert len(logged) == expected < n


FREED = """
import numpy as np
from pf_ros.learner_node import return_freed_memory

def rss_mb():
    with open('/proc/self/status') as fh:
        return next(int(ln.split()[1]) / 1024 for ln in fh if ln.startswith('VmRSS:'))

big = np.ones(1 << 20)  # freed, it raises glibc's mmap threshold: the next come from the heap
del big
chunks = [np.ones(1 << 17) for _ in range(60)]  # 60 x 1 MB
keep = chunks[-1]  # holds the heap's top, so that only a trim can return the rest
del chunks
before = rss_mb()
print(return_freed_memory(), before - rss_mb())
"""


@pytest.mark.skipif(not pathlib.Path('/proc/self/status').exists(), reason='needs /proc')
def test_the_learner_gives_freed_temporaries_back(tmp_path):
    out = subprocess.run([sys.executable, '-c', FREED], capture_output=True, text=True,
                         check=True, timeout=60, cwd=tmp_path).stdout.split()
    if out[0] != 'True':
        pytest.skip('no glibc malloc_trim here')
    assert float(out[1]) > 40.0  # of the 59 MB freed in the heap's middle


def test_the_most_triplets_an_executor_takes_fit_one_message():
    from pf_msgs_py.codec import MAX_TEXT
    from pf_sim_bridge.executor_node import MAX_TRIPLETS, PARAMS
    assert PARAMS['n_triplets'].high == MAX_TRIPLETS
    world = ExecutorCore(ExecutorConfig(n_triplets=MAX_TRIPLETS)).describe()
    assert len(world.triplets) == MAX_TRIPLETS and len(encode(world)) < MAX_TEXT
    core = LearnerCore(LearnerConfig(**FAST))
    assert [k for k, _ in core.on_transitions(decode(encode(world), type(world)))] == [
        'candidate', 'status']


def test_the_executor_keeps_only_its_latest_demonstrations(monkeypatch):
    from pf_sim_bridge import executor_core
    monkeypatch.setattr(executor_core, 'KEEP_DONE', 3)
    ex = ExecutorCore(ExecutorConfig(n_triplets=50))
    cands = [Candidate(policy_id=i, task='gridworld', actions=[0] * 25) for i in range(5)]
    runs = [dict(ex.on_candidate(c))['demonstration'].run for c in cands]
    assert sorted(pid for _, pid in ex.done) == [2, 3, 4]
    assert dict(ex.on_candidate(cands[4]))['demonstration'].run == runs[4]  # the same run
    assert dict(ex.on_candidate(cands[0]))['demonstration'].run not in runs  # run again
