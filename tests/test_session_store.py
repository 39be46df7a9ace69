"""The learner's durable session store.

WAL SQLite, answers on disk before acknowledgement, a restarted learner resumes (same archive, same
open query or pending candidate).
"""
import multiprocessing
import os
import sqlite3

import numpy as np
import pytest

from pf_msgs_py import Demonstration, Preference
from pf_ros.learner_core import LearnerConfig, LearnerCore
from pf_ros.session_store import SessionStore
from pf_sim_bridge.executor_core import ExecutorConfig, ExecutorCore

FAST = {'n_samples': 200, 'restarts': 2, 'max_steps': 3}


def test_store_is_wal_and_durable(tmp_path):
    store = SessionStore(str(tmp_path))
    assert store._db.execute('PRAGMA journal_mode').fetchone()[0] == 'wal'
    store.add_demonstration(0, [1, 2], [0.5, 0.5])
    store.add_answer(1, 1, 0, 'new', 'human', 0.2)
    with pytest.raises(sqlite3.IntegrityError):
        store.add_answer(1, 1, 0, 'best')
    other = SessionStore(str(tmp_path))  # a second connection sees committed data at once
    assert other.answers() == [(1, 1, 0, 'new')]
    assert other.demonstrations() == {0: ([1, 2], [0.5, 0.5])}
    store.set_pending(1, [0, 0])
    assert other.pending() == (1, [0, 0])
    path = store.checkpoint()
    assert path.endswith('session.json')
    store.reset()
    assert other.is_empty() and other.answers() == []


def _step(core, ex, out):
    """Feed the executor's answer to whatever the learner published."""
    msgs = dict(out)
    if 'candidate' in msgs:
        demo = dict(ex.on_candidate(msgs['candidate']))['demonstration']
        return core.on_demonstration(demo)
    return None


def _open_together(folder, barrier, results):
    barrier.wait()
    try:
        SessionStore(folder)
        results.put('ok')
    except ValueError as exc:
        results.put(str(exc))


def test_processes_opening_one_new_store_together_all_get_it(tmp_path):
    # the learner and a session monitor start at once: SQLite refuses one of two set-ups of a
    # new store at once (locked) about one time in fifteen, and the store waits for the other
    ctx = multiprocessing.get_context('fork')
    got = []
    for k in range(12):
        barrier, results = ctx.Barrier(3), ctx.Queue()
        procs = [ctx.Process(target=_open_together,
                             args=(str(tmp_path / str(k)), barrier, results)) for _ in range(3)]
        for p in procs:
            p.start()
        got += [results.get(timeout=30) for _ in procs]
        for p in procs:
            p.join(timeout=30)
    assert got == ['ok'] * 36, [g for g in got if g != 'ok']


def test_answer_committed_before_acknowledged_and_resume(tmp_path):
    ex = ExecutorCore(ExecutorConfig(seed=1))
    world = ex.describe()
    core = LearnerCore(LearnerConfig(session_dir=str(tmp_path), **FAST),
                       SessionStore(str(tmp_path)))
    out = _step(core, ex, core.on_transitions(world))   # first demonstration: no query
    out = _step(core, ex, out)                          # second: a query
    query = dict(out)['query']
    for n in range(3):
        out = core.on_preference(Preference(query_id=query.query_id,
                                            winner=('new', 'best', 'tie')[n]))
        # acknowledged (a status and a next candidate are returned): it is on disk already
        assert SessionStore(str(tmp_path)).n_answers() == n + 1
        assert dict(out)['status'].n_answers == n + 1
        out = _step(core, ex, out)
        query = dict(out)['query']
    # the learner dies with query `query` open; a new one on the same folder resumes
    archive = dict(core.loop.archive.demos)
    answers = list(core.loop.archive.answers)
    fresh = LearnerCore(LearnerConfig(session_dir=str(tmp_path), **FAST),
                        SessionStore(str(tmp_path)))
    out = dict(fresh.on_transitions(world))
    assert fresh.resumed and fresh.session == core.session
    assert fresh.loop.archive.demos.keys() == archive.keys()
    for pid, demo in archive.items():  # exact: expected features and moves are stored
        np.testing.assert_array_equal(fresh.loop.archive.demos[pid].expected, demo.expected)
        np.testing.assert_array_equal(fresh.loop.archive.demos[pid].transitions,
                                      demo.transitions)
    assert len(demo.transitions) == world.horizon - 1   # the run's own moves reached it
    np.testing.assert_array_equal(fresh.loop.optimiser.transitions,
                                  core.loop.optimiser.transitions)
    assert [(a.query_id, a.answer) for a in fresh.loop.archive.answers] == \
        [(a.query_id, a.answer) for a in answers]
    assert fresh.loop.best_policy_id == core.loop.best_policy_id
    resumed_q = out['query']
    assert (resumed_q.new_policy_id, resumed_q.best_policy_id) == \
        (query.new_policy_id, query.best_policy_id)
    assert 'best_policy' in out
    # the stale id of the dead learner's query is refused, the resumed one taken
    if resumed_q.query_id != query.query_id:
        st = dict(fresh.on_preference(Preference(query_id=query.query_id, winner='new')))
        assert st['status'].rejected_total == 1
    out = fresh.on_preference(Preference(query_id=resumed_q.query_id, winner='new'))
    assert dict(out)['status'].n_answers == 4


