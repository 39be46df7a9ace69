"""Nodes that follow the learner's status: held, confirmed, stale, foreign and early messages.

Core level (no middleware): a query or candidate is acted on only once the learner's status
names it; a stale one (a latched sample after a restart) is refused and never asked or run; one
of another session is refused after the hold; an answer that overtakes its query is held until
it comes, or expires with a counted reason; a lost answer is sent again.
"""
from dataclasses import replace

import pytest

from pf_msgs_py import Candidate, Command, Preference, Query, Score, Status
from pf_ros import learner_core
from pf_ros.feedback_core import ANSWER_HOLD_S, FeedbackConfig, FeedbackCore, RESEND_S
from pf_ros.follow import HOLD_S
from pf_ros.learner_core import LearnerConfig, LearnerCore
from pf_sim_bridge.executor_core import ExecutorConfig, ExecutorCore

S = 'sess'


def learner_status(open_id=None, n_answers=0, pending=None, session=S):
    return Status(node='learner', state='waiting_answer' if open_id else 'waiting_demonstration',
                  open_query_id=open_id, n_answers=n_answers, pending_policy_id=pending,
                  session=session)


def prefs(out):
    return [m for k, m in out if k == 'preference']


def test_a_query_is_asked_once_the_learner_names_it_and_a_stale_one_never():
    fb = FeedbackCore(FeedbackConfig(mode='topic'), learner='learner')
    q1 = Query(query_id=1, new_policy_id=1, best_policy_id=0, iteration=0, session=S)
    fb.on_query(q1, 0.0)
    assert fb.open_query is None  # no word from the learner yet: held
    out = fb.on_learner_status(learner_status(open_id=1), 0.1)
    assert fb.open_query == q1 and out[-1][1].open_query_id == 1  # status is current
    assert prefs(fb.on_text('new', 0.2))[0].session == S
    # a restarted node: the latched query 1 comes again, the learner has stored its answer
    fresh = FeedbackCore(FeedbackConfig(mode='topic'), learner='learner')
    fresh.on_learner_status(learner_status(n_answers=1), 5.0)
    fresh.on_query(q1, 5.1)
    assert fresh.open_query is None
    assert fresh.status().rejected == {'query:stale_query': 1}
    assert fresh.on_text('best', 5.2)[0][1].rejected['feedback:no_open_query'] == 1


def test_a_query_of_another_session_is_never_shown_and_counted_once():
    fb = FeedbackCore(FeedbackConfig(mode='topic'), learner='learner')
    fb.on_learner_status(learner_status(open_id=1), 0.0)
    fb.on_query(Query(query_id=1, new_policy_id=1, best_policy_id=0, session=S), 0.0)
    forged = Query(query_id=999, new_policy_id=5, best_policy_id=0, session='forged')
    fb.on_query(forged, 1.0)
    assert fb.open_query.query_id == 1
    assert fb.tick(1.0 + HOLD_S / 2) == [] and fb.status().rejected == {}
    fb.tick(1.0 + HOLD_S)
    fb.tick(2.0 + HOLD_S)
    assert fb.status().rejected == {'query:other_session': 1}
    assert fb.open_query.query_id == 1 and prefs(fb.on_text('new', 20.0))[0].query_id == 1


def test_an_answer_that_overtakes_its_query_is_held_then_given_or_expires():
    fb = FeedbackCore(FeedbackConfig(mode='topic'), learner='learner')
    fb.on_learner_status(learner_status(open_id=1), 0.0)
    fb.on_query(Query(query_id=1, new_policy_id=1, best_policy_id=0, session=S), 0.0)
    assert prefs(fb.on_text('new #1', 0.5))[0].winner == 'new'
    assert prefs(fb.on_text('best #2', 0.6)) == []      # query 2 is not here yet: held
    assert fb.status().rejected == {}
    fb.on_learner_status(learner_status(n_answers=1), 0.7)
    out = fb.on_query(Query(query_id=2, new_policy_id=2, best_policy_id=1, iteration=1,
                            session=S), 0.8)
    out += fb.on_learner_status(learner_status(open_id=2, n_answers=1), 0.9)
    assert [(p.query_id, p.winner) for p in prefs(out)] == [(2, 'best')]
    assert fb.on_text('tie #4', 1.0)[0][1].rejected == {'feedback:unknown_query': 1}  # too far
    assert prefs(fb.on_text('tie #3', 1.0)) == []
    assert fb.tick(1.0 + ANSWER_HOLD_S - 0.1) == []
    fb.tick(1.0 + ANSWER_HOLD_S)
    fb.tick(2.0 + ANSWER_HOLD_S)
    assert fb.status().rejected == {'feedback:unknown_query': 1, 'feedback:expired': 1}


