"""Several executors on one learner: assignment, a dead executor's work taken over."""
import pytest

from pf_ros.dispatch import Dispatcher
from pf_ros.learner_core import LearnerConfig, LearnerCore
from pf_sim_bridge.executor_core import ExecutorConfig, ExecutorCore

FAST = {'n_samples': 200, 'restarts': 2, 'max_steps': 3}


def test_dispatcher_assigns_reassigns_and_forgives():
    d = Dispatcher(timeout_s=5.0)
    assert d.assign(0, 0.0) == ''                 # no executor known yet: any
    d.done(0, '', 1.0)
    d.seen('b', 1.0)
    d.seen('a', 1.0)
    assert d.assign(1, 2.0) == 'a' and d.assign(1, 3.0) == 'a'
    assert not d.overdue(6.9) and d.overdue(7.1)
    assert d.reassign(7.1) == 'b' and d.suspects == {'a'}
    d.done(1, 'b', 8.0)
    assert d.assignment is None and d.assign(2, 8.0) == 'b'   # a is suspected
    d.seen('a', 9.0)                                          # a is back
    assert d.reassign(20.0) == 'a' and d.reassigned == 2
    solo = Dispatcher(timeout_s=1.0)
    solo.seen('x', 0.0)
    solo.assign(0, 0.0)
    assert solo.reassign(2.0) == 'x'              # the only one: re-sent to it
    assert not Dispatcher(0.0).overdue(1e9)
    with pytest.raises(ValueError):
        Dispatcher(-1.0)


def test_a_dead_executors_candidate_goes_to_the_other_and_records_who_ran_it():
    now = [0.0]
    ex_a = ExecutorCore(ExecutorConfig(seed=1), node_name='executor_a')
    ex_b = ExecutorCore(ExecutorConfig(seed=2), node_name='executor_b')
    core = LearnerCore(LearnerConfig(demonstration_timeout_s=10.0, **FAST),
                       clock=lambda: now[0])
    cand = dict(core.on_transitions(ex_a.describe()))['candidate']
    core.on_transitions(ex_b.describe())          # a second executor joins
    assert cand.executor == 'executor_a'
    assert ex_b.on_candidate(cand) == []          # not b's: ignored, not refused
    demo = dict(ex_a.on_candidate(cand))['demonstration']
    assert demo.executor == 'executor_a'
    cand = dict(core.on_demonstration(demo))['candidate']
    assert cand.executor == 'executor_a' and core.tick() == []
    now[0] = 11.0                                 # executor_a died with the candidate
    again = dict(core.tick())['candidate']
    assert (again.policy_id, again.executor) == (cand.policy_id, 'executor_b')
    assert 'executor_a' in core.dispatch_note
    demo = dict(ex_b.on_candidate(again))['demonstration']
    out = dict(core.on_demonstration(demo))
    assert 'query' in out and core.loop.archive.demos[demo.policy_id].policy is not None
    assert demo.executor == 'executor_b'