def test_resume_resends_the_same_pending_candidate(tmp_path):
    ex = ExecutorCore(ExecutorConfig(seed=2))
    world = ex.describe()
    core = LearnerCore(LearnerConfig(session_dir=str(tmp_path), **FAST),
                       SessionStore(str(tmp_path)))
    out = _step(core, ex, core.on_transitions(world))
    pending = dict(out)['candidate']     # sent, not yet demonstrated when the learner dies
    fresh = LearnerCore(LearnerConfig(session_dir=str(tmp_path), **FAST),
                        SessionStore(str(tmp_path)))
    again = dict(fresh.on_transitions(world))['candidate']
    assert (again.policy_id, again.actions) == (pending.policy_id, pending.actions)
    demo = dict(ex.on_candidate(again))['demonstration']
    assert 'query' in dict(fresh.on_demonstration(demo))
    stale = Demonstration(policy_id=0, task='gridworld', features=demo.features)
    assert dict(fresh.on_demonstration(stale))['status'].rejected == {
        'demonstration:stale_policy': 1}


def test_undo_is_stored_and_a_restart_asks_the_query_again(tmp_path):
    ex = ExecutorCore(ExecutorConfig(seed=3))
    world = ex.describe()
    core = LearnerCore(LearnerConfig(session_dir=str(tmp_path), **FAST),
                       SessionStore(str(tmp_path)))
    out = _step(core, ex, _step(core, ex, core.on_transitions(world)))
    q1 = dict(out)['query']
    out = _step(core, ex, core.on_preference(Preference(query_id=q1.query_id, winner='new')))
    q2 = dict(out)['query']
    out = dict(core.on_preference(Preference(query_id=q1.query_id, winner='undo')))
    assert out['query'].query_id == q1.query_id and out['status'].n_answers == 0
    store = SessionStore(str(tmp_path))
    assert store.answers() == [] and store.retracted() == [(q1.query_id, 'new')]
    refused = dict(core.on_preference(Preference(query_id=q2.query_id, winner='best')))
    assert refused['status'].rejected_total == 1        # q2 was withdrawn with the answer
    fresh = LearnerCore(LearnerConfig(session_dir=str(tmp_path), **FAST),
                        SessionStore(str(tmp_path)))
    resumed = dict(fresh.on_transitions(world))['query']
    assert (resumed.query_id, resumed.new_policy_id) == (q1.query_id, q1.new_policy_id)
    out = dict(fresh.on_preference(Preference(query_id=q1.query_id, winner='best')))
    assert out['status'].n_answers == 1 and fresh.loop.best_policy_id == q1.best_policy_id
    assert SessionStore(str(tmp_path)).answers() == [(q1.query_id, q1.new_policy_id,
                                                      q1.best_policy_id, 'best')]


def test_a_withdrawn_candidates_id_is_never_given_again_after_a_restart(tmp_path):
    """An executor may hold a run of the withdrawn candidate under its id: never reuse it."""
    ex = ExecutorCore(ExecutorConfig(seed=3))
    world = ex.describe()
    core = LearnerCore(LearnerConfig(session_dir=str(tmp_path), **FAST),
                       SessionStore(str(tmp_path)))
    q1 = dict(_step(core, ex, _step(core, ex, core.on_transitions(world))))['query']
    withdrawn = dict(core.on_preference(Preference(query_id=q1.query_id, winner='new')))
    withdrawn = withdrawn['candidate']
    dict(core.on_preference(Preference(query_id=q1.query_id, winner='undo')))
    core.store.close()
    fresh = LearnerCore(LearnerConfig(session_dir=str(tmp_path), **FAST),
                        SessionStore(str(tmp_path)))
    assert dict(fresh.on_transitions(world))['query'].query_id == q1.query_id
    after = dict(fresh.on_preference(Preference(query_id=q1.query_id, winner='best')))
    assert after['candidate'].policy_id > withdrawn.policy_id