def test_an_answer_the_learner_lacks_is_sent_again():
    fb = FeedbackCore(FeedbackConfig(mode='topic'), learner='learner')
    fb.on_learner_status(learner_status(open_id=1), 0.0)
    fb.on_query(Query(query_id=1, new_policy_id=1, best_policy_id=0, session=S), 0.0)
    (sent,) = prefs(fb.on_text('best', 0.1))
    assert prefs(fb.on_learner_status(learner_status(open_id=1), 0.2)) == []  # in flight
    again = prefs(fb.on_learner_status(learner_status(open_id=1), 0.1 + RESEND_S))
    assert again == [sent]                         # the learner restarted without it
    assert prefs(fb.on_learner_status(learner_status(n_answers=1), 9.0)) == []


def test_an_executor_runs_a_candidate_the_learner_waits_for_and_never_a_stale_one():
    ex = ExecutorCore(ExecutorConfig(n_triplets=50), learner='learner')
    actions = [0] * ex.world.n_states
    old = Candidate(policy_id=3, task='gridworld', actions=actions, iteration=1, session=S)
    ex.on_learner_status(learner_status(open_id=4, n_answers=2), 0.0)
    out = ex.on_candidate(old, 0.1)   # the latched candidate after a restart: demonstrated
    assert [k for k, _ in out] == ['status'] and ex.n_demonstrations == 0
    assert ex.status().rejected == {'candidate:stale_policy': 1}
    new = Candidate(policy_id=5, task='gridworld', actions=actions, iteration=2, session=S)
    assert ex.on_candidate(new, 0.2) == [] and ex.n_demonstrations == 0  # not named yet
    out = ex.on_learner_status(learner_status(n_answers=2, pending=5), 0.3)
    demo = [m for k, m in out if k == 'demonstration'][0]
    assert demo.policy_id == 5 and demo.session == S and ex.n_demonstrations == 1


def test_the_learner_keeps_scores_resends_a_waiting_query_and_refuses_other_sessions(
        monkeypatch):
    from pf_msgs_py import Demonstration
    clock = [0.0]
    core = LearnerCore(LearnerConfig(n_samples=200, restarts=2, max_steps=3),
                       clock=lambda: clock[0])
    early = Preference(query_id=1, winner='new', source='scripted', session=core.session)
    assert core.on_preference(early) == []      # before the world: held, not refused
    ex = ExecutorCore(ExecutorConfig(n_triplets=300))
    out = core.on_transitions(ex.describe())
    assert core.status().rejected == {'preference:unknown_query': 1}  # handled, once
    for _ in range(2):
        cand = [m for k, m in out if k == 'candidate'][0]
        run = dict(ex.on_candidate(cand))
        core.on_score(run['score'])
        out = core.on_demonstration(run['demonstration'])
    q = [m for k, m in out if k == 'query'][0]
    relayed = [s.policy_id for k, s in out if k == 'score']
    assert relayed == [q.new_policy_id, q.best_policy_id]
    assert core.tick() == []
    clock[0] += learner_core.RESEND_S
    again = core.tick()
    assert [k for k, _ in again] == ['query', 'score', 'score', 'status']
    forged = Preference(query_id=q.query_id, winner='new', session='forged')
    core.on_preference(forged)
    bad_demo = Demonstration(policy_id=9, task='gridworld', features=[0.04] * 25,
                             session='forged')
    core.on_demonstration(bad_demo)
    core.on_score(Score(policy_id=7, task='gridworld', true_utility=1.0, session='forged'))
    st = core.status()
    assert st.n_answers == 0 and st.open_query_id == q.query_id
    assert {k: v for k, v in st.rejected.items() if 'other_session' in k} == {
        'preference:other_session': 1, 'demonstration:other_session': 1,
        'score:other_session': 1}


def test_the_score_relayed_is_the_one_of_the_run_the_learner_archived():
    core = LearnerCore(LearnerConfig(n_samples=200, restarts=2, max_steps=3))
    dead, alive = (ExecutorCore(ExecutorConfig(n_triplets=300, seed=s), node_name=n)
                   for s, n in ((1, 'a'), (2, 'b')))
    out = core.on_transitions(alive.describe())
    for _ in range(2):
        cand = [m for k, m in out if k == 'candidate'][0]
        first = dict(dead.on_candidate(replace(cand, executor='a')))  # then it died
        run = dict(alive.on_candidate(cand))    # the candidate re-sent to the other one
        assert first['score'].run != run['score'].run
        core.on_score(first['score'])
        core.on_score(run['score'])
        out = core.on_demonstration(run['demonstration'])
        core.on_score(first['score'])            # late, and of the run not shown
    relayed = {s.policy_id: s for k, s in out if k == 'score'}
    assert relayed and all(s.run.startswith('b-') for s in relayed.values())


def _lose_a_score(core, executor, clock, out):
    """Demonstrate two candidates, the second one's score lost; tick until it is asked for."""
    for _ in range(2):
        cand = [m for k, m in out if k == 'candidate'][0]
        run = dict(executor.on_candidate(cand))
        if cand.policy_id == 0:
            core.on_score(run['score'])  # the second demonstration's score is lost
        out = core.on_demonstration(run['demonstration'])
    for _ in range(4):
        clock[0] += learner_core.RESEND_S
        asked = [m for k, m in core.tick() if k == 'candidate']
        if asked:
            break
    return core.loop.open_query, asked


