"""The PF loop (Algorithm 1): events, bad input, restore, and a whole scripted session."""
from dataclasses import replace

import numpy as np
import pytest

from pf_ros.loop import (AnswerRecord, Archive, DemoRecord, DimensionMismatch, DuplicateAnswer,
                         InvalidAnswer, InvalidFeatures, PAPER_CONFIG, PFConfig, PFInputError,
                         PFLoop, StaleQuery, UnknownPolicy, UnknownQuery)
from pf_ros.posterior import Posterior
from pf_ros.query import HELD_SHARE, select_query, unheld_goals
from pf_sim_bridge.experiment import queries_to_success, run_scripted_session, tabular_optimiser
from pf_sim_bridge.gridworld import GridWorld

SMALL = PFConfig(n_samples=400, mcmc_steps=5)
#: the same with goals in the prior: atoms that never move must come back exactly too
CONFIGS = pytest.mark.parametrize('config', [SMALL, replace(SMALL, goals=0.2)],
                                  ids=['sampled', 'with_goals'])


def _loop(seed=0, config=SMALL):
    world = GridWorld()
    rng = np.random.default_rng(seed)
    return world, rng, PFLoop(tabular_optimiser(world, rng), config, rng)


def _snapshot(loop):
    a = loop.archive
    return (dict(a.demos).keys(), {k: v.features.copy() for k, v in a.demos.items()},
            list(a.answers), loop.posterior.diffs.copy(), loop.posterior.samples.copy(),
            loop.best_policy_id, loop.open_query, loop.pending)


def _assert_same(s1, s2):
    assert s1[0] == s2[0] and s1[2] == s2[2] and s1[5:] == s2[5:]
    for k in s1[1]:
        np.testing.assert_array_equal(s1[1][k], s2[1][k])
    np.testing.assert_array_equal(s1[3], s2[3])
    np.testing.assert_array_equal(s1[4], s2[4])


def test_event_flow_answers_move_the_best_and_the_posterior():
    world, rng, loop = _loop()
    c0 = loop.propose()
    assert loop.propose() is c0  # asking again returns the pending candidate
    assert loop.on_demonstration(c0.policy_id, world.demonstrate(c0.policy, rng)) is None
    assert loop.best_policy_id == c0.policy_id
    c1 = loop.propose()
    q1 = loop.on_demonstration(c1.policy_id, world.demonstrate(c1.policy, rng))
    assert (q1.new_policy_id, q1.best_policy_id) == (c1.policy_id, c0.policy_id)
    c2 = loop.on_answer(q1.query_id, 'new')
    assert loop.best_policy_id == c1.policy_id and len(loop.posterior.diffs) == 1
    q2 = loop.on_demonstration(c2.policy_id, world.demonstrate(c2.policy, rng))
    c3 = loop.on_answer(q2.query_id, 'skip')
    assert loop.best_policy_id == c1.policy_id and len(loop.posterior.diffs) == 1
    assert c3.policy_id == c2.policy_id + 1 and loop.n_answers == 2
    assert loop.recommend().shape == (world.horizon - 1, world.n_states)  # a table (T, S)


def test_a_tie_says_the_two_are_worth_about_the_same():
    world, rng, loop = _loop()
    c = loop.propose()
    loop.on_demonstration(c.policy_id, world.demonstrate(c.policy, rng))
    c = loop.propose()
    q = loop.on_demonstration(c.policy_id, world.demonstrate(c.policy, rng))
    gap = loop.archive.features(q.new_policy_id) - loop.best_features

    def spread():  # posterior-mean |utility gap| between the two demonstrations
        p = loop.posterior
        return float(p.weights @ np.abs(p.samples @ gap))

    before = spread()
    best = loop.best_policy_id
    loop.on_answer(q.query_id, 'tie')
    assert loop.best_policy_id == best and len(loop.posterior.diffs) == 2
    np.testing.assert_allclose(loop.posterior.diffs, [gap, -gap])
    assert spread() < 0.8 * before, (spread(), before)


def test_a_person_who_finds_every_run_alike_is_shown_other_places():
    """Ties inform the belief, so a learner told "the same" goes to look elsewhere."""
    world = GridWorld(target=[(2, 2)])
    rng = np.random.default_rng(1)
    loop = PFLoop(tabular_optimiser(world, rng), SMALL, np.random.default_rng(2))
    c = loop.propose()
    loop.on_demonstration(c.policy_id, world.demonstrate(c.policy, rng))
    c = loop.propose()
    places = set()
    for _ in range(15):
        q = loop.on_demonstration(c.policy_id, world.demonstrate(c.policy, rng))
        places.add(int(np.argmax(c.expected)))  # where the run was to spend most of its time
        c = loop.on_answer(q.query_id, 'tie')
    assert len(places) >= 8, sorted(places)