def test_a_session_resumes_only_with_its_own_parameters(tmp_path):
    ex = ExecutorCore(ExecutorConfig(seed=4))
    core = LearnerCore(LearnerConfig(session_dir=str(tmp_path), **FAST),
                       SessionStore(str(tmp_path)))
    _step(core, ex, core.on_transitions(ex.describe()))
    other = dict(FAST, restarts=5)
    with pytest.raises(ValueError, match=r'restarts: 2 -> 5'):
        LearnerCore(LearnerConfig(session_dir=str(tmp_path), **other), SessionStore(str(tmp_path)))
    LearnerCore(LearnerConfig(session_dir=str(tmp_path), override_session=True, **other),
                SessionStore(str(tmp_path)))
    LearnerCore(LearnerConfig(session_dir=str(tmp_path), **other),   # now bound to the new ones
                SessionStore(str(tmp_path)))


def test_a_restart_goes_on_exactly_as_the_uninterrupted_learner(tmp_path):
    """Store the belief and random state with every answer.

    Killed after an answer is committed but before its next candidate is, a restarted learner
    proposes the same one.
    """
    ex = ExecutorCore(ExecutorConfig(seed=5))
    world = ex.describe()
    core = LearnerCore(LearnerConfig(session_dir=str(tmp_path), **FAST),
                       SessionStore(str(tmp_path)))
    out = _step(core, ex, _step(core, ex, core.on_transitions(world)))
    for winner in ('new', 'best', 'new'):
        query = dict(out)['query']
        kept = []  # the belief stored with the answer, before the proposal's (with `nxt`)
        real = core.store.set_belief
        core.store.set_belief = lambda *a, **k: (kept.append((a, k)), real(*a, **k))
        out = core.on_preference(Preference(query_id=query.query_id, winner=winner))
        core.store.set_belief = real
        nxt = dict(out)['candidate']
        out = _step(core, ex, out)
    store = SessionStore(str(tmp_path))
    (args, kwargs), = kept
    store.set_belief(*args, **kwargs)
    with store._db:                      # as if the learner died before storing `nxt`
        store._db.execute("DELETE FROM meta WHERE key = 'pending'")
        store._db.execute("UPDATE meta SET value = ? WHERE key = 'next_policy_id'",
                          (str(nxt.policy_id),))  # written with the pending candidate
        store._db.execute('DELETE FROM demonstrations WHERE policy_id = ?', (nxt.policy_id,))
    fresh = LearnerCore(LearnerConfig(session_dir=str(tmp_path), **FAST),
                        SessionStore(str(tmp_path)))
    again = dict(fresh.on_transitions(world))['candidate']
    assert (again.policy_id, again.actions, again.steps) == \
        (nxt.policy_id, nxt.actions, nxt.steps)
    np.testing.assert_array_equal(fresh.loop.posterior.samples,
                                  core.loop.posterior.samples)