def test_a_score_lost_with_every_node_that_had_it_is_asked_for_again():
    clock = [0.0]
    core = LearnerCore(LearnerConfig(n_samples=200, restarts=2, max_steps=3),
                       clock=lambda: clock[0])
    ex = ExecutorCore(ExecutorConfig(n_triplets=300))
    q, asked = _lose_a_score(core, ex, clock, core.on_transitions(ex.describe()))
    assert [(c.policy_id, c.score_only) for c in asked] == [(q.new_policy_id, True)]
    assert 'no score of policy' in core.dispatch_note
    fresh = ExecutorCore(ExecutorConfig(n_triplets=300), node_name='executor2',
                         learner='learner')
    fresh.on_learner_status(learner_status(open_id=q.query_id, session=core.session), 0.0)
    out = fresh.on_candidate(asked[0], 0.0)
    assert [k for k, _ in out] == ['score']   # a score only: no demonstration to refuse
    core.on_score(out[0][1])
    clock[0] += learner_core.RESEND_S
    relayed = [m.policy_id for k, m in core.tick() if k == 'score']
    assert sorted(relayed) == sorted([q.new_policy_id, q.best_policy_id])


def test_a_lost_score_of_a_vector_policy_is_asked_for_as_a_vector():
    clock = [0.0]
    core = LearnerCore(LearnerConfig(task='nao_reach', optimiser='nao_reach_cmaes',
                                     n_samples=200, restarts=1, max_steps=2,
                                     optimiser_options='{budget: 12, processes: 1, '
                                                       'duration: 0.5}'),
                       clock=lambda: clock[0])
    ex = ExecutorCore(ExecutorConfig(task='nao_reach'))
    try:
        q, (again,) = _lose_a_score(core, ex, clock, core.begin())
        assert (again.policy_id, again.score_only, again.kind) == (q.new_policy_id, True,
                                                                   'vector')
        assert again.params == core.loop.archive.demos[q.new_policy_id].policy.tolist()
        rejected = dict(ex.rejected)
        assert [k for k, _ in ex.on_candidate(again)] == ['score'] and ex.rejected == rejected
    finally:
        core.close()
        ex.world.close()


def test_a_feedback_reset_drops_the_open_query_which_the_learner_then_asks_again():
    core = FeedbackCore(FeedbackConfig(mode='topic'), learner='learner')
    q = Query(query_id=1, new_policy_id=1, best_policy_id=0, session=S)
    core.on_learner_status(learner_status(open_id=1), 0.0)
    core.on_query(q, 0.0)
    assert core.open_query == q
    core.on_command(Command(command='reset', target='feedback'))
    assert core.open_query is None
    core.on_query(q, RESEND_S)            # the learner sends the waiting query again
    assert core.open_query == q and prefs(core.on_text('new', RESEND_S + 1))[0].query_id == 1


def test_a_candidate_the_optimiser_failed_to_propose_is_proposed_on_the_next_tick():
    core = LearnerCore(LearnerConfig(n_samples=200, restarts=2, max_steps=3))
    ex = ExecutorCore(ExecutorConfig(n_triplets=300))
    out = core.on_transitions(ex.describe())
    for _ in range(2):
        cand = [m for k, m in out if k == 'candidate'][0]
        out = core.on_demonstration(dict(ex.on_candidate(cand))['demonstration'])
    q = core.loop.open_query
    real = core.loop.optimiser.optimise
    core.loop.optimiser.optimise = lambda w: (_ for _ in ()).throw(RuntimeError('plugin bug'))
    with pytest.raises(RuntimeError, match='plugin bug'):
        core.on_preference(Preference(query_id=q.query_id, winner='new', session=core.session))
    assert core.loop.n_answers == 1 and core.loop.open_query is None  # the answer stands
    core.loop.optimiser.optimise = real
    again = [m for k, m in core.tick() if k == 'candidate']
    assert len(again) == 1 and core.loop.pending.policy_id == again[0].policy_id
    assert 'proposing again' in core.dispatch_note


def test_a_restarted_feedback_node_undoes_the_learners_last_stored_answer():
    core = FeedbackCore(FeedbackConfig(mode='topic'), learner='learner')
    assert core.undo(0.0)[0][0] == 'status' and core.rejected == {'feedback:nothing_to_undo': 1}
    st = learner_status(open_id=4, n_answers=3)
    st.last_answer_id = 3
    core.on_learner_status(st, 0.0)
    assert core.on_text('undo #2', 1.0)[0][0] == 'status'  # not the last answer
    assert core.last_rejection.startswith('feedback:not_last_answer: #2; only the last answer '
                                          '(#3)')
    (key, pref), _ = core.on_text('undo', 1.0)
    assert key == 'preference' and (pref.query_id, pref.winner) == (3, 'undo')