@pytest.mark.parametrize('bad,error', [
    ([np.nan] * 25, InvalidFeatures), ([np.inf] + [0.0] * 24, InvalidFeatures),
    ([0.1] * 24, DimensionMismatch), ('not numbers', InvalidFeatures),
    ([[0.0] * 25], DimensionMismatch)])
def test_bad_features_raise_typed_errors_and_change_nothing(bad, error):
    world, rng, loop = _loop()
    c0 = loop.propose()
    loop.on_demonstration(c0.policy_id, world.demonstrate(c0.policy, rng))
    c1 = loop.propose()
    before = _snapshot(loop)
    with pytest.raises(error) as info:
        loop.on_demonstration(c1.policy_id, bad)
    assert isinstance(info.value, PFInputError) and info.value.code
    _assert_same(before, _snapshot(loop))


def test_bad_answers_raise_typed_errors_and_change_nothing():
    world, rng, loop = _loop()
    c = loop.propose()
    loop.on_demonstration(c.policy_id, world.demonstrate(c.policy, rng))
    c = loop.propose()
    with pytest.raises(UnknownPolicy):
        loop.on_demonstration(c.policy_id + 7, world.demonstrate(c.policy, rng))
    q = loop.on_demonstration(c.policy_id, world.demonstrate(c.policy, rng))
    c = loop.on_answer(q.query_id, 'best')
    q2 = loop.on_demonstration(c.policy_id, world.demonstrate(c.policy, rng))
    before = _snapshot(loop)
    for qid, answer, error in [(q.query_id, 'new', DuplicateAnswer), (999, 'new', UnknownQuery),
                               (q2.query_id, 'maybe', InvalidAnswer),
                               ('x', 'new', UnknownQuery)]:
        with pytest.raises(error):
            loop.on_answer(qid, answer)
        _assert_same(before, _snapshot(loop))
    loop.on_answer(q2.query_id, 'tie')
    c = loop.propose()
    q3 = loop.on_demonstration(c.policy_id, world.demonstrate(c.policy, rng))
    with pytest.raises((StaleQuery, DuplicateAnswer)):
        loop.on_answer(q2.query_id, 'new')
    assert loop.open_query == q3


@CONFIGS
def test_restore_resumes_the_same_belief_and_open_query(config):
    world, rng, loop = _loop(3, config)
    c = loop.propose()
    loop.on_demonstration(c.policy_id, world.demonstrate(c.policy, rng))
    c = loop.propose()
    for answer in ('new', 'best', 'new', 'tie'):
        q = loop.on_demonstration(c.policy_id, world.demonstrate(c.policy, rng))
        c = loop.on_answer(q.query_id, answer)
    q = loop.on_demonstration(c.policy_id, world.demonstrate(c.policy, rng))
    a = loop.archive
    _, _, fresh = _loop(4, config)
    fresh.restore(list(a.demos.values()), a.answers)
    assert fresh.best_policy_id == loop.best_policy_id
    for pid, demo in a.demos.items():  # the model-expected features come back too
        np.testing.assert_array_equal(fresh.archive.demos[pid].expected, demo.expected)
    np.testing.assert_array_equal(fresh.posterior.diffs, loop.posterior.diffs)
    atoms = loop.posterior.fixed
    assert atoms.any() == (config.goals > 0)
    if atoms.any():  # exact: the same weights within the atoms, whatever the sampled part
        within = [p.weights[p.fixed] / p.weights[p.fixed].sum() for p in (loop.posterior,
                                                                          fresh.posterior)]
        np.testing.assert_allclose(within[0], within[1], rtol=1e-9)
    assert fresh.open_query.new_policy_id == q.new_policy_id
    assert fresh.open_query.best_policy_id == q.best_policy_id
    fresh.on_answer(fresh.open_query.query_id, 'new')
    bad = DemoRecord(0, None, np.zeros(24), np.zeros(24))
    with pytest.raises(PFInputError):
        fresh.restore([bad], [])
    assert fresh.n_answers == 5