@pytest.mark.parametrize('killed', ['after_the_answer', 'after_the_proposal'])
def test_a_restart_between_two_writes_goes_on_exactly(tmp_path, killed):
    """
    Killed between storing an answer and its belief, or just after a proposal.

    The stored belief is then older than the answers (it is refitted incrementally: the later
    answers observed again with its random state), or it carries the draws the proposal
    consumed; either way the restarted learner goes on as the uninterrupted one.
    """
    ex = ExecutorCore(ExecutorConfig(seed=2))
    world = ex.describe()
    core = LearnerCore(LearnerConfig(session_dir=str(tmp_path), **FAST),
                       SessionStore(str(tmp_path)))
    out = _step(core, ex, _step(core, ex, core.on_transitions(world)))
    for winner in ('new', 'best'):
        out = _step(core, ex, core.on_preference(
            Preference(query_id=dict(out)['query'].query_id, winner=winner)))
    before = core.store.belief()      # stored with the last proposal: 2 answers
    out = core.on_preference(Preference(query_id=dict(out)['query'].query_id, winner='new'))
    nxt = dict(out)['candidate']
    store = SessionStore(str(tmp_path))
    if killed == 'after_the_answer':  # the answer is stored, its belief and `nxt` are not
        store.set_belief(**before)
        with store._db:
            store._db.execute("DELETE FROM meta WHERE key = 'pending'")
            store._db.execute("UPDATE meta SET value = ? WHERE key = 'next_policy_id'",
                              (str(nxt.policy_id),))
    assert store.n_answers() == 3 and store.belief()['n_answers'] == 3 - (
        killed == 'after_the_answer')
    fresh = LearnerCore(LearnerConfig(session_dir=str(tmp_path), **FAST),
                        SessionStore(str(tmp_path)))
    again = dict(fresh.on_transitions(world))['candidate']
    assert (again.policy_id, again.actions) == (nxt.policy_id, nxt.actions)
    np.testing.assert_array_equal(fresh.loop.posterior.samples, core.loop.posterior.samples)
    assert fresh.loop.rng.bit_generator.state == core.loop.rng.bit_generator.state


def test_demonstration_arrays_are_kept_in_binary_and_old_rows_still_read(tmp_path):
    store = SessionStore(str(tmp_path))
    policy = [[3, 1, 0, 4], [2, 2, 1, 0]]
    moves = [[0, 3, 1], [1, 1, 24]]
    store.add_demonstration(0, policy, [0.5, 0.5], {}, [0.4, 0.6], moves)
    with store._db:  # a row written before the binary column existed
        store._db.execute('INSERT INTO demonstrations (policy_id, policy, features, info, t, '
                          'transitions) VALUES (1, ?, ?, ?, 0, ?)',
                          ('[1, 2]', '[0.1, 0.9]', '{}', '[]'))
    first, old = store.demonstration_records()
    assert first['policy'].dtype == np.int8 and first['transitions'].dtype == np.int8
    np.testing.assert_array_equal(first['policy'], policy)
    np.testing.assert_array_equal(first['transitions'], moves)
    assert (old['policy'], old['transitions'], old['expected']) == ([1, 2], [], None)
    assert store.demonstrations()[0] == (policy, [0.5, 0.5])  # the JSON copy stays


class _Killed(Exception):
    """The learner process dies before a store write commits."""


def _session(folder, answers, kill_at=None):
    """
    Run a scripted session in one process with the learner killed before store write #kill_at.

    The killed learner is replaced by a fresh one on the same folder, as a restart would; the
    feedback side sends again an answer the restarted learner lacks. Returns the answers and
    the candidates (policy id -> actions) sent.
    """
    from pf_ros.feedback_core import FeedbackConfig, FeedbackCore
    ex = ExecutorCore(ExecutorConfig(n_triplets=300))
    world = ex.describe()
    fb = FeedbackCore(FeedbackConfig(mode='scripted'))
    sent, writes = {}, [0]

    def learner():
        store = SessionStore(folder)
        for name in ('add_answer', 'set_belief', 'set_pending', 'add_demonstration'):
            def write(*a, _real=getattr(store, name), **k):
                writes[0] += 1
                if writes[0] == kill_at:
                    raise _Killed()
                return _real(*a, **k)
            setattr(store, name, write)
        return LearnerCore(LearnerConfig(session_dir=folder, **FAST), store)

    def start():
        core = learner()
        try:
            return core, list(core.on_transitions(world))
        except _Killed:
            core.store.close()
            core = learner()
            return core, list(core.on_transitions(world))

    core, queue = start()
    while core.loop.n_answers < answers and queue:
        key, msg = queue.pop(0)
        try:
            if key == 'candidate':
                sent.setdefault(msg.policy_id, msg.actions)
                for k, m in ex.on_candidate(msg):
                    queue += fb.on_score(m, 0.0) if k == 'score' else [
                        ('demo', m)] if k == 'demonstration' else []
            elif key == 'demo':
                queue += core.on_demonstration(msg)
            elif key == 'query':
                queue += fb.on_query(msg, 0.0)
            elif key == 'preference':
                queue += core.on_preference(msg)
        except _Killed:
            core.store.close()
            core, queue = start()
            q = core.loop.open_query
            if q is not None and q.query_id in fb.sent:
                queue.append(('preference', fb.sent[q.query_id][0]))
        queue = [(k, m) for k, m in queue if k in ('candidate', 'demo', 'query', 'preference')]
    return [a.answer for a in core.loop.archive.answers][:answers], sent