def test_a_stored_belief_is_used_only_beside_the_answer_gaps_it_was_taken_after():
    world, rng, loop = _loop(3)
    c = loop.propose()
    loop.on_demonstration(c.policy_id, world.demonstrate(c.policy, rng))
    c = loop.propose()
    for answer in ('new', 'tie', 'best'):
        q = loop.on_demonstration(c.policy_id, world.demonstrate(c.policy, rng))
        c = loop.on_answer(q.query_id, answer)
    belief, a = loop.belief(), loop.archive
    assert int(belief.posterior['n_gaps']) == 4  # a tie is two gaps
    older = replace(belief, posterior={k: v for k, v in belief.posterior.items()
                                       if k != 'n_gaps'})  # a belief of an older version
    other = replace(belief, posterior={**belief.posterior, 'n_gaps': np.array(3)})
    for stored, exact in ((belief, True), (older, False), (other, False)):
        _, _, fresh = _loop(4)
        fresh.restore(list(a.demos.values()), a.answers, belief=stored)
        np.testing.assert_array_equal(fresh.posterior.diffs, loop.posterior.diffs)
        assert np.array_equal(fresh.posterior.samples, loop.posterior.samples) == exact


def test_queries_to_success_definition():
    assert queries_to_success([0.1, 0.97, 0.5, 0.96, 1.0]) == 4
    assert queries_to_success([0.99, 0.99]) == 1
    assert queries_to_success([0.99, 0.5]) is None
    assert queries_to_success([]) is None


@pytest.mark.parametrize('selection', ['auto', 'eus_nl', 'ids'])
def test_scripted_session_on_the_gridworld_learns_the_target(selection):
    world = GridWorld()
    config = PFConfig(selection=selection)
    reached = [run_scripted_session(world, 0.25, config, 30, seed).normalised[-1]
               for seed in range(3)]
    # every run heads for the target region (0 is a random policy, 1 the optimum)
    assert min(reached) > 0.85, reached


def test_journal_sees_each_validated_event_before_the_loop_changes():
    world, rng, _ = _loop()
    seen = []

    def journal(kind, record):
        seen.append((kind, record))
        if kind == 'answer' and record.answer == 'tie':
            raise OSError('disk full')

    loop = PFLoop(tabular_optimiser(world, rng), SMALL, rng, journal=journal)
    c = loop.propose()
    demo = world.run(c.policy, rng)
    loop.on_demonstration(c.policy_id, demo.y, demo.triplets)
    c = loop.propose()
    q = loop.on_demonstration(c.policy_id, world.demonstrate(c.policy, rng))
    assert [k for k, _ in seen] == ['proposal', 'demonstration', 'proposal', 'demonstration']
    np.testing.assert_array_equal(seen[1][1].transitions, demo.triplets)
    with pytest.raises(InvalidAnswer):
        loop.on_answer(q.query_id, 'maybe')      # refused before the journal hears of it
    assert len(seen) == 4
    before = _snapshot(loop)
    with pytest.raises(OSError):
        loop.on_answer(q.query_id, 'tie')        # the journal failed: nothing changed
    _assert_same(before, _snapshot(loop))
    loop.on_answer(q.query_id, 'new')
    assert [k for k, _ in seen[-3:]] == ['answer', 'belief', 'proposal']
    assert seen[-2][1].n_answers == loop.n_answers == 1


def test_config_refuses_an_unknown_prior_or_selection_and_bad_draws():
    with pytest.raises(ValueError, match='prior'):
        PFConfig(prior='bogus')
    with pytest.raises(ValueError, match='selection'):
        PFConfig(selection='greedy')
    for draws in (-1, 2.5, True):
        with pytest.raises(ValueError, match='draws'):
            PFConfig(draws=draws)
    assert PFConfig(draws=0).draws == 0 and PAPER_CONFIG.draws == 0


@CONFIGS
def test_undo_returns_exactly_to_the_belief_before_the_last_answer(config):
    world, rng, loop = _loop(5, config)
    c = loop.propose()
    loop.on_demonstration(c.policy_id, world.demonstrate(c.policy, rng))
    c = loop.propose()
    q = loop.on_demonstration(c.policy_id, world.demonstrate(c.policy, rng))
    c = loop.on_answer(q.query_id, 'best')
    q = loop.on_demonstration(c.policy_id, world.demonstrate(c.policy, rng))
    before = _snapshot(loop)
    c = loop.on_answer(q.query_id, 'new')
    assert loop.best_policy_id == q.new_policy_id
    with pytest.raises(PFInputError):
        loop.undo(q.query_id - 1)                       # only the last answer
    again = loop.undo(q.query_id)
    assert again == q and loop.open_query == q and loop.pending is None
    after = _snapshot(loop)
    assert after[0] == before[0] and after[5:] == before[5:] and after[2] == before[2]
    np.testing.assert_array_equal(after[3], before[3])
    np.testing.assert_array_equal(after[4], before[4])   # the very same samples
    c = loop.on_answer(q.query_id, 'best')               # answered again, differently
    assert loop.best_policy_id == q.best_policy_id and loop.n_answers == 2
    loop.undo(q.query_id)
    loop.undo(q.query_id - 1)                             # further back: refitted
    assert loop.n_answers == 0 and len(loop.posterior.diffs) == 0
    with pytest.raises(PFInputError):
        loop.undo(q.query_id - 1)