def test_a_learner_killed_before_any_store_write_resumes_exactly(tmp_path):
    """Every write (answer, belief, proposal, demonstration) of 4 answers in turn."""
    ref_answers, ref_sent = _session(str(tmp_path / 'ref'), 4)
    for kill_at in range(1, 18):
        answers, sent = _session(str(tmp_path / f'k{kill_at}'), 4, kill_at)
        assert answers == ref_answers, kill_at
        assert all(sent[p] == ref_sent[p] for p in sent if p in ref_sent), kill_at


def test_an_event_is_stored_whole_or_not_at_all(tmp_path, monkeypatch):
    """A failure (a kill) between two statements of one event leaves none of it stored."""
    store = SessionStore(str(tmp_path))
    belief = {'n_answers': 0, 'best_policy_id': None, 'posterior': {'x': np.zeros(2)},
              'rng_state': {'state': 1}}
    store.set_belief(**belief)

    def killed(*args, **kwargs):
        raise KeyboardInterrupt  # the process dies after the pending row, before the belief

    monkeypatch.setattr(store, '_write_belief', killed)
    with pytest.raises(KeyboardInterrupt):
        store.set_pending(3, [[0, 1]], [0.5, 0.5], dict(belief, rng_state={'state': 2}))
    assert store.pending() is None
    assert store.belief()['rng_state'] == {'state': 1}
    monkeypatch.undo()
    store.set_pending(3, [[0, 1]], [0.5, 0.5], dict(belief, rng_state={'state': 2}))
    assert store.pending()[0] == 3 and store.belief()['rng_state'] == {'state': 2}


def _foreign_database(folder):
    path = folder / SessionStore.FILE
    db = sqlite3.connect(str(path))
    db.execute('CREATE TABLE photos (name TEXT)')
    db.commit()
    db.close()
    return path


@pytest.mark.parametrize('read_only', [False, True])
def test_a_database_that_is_not_a_sessions_is_refused_and_left_as_it_was(tmp_path, read_only):
    path = _foreign_database(tmp_path)
    with pytest.raises(ValueError, match='holds tables photos, not a session'):
        SessionStore(str(tmp_path), read_only=read_only)
    tables = sqlite3.connect(str(path)).execute('SELECT name FROM sqlite_master').fetchall()
    assert tables == [('photos',)]


def test_a_read_only_store_reads_a_live_session_and_cannot_write(tmp_path):
    writer = SessionStore(str(tmp_path))
    writer.add_answer(1, 1, 0, 'new')
    reader = SessionStore(str(tmp_path), read_only=True)
    writer.add_answer(2, 2, 1, 'best')  # committed by the writer: seen by the reader at once
    assert reader.n_answers() == 2
    with pytest.raises(sqlite3.OperationalError, match='readonly'):
        reader.set_meta('session', 'mine')
    reader.close()
    writer.close()
    with pytest.raises(ValueError, match='no session database'):
        SessionStore(str(tmp_path / 'absent'), read_only=True)
    assert not (tmp_path / 'absent').exists()


@pytest.fixture(scope='module')
def answered(tmp_path_factory):
    """Return a stored session of three answers, its last query open; and its world."""
    folder = tmp_path_factory.mktemp('answered')
    ex = ExecutorCore(ExecutorConfig(seed=6))
    world = ex.describe()
    core = LearnerCore(LearnerConfig(session_dir=str(folder), **FAST), SessionStore(str(folder)))
    out = _step(core, ex, _step(core, ex, core.on_transitions(world)))
    for winner in ('new', 'best', 'new'):
        out = _step(core, ex, core.on_preference(
            Preference(query_id=dict(out)['query'].query_id, winner=winner)))
    core.store.close()
    return folder, world


def _damaged(answered, tmp_path, *sql):
    import shutil
    folder = tmp_path / 'damaged'
    shutil.copytree(answered[0], folder)
    db = sqlite3.connect(str(folder / SessionStore.FILE))
    for statement in sql:
        db.execute(statement)
    db.commit()
    db.close()
    return str(folder)