def test_a_given_belief_replaces_the_configured_prior_and_must_fit_the_world():
    world = GridWorld()
    rng = np.random.default_rng(0)
    optimiser = tabular_optimiser(world, rng)
    family = np.eye(25)[[24, 12, 3]]
    loop = PFLoop(optimiser, SMALL, rng, posterior=Posterior.over(family, rng))
    assert loop.posterior.n_samples == 3  # not SMALL's 400
    c = loop.propose()
    loop.on_demonstration(c.policy_id, world.demonstrate(c.policy, rng))
    c = loop.propose()
    q = loop.on_demonstration(c.policy_id, world.demonstrate(c.policy, rng))
    loop.on_answer(q.query_id, 'new')
    loop.restore(list(loop.archive.demos.values()), loop.archive.answers)  # refit: same support
    np.testing.assert_array_equal(loop.posterior.samples, family)
    with pytest.raises(DimensionMismatch):
        PFLoop(optimiser, SMALL, rng, posterior=Posterior.over(np.eye(4), rng))


def test_archive_counts_how_long_the_best_so_far_has_stood():
    archive = Archive()
    assert archive.stood(0) == 0
    given = [(1, 0, 'best'), (2, 0, 'new'), (3, 2, 'best'), (4, 2, 'tie'), (5, 2, 'skip')]
    for qid, (new, best, answer) in enumerate(given, start=1):
        archive.answers.append(AnswerRecord(qid, new, best, answer))
    assert archive.stood(2) == 3  # every answer since policy 2 won kept it
    assert archive.stood(5) == 0  # the last answer was not about policy 5


def test_unheld_goals_go_to_each_place_no_demonstration_has_held():
    world = GridWorld()
    opt = tabular_optimiser(world, np.random.default_rng(0))
    held = np.zeros(world.n_states)
    held[[0, 1, 5, 24]] = [0.6, 0.25, 0.19, 0.3]  # 5 was only crossed
    policies, ybar = unheld_goals(opt, held)
    unheld = [s for s in range(world.n_states) if s not in (0, 1, 24)]
    assert len(policies) == len(ybar) == len(unheld)
    assert list(np.argmax(ybar, axis=1)) == unheld  # each goes there and stays
    assert unheld_goals(opt, np.ones(world.n_states))[0] == []
    reach = np.ones(world.n_states)
    reach[[2, 3]] = [0.1, 0.05]  # places a short run can hold only briefly
    held[[2, 3]] = [0.05, 0.01]
    goals = np.argmax(unheld_goals(opt, held, reach)[1], axis=1)
    assert 2 not in goals and 3 in goals  # 2 was held for half of what a run can give it


def test_plateau_goals_join_the_candidates_only_once_the_best_has_stood(monkeypatch):
    import pf_ros.loop as loop_module
    seen = []

    def spy(*args, **kwargs):
        seen.append(args[9] if len(args) > 9 else kwargs.get('extra'))
        return select_query(*args, **kwargs)

    monkeypatch.setattr(loop_module, 'select_query', spy)
    world, rng, loop = _loop(config=replace(SMALL, plateau_goals=2))
    c = loop.propose()
    loop.on_demonstration(c.policy_id, world.demonstrate(c.policy, rng))
    c = loop.propose()
    for _ in range(4):
        q = loop.on_demonstration(c.policy_id, world.demonstrate(c.policy, rng))
        c = loop.on_answer(q.query_id, 'best')
    assert [extra is None for extra in seen] == [True, True, False, False, False]
    held = loop.archive.held()
    goals, ybar = seen[-1]
    assert len(goals) == int(np.sum(held < HELD_SHARE)) > 0
    with pytest.raises(ValueError, match='plateau_goals'):
        PFConfig(plateau_goals=-1)