@pytest.mark.parametrize('sql, says', [
    ("UPDATE demonstrations SET info = 'oops' WHERE policy_id = 1", 'cannot be read'),
    ('UPDATE demonstrations SET arrays = substr(arrays, 1, 40) WHERE policy_id = 1',
     'cannot be read'),
    ("UPDATE meta SET value = '[1, 2]' WHERE key = 'parameters'", 'not readable'),
    ("UPDATE meta SET value = '{' WHERE key = 'session'", "its 'session' cannot be read"),
    ("UPDATE answers SET answer = 'maybe' WHERE query_id = 2", 'does not fit the archive'),
    ('UPDATE answers SET new_policy_id = 77 WHERE query_id = 2', 'does not fit the archive'),
])
def test_a_session_whose_answers_cannot_be_read_back_does_not_start(
        answered, tmp_path, sql, says):
    folder = _damaged(answered, tmp_path, sql)
    before = open(f'{folder}/{SessionStore.FILE}', 'rb').read()
    store = SessionStore(folder)
    with pytest.raises(ValueError, match=says) as refused:
        LearnerCore(LearnerConfig(session_dir=folder, **FAST), store)
    store.close()
    assert folder in str(refused.value) and 'move' in str(refused.value)
    assert open(f'{folder}/{SessionStore.FILE}', 'rb').read() == before  # left as it is


@pytest.mark.parametrize('sql, part', [
    ("INSERT OR REPLACE INTO scores VALUES (0, '{\"policy_id\": 0, \"bogus\": 1}')", 'scores'),
    ("UPDATE belief SET posterior = X'0102'", 'belief'),
    ("INSERT OR REPLACE INTO meta VALUES ('pending', '{\"policy_id\": \"x\"}')", 'pending'),
    ("INSERT OR REPLACE INTO meta VALUES ('reopened', '{\"query_id\": 2}')", 'reopened'),
])
def test_what_only_saves_work_is_dropped_when_unreadable_and_the_answers_resume(
        answered, tmp_path, sql, part):
    folder = _damaged(answered, tmp_path, sql)
    core = LearnerCore(LearnerConfig(session_dir=folder, **FAST), SessionStore(folder))
    out = dict(core.on_transitions(answered[1]))
    assert core.rejected == {f'session:unreadable_{part}': 1}
    assert core.resumed and out['status'].n_answers == 3
    assert 'candidate' in out or 'query' in out


@pytest.mark.parametrize('sql', [
    "UPDATE demonstrations SET features = '[0.5]' WHERE policy_id = 1",
    "UPDATE demonstrations SET expected = '[0.5, 0.5]' WHERE policy_id = 0",
])
def test_a_session_that_does_not_fit_its_world_waits_and_is_never_written(answered, tmp_path,
                                                                          sql):
    folder = _damaged(answered, tmp_path, sql)
    store = SessionStore(folder)
    pending, n_answers = store.pending(), store.n_answers()
    core = LearnerCore(LearnerConfig(session_dir=folder, **FAST), store)
    for _ in range(2):  # the executor sends its world again: refused again, nothing written
        out = core.on_transitions(answered[1])
        assert [k for k, _ in out] == ['status'] and core.state == 'waiting_world'
    assert core.rejected == {'transitions:session_does_not_fit': 2}
    assert 'cannot resume in this world' in core.last_rejection
    assert (store.pending(), store.n_answers()) == (pending, n_answers)


def test_one_learner_node_per_session_folder(tmp_path):
    from pf_ros.learner_node import LearnerNode
    from pf_ros.runtime.local import LocalBus, LocalRuntime
    bus = LocalBus()
    params = dict(FAST, session_dir=str(tmp_path / 's'))
    first = LearnerNode(LocalRuntime('learner', bus, parameters=params))
    with pytest.raises(ValueError, match='in use by another learner') as refused:
        LearnerNode(LocalRuntime('learner2', bus, parameters=params))
    assert f'pid {os.getpid()}' in str(refused.value)
    first.close()
    LearnerNode(LocalRuntime('learner3', bus, parameters=params)).close()  # free again


def test_a_resumed_learner_counts_its_stored_answers_while_it_waits_for_the_world(
        answered, tmp_path):
    folder = _damaged(answered, tmp_path)  # a copy, undamaged
    core = LearnerCore(LearnerConfig(session_dir=folder, **FAST), SessionStore(folder))
    st = core.status()
    assert (st.state, st.n_answers) == ('waiting_world', 3)
    core.on_transitions(answered[1])
    assert core.status().n_answers == 3
