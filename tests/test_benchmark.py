"""Benchmark plumbing: target families, rows pooled over targets, the tail of the runs."""
import copy
import json

import numpy as np
import pytest

from pf_ros.loop import PFConfig
from pf_sim_bridge.benchmark import print_table, rows_of, run_jobs, session, Setting
from pf_sim_bridge.experiment import run_scripted_session
from pf_sim_bridge.gridworld import GridWorld, target_kind, TARGET_KINDS, target_weights
from pf_sim_bridge.humanoid.lattice_spec import build_lattice


def test_random_targets_cycle_through_the_documented_families():
    kinds = [GridWorld.for_seed('random', s).target_name for s in range(8)]
    assert kinds == list(TARGET_KINDS) * 2
    assert GridWorld.for_seed('corner', 5).target_name == 'corner'
    np.testing.assert_array_equal(GridWorld.for_seed('corner', 3).w_star, GridWorld().w_star)
    with pytest.raises(ValueError):
        target_kind('everywhere', 0)


@pytest.mark.parametrize('kind,marked', [('block', 4), ('single', 1), ('several', 3)])
def test_marked_targets_never_include_the_start_and_differ_by_seed(kind, marked):
    draws = [target_weights(kind, np.random.default_rng(s)) for s in range(30)]
    for w in draws:
        assert np.linalg.norm(w) == pytest.approx(1.0)
        top = np.flatnonzero(np.isclose(w, w.max()))
        assert len(top) == marked and 0 not in top
    assert len({tuple(np.flatnonzero(np.isclose(w, w.max()))) for w in draws}) > 5
    if kind == 'block':
        rows, cols = np.divmod(np.flatnonzero(np.isclose(draws[0], draws[0].max())), 5)
        assert np.ptp(rows) == 1 and np.ptp(cols) == 1


def test_dense_targets_are_unit_gaussian_directions():
    w = target_weights('dense', np.random.default_rng(1))
    assert np.linalg.norm(w) == pytest.approx(1.0) and np.count_nonzero(w) == 25


def test_the_gridworld_family_holds_every_finite_target_a_seed_can_draw():
    family, log_prior = GridWorld().target_family()
    assert family.shape == (15 + 24 + 2024, 25)
    assert np.exp(log_prior[:15]).sum() == pytest.approx(1 / 3)  # each kind a third
    assert np.exp(log_prior).sum() == pytest.approx(1.0)
    for world in [GridWorld()] + [GridWorld.for_seed('random', s) for s in range(12)]:
        found = np.all(np.isclose(family, world.w_star), axis=1).sum()
        assert found == (0 if world.target_name == 'dense' else 1), world.target_name


def test_an_oracle_setting_believes_the_targets_law_and_learns_within_it():
    setting = Setting('M_E=0.25 M_A=0.25', .25, PFConfig(n_samples=200)).told_the_family()
    assert setting.oracle and setting.name == 'M_E=0.25 M_A=0.25 oracle prior'
    world = GridWorld()
    family, _ = world.target_family()
    fresh = session(world, setting, 0, 0, keep_loop=True).loop.posterior
    atoms = fresh.fixed
    assert atoms.sum() == len(family) and (~atoms).sum() == 200  # the dense kind: sampled
    assert fresh.weights[atoms].sum() == pytest.approx(1 - world.family_sphere_share)
    result = session(world, setting, 12, 0, keep_loop=True)
    post = result.loop.posterior
    np.testing.assert_allclose(post.samples[atoms], family, atol=1e-12)  # never moved
    truth = np.flatnonzero(np.all(np.isclose(post.samples[atoms], world.w_star), axis=1))[0]
    assert post.weights[atoms][truth] > 5 * fresh.weights[atoms][truth]
    assert len(result.normalised) == 12


def test_a_setting_whose_user_says_tie_archives_ties_that_move_the_belief():
    setting = Setting('M_E=0.25 M_A=0.25', .25, PFConfig(n_samples=200)).saying_ties()
    assert setting.user_ties and setting.name == 'M_E=0.25 M_A=0.25 user says tie'
    world = GridWorld(target=[(4, 4)])  # one far state: the runs that miss it are worth the same
    result = session(world, setting, 12, 0, keep_loop=True)
    loop = result.loop
    words = [a.answer for a in loop.archive.answers]
    assert 'tie' in words and set(words) <= {'new', 'best', 'tie'}
    for a in loop.archive.answers:
        if a.answer == 'tie':  # only between runs the hidden utility cannot tell apart
            gap = world.w_star @ (loop.archive.features(a.new_policy_id)
                                  - loop.archive.features(a.best_policy_id))
            assert abs(gap) < 1e-9
    decisive = sum(w in ('new', 'best') for w in words)
    assert len(loop.posterior.diffs) == decisive + 2 * words.count('tie')


def _run(seed, target, qts, budget=10):
    curve = [0.0] * budget if qts is None else [0.0] * (qts - 1) + [1.0] * (budget - qts + 1)
    return {'setting': 's', 'seed': seed, 'target': target, 'normalised': curve,
            'latencies': [0.01] * budget, 'user_errors': [False] * budget,
            'queries_to_success': qts, 'error_rate': 0.0, 'competence': [0.25] * budget}


def test_rows_pool_every_target_then_one_row_per_target_with_the_tail():
    setting = Setting('s', 0.25, PFConfig())
    runs = [_run(3, 'a', 2), _run(4, 'a', None), _run(5, 'b', 4), _run(6, 'b', 6)]
    rows = rows_of('w', [setting], runs, 10, 'random', complete=False)
    assert [r['targets'] for r in rows] == ['random', 'a', 'b']
    pooled = rows[0]
    assert pooled['seeds'] == pooled['runs'] == 4 and pooled['first_seed'] == 3
    assert pooled['partial']
    every = rows_of('w', [setting], [_run(3, 'a', 2), _run(3, 'b', 3), _run(4, 'a', 2)], 10,
                    'all')[0]
    assert (every['seeds'], every['runs']) == (2, 3)  # every target on each seed
    assert pooled['success_rate'] == 0.75
    assert pooled['median_queries_to_success'] == 5.0            # (4 + 6) / 2
    assert pooled['p90_queries_to_success'] == pytest.approx(np.percentile([2, 11, 4, 6], 90))
    assert rows[1]['queries_to_success'] == [2, None] and rows[2]['first_seed'] == 5
    single = rows_of('w', [setting], runs[2:], 10, 'b')
    assert len(single) == 1 and 'partial' not in single[0]
    assert pooled['median_queries_to_success_ci95'] == [2.0, 11.0]  # 4 runs: their range
    text = print_table(rows, extra=('p90_queries_to_success', 'seeds'))
    head = text.splitlines()[0].split()
    assert head.count('p90_qts') == 1 and head.count('seeds') == 1 and 'success_ci95' in head
    assert text.splitlines()[1].split()[4:6] == ['5.000', '2-11']  # median and its interval


def test_a_session_keeps_its_learner_only_when_asked_and_a_probe_goes_on_from_it(script):
    world = GridWorld()
    config = PFConfig(n_samples=200)
    assert run_scripted_session(world, .25, config, 2, 0).loop is None
    kept = run_scripted_session(world, .25, config, 3, 0, keep_loop=True).loop
    assert kept.n_answers == 3
    probe = script('probe_plateau')
    for kind in probe.PROBES:
        loop = copy.deepcopy(kept)
        before = len(loop.posterior.diffs)
        scores = probe.probe(world, loop, kind, 4, .25, seed=0)
        assert len(scores) == 4 and all(np.isfinite(s) and s <= 1 + 1e-9 for s in scores)
        assert len(loop.posterior.diffs) == before + 4  # every probe answer was learned from
    assert len(kept.posterior.diffs) <= 3  # the kept learner itself is untouched


def test_the_probe_measures_how_often_a_user_prefers_the_optimum_and_what_telling_costs(script):
    probe = script('probe_plateau')
    world = GridWorld()
    optimum = world.optimal_policy()
    stay = np.full_like(optimum, world.n_actions - 1)  # never leaves the start: far worse
    far = probe.duel(world, stay, [0.25, 1.0], runs=50, seed=0, best_utility=0.0)
    assert far['optimum_beats_best'] == 1.0  # every run of the optimum beats a utility of 0
    assert far['duel_p@0.25'] > 0.9 and far['duel_p@1'] < far['duel_p@0.25']
    assert 1 <= far['duel_answers@0.25'] <= far['duel_answers@1'] < 20
    same = probe.duel(world, optimum, [0.25], runs=200, seed=0)
    assert 'optimum_beats_best' not in same
    assert abs(same['duel_p@0.25'] - 0.5) < 0.05  # the optimum against itself: a coin flip
    assert same['duel_answers@0.25'] is None or same['duel_answers@0.25'] > 200


def test_the_probe_runs_on_a_replayed_lattice_with_its_targets(script):
    probe = script('probe_plateau')
    names = probe.lattice_targets('lattice13', 'all')
    assert len(names) == 12 and 'right_hand_up' in names and 'start' not in names
    assert probe.lattice_targets('lattice13', 'crouch') == ['crouch']
    with pytest.raises(ValueError, match='posture of the lattice'):
        probe.lattice_targets('lattice13', 'cartwheel')
    spec = build_lattice(13)
    model = np.zeros((3, 13, 13))  # every move does what it intends: a deterministic lattice
    for s in range(13):
        for a in range(3):
            model[a, s, spec.successors[s, a]] = 1.0
    world = probe.make_world({'world': 'lattice13', 'target': 'right_hand_up',
                              'reference': model.tolist(), 'seed': 0})
    try:
        optimum = world.optimal_policy()  # the replay world's optimum: the wrapped lattice's
        demo = world.run(optimum, np.random.default_rng(0))
        assert demo.utility == pytest.approx(world.true_utility(demo.y))
        assert world.policy_value(optimum) == pytest.approx(world.optimal_value())
        hold = np.full_like(optimum, 2)  # never leaves the start
        assert probe.duel(world, hold, [0.25], runs=5, seed=0)['duel_p@0.25'] > 0.9
        same = probe.duel(world, optimum, [0.25], runs=5, seed=0)  # deterministic: equal runs
        assert same['duel_p@0.25'] == 0.5 and same['duel_answers@0.25'] is None
    finally:
        world.close()


def _echo(job):
    if job == 'stop':  # what a Ctrl-C does to the loop over finished runs
        raise KeyboardInterrupt
    return {'job': job}


def test_runs_report_each_tenth_into_a_log_and_an_interrupt_keeps_what_finished(capsys):
    records, complete = run_jobs(_echo, list(range(20)), 'toy', processes=1)
    lines = [x for x in capsys.readouterr().err.splitlines() if x.startswith('toy: ')]
    assert complete and len(records) == 20
    assert len(lines) == 10, lines
    assert lines[0].startswith('toy: 2/20 done,') and lines[-1].startswith('toy: 20/20 done,')
    records, complete = run_jobs(_echo, [0, 1, 2, 'stop', 4], 'toy', processes=1)
    assert not complete and [r['job'] for r in records] == [0, 1, 2]
    assert 'interrupted: 3 of 5 runs finished' in capsys.readouterr().err


@pytest.mark.parametrize('argv, says', [
    (['--seeds', '0'], 'must be positive'),
    (['--first-seed', '-1'], 'non-negative'),
    (['--budget20', '0'], 'must be positive'),
    (['--sizes', '13', '7'], 'no lattice of 7 postures; known: 13, 20'),
    (['--targets', 'cartwheel'], 'a posture of the 13-posture lattice'),
    (['--sizes', '20', '--targets', 'right_hand_up3'], None),
])
def test_the_humanoid_benchmark_refuses_bad_options_before_it_simulates(
        script, capsys, monkeypatch, argv, says):
    bench = script('bench_humanoid')

    def no_simulation(seconds):  # reached only once every option is valid
        raise RuntimeError('simulating')

    monkeypatch.setattr(bench, 'throughput', no_simulation)
    if says is None:  # a posture of the 20-posture lattice only: valid for --sizes 20
        with pytest.raises(RuntimeError, match='simulating'):
            bench.main(argv)
        return
    with pytest.raises(SystemExit) as exc:
        bench.main(argv)
    assert exc.value.code == 2 and says in capsys.readouterr().err


@pytest.mark.parametrize('name, argv, says', [
    ('bench_graph', ['--queries', '0'], 'must be positive'),
    ('bench_graph', ['--task', 'cartwheel'], "unknown task 'cartwheel'"),
    ('bench_reliability', ['--kills', '-1'], 'must be positive'),
    ('bench_reliability', ['--only', 'kill'], "unknown section 'kill'"),
    ('bench_reliability', ['--soak-answers', '50'], 'at least 100'),
    ('bench_reliability', ['--soak-answers', '500', '--resume-at', '600'],
     'at least --resume-at'),
    ('bench_teach', ['--seeds', '0'], 'must be positive'),
    ('bench_teach', ['--competence', '0'], 'must be positive'),
    ('bench_continuous', ['--first-seed', '-1'], 'must not be negative'),
    ('bench_continuous', ['--settings', '1,abc'], "got '1,abc'"),
])
def test_every_benchmark_refuses_bad_options_with_a_reason(script, capsys, name, argv, says):
    with pytest.raises(SystemExit) as exc:
        script(name).main(argv)
    assert exc.value.code == 2 and says in capsys.readouterr().err


class _Lattice:
    """A stand-in for PostureLattice where no run is simulated."""

    def __init__(self, size, target=''):
        pass

    def close(self):
        pass


def test_an_interrupted_humanoid_benchmark_runs_no_later_setting(script, monkeypatch, tmp_path):
    bench = script('bench_humanoid')
    ran, written = [], {}
    monkeypatch.setattr(bench, 'throughput', lambda seconds: {
        'executor_sim_s_per_wall_s': 1.0, 'bare_sim_s_per_wall_s': 1.0, 'rollout_ratio': 1.0,
        'demonstrations': 0, 'steps': 0})
    monkeypatch.setattr(bench, 'PostureLattice', _Lattice)
    monkeypatch.setattr(bench, 'reference_model', lambda world, cache: np.zeros(1))
    monkeypatch.setattr(bench, '_rows', lambda args, size, setting, *rest: ran.append(
        setting.name) or [{'setting': setting.name, 'partial': True}])
    monkeypatch.setattr(bench, 'print_table', lambda rows, extra=(): '')
    monkeypatch.setattr(bench, 'write_json', lambda path, rows, **meta: written.update(
        rows=rows))
    bench.main(['--replay', '--with-paper', '--with-default', '--json', str(tmp_path / 'h')])
    assert ran == ['M_E=0.25 M_A=0.25'] and written['rows'][0]['partial']


def _interrupt_after(first, calls):
    """Return a stand-in that gives `first` once, then is interrupted (a Ctrl-C)."""
    def stand_in(*args, **kwargs):
        calls.append(args)
        if len(calls) > 1:
            raise KeyboardInterrupt
        return first
    return stand_in


def test_an_interrupted_growth_benchmark_writes_the_cells_measured(script, monkeypatch,
                                                                   tmp_path):
    bench = script('bench_growth')
    cell = {'latency_median_s': 0.1, 'latency_p95_s': 0.2, 'latency_max_s': 0.3,
            'rejuvenation_s': 0.1, 'learner_bytes': 1e6, 'peak_rss_mb': 100}
    monkeypatch.setattr(bench, 'measure', _interrupt_after(cell, []))
    assert bench.main(['--json', str(tmp_path / 'g.json')]) == 0
    written = json.loads((tmp_path / 'g.json').read_text())
    assert written['rows'] == [cell] and written['complete'] is False


def test_an_interrupted_reliability_benchmark_keeps_its_finished_sections(script, monkeypatch,
                                                                          tmp_path):
    bench = script('bench_reliability')
    monkeypatch.setattr(bench, 'kills', lambda workdir, n, rng: {'kill_sessions': n,
                                                                 'crashes': 0})
    monkeypatch.setattr(bench, 'failovers', _interrupt_after({}, [None]))
    assert bench.main(['--only', 'kills,failovers', '--json', str(tmp_path / 'r.json')]) == 0
    written = json.loads((tmp_path / 'r.json').read_text())
    assert written['kill_sessions'] == 10 and written['sections'] == ['kills']
    assert written['complete'] is False and written['node_crashes'] == 0


def test_an_interrupted_graph_benchmark_keeps_its_finished_pairs(script, monkeypatch, tmp_path):
    bench = script('bench_graph')
    monkeypatch.setattr(bench, 'inprocess', lambda *a: {'wall_s': 1.0, 'answers': [1]})
    monkeypatch.setattr(bench, 'graph', _interrupt_after({'wall_s': 2.0, 'answers': [1]}, []))
    assert bench.main(['--json', str(tmp_path / 'b.json')]) == 0
    written = json.loads((tmp_path / 'b.json').read_text())
    assert written['graph_over_inprocess_ratio'] == 2.0 and written['complete'] is False
    assert written['rtt_samples'] == 0 and written['rtt_median_ms'] is None


def test_an_interrupted_teaching_benchmark_keeps_its_finished_sessions(script, monkeypatch,
                                                                       tmp_path):
    bench = script('bench_teach')
    run = {'queries_to_success': 3, 'seconds_answer_to_question': [1.5, 1.7],
           'seconds_to_first_question': 25.0}
    monkeypatch.setattr(bench, 'one_seed', _interrupt_after(run, []))
    monkeypatch.setattr(bench, 'ROOT', str(tmp_path))
    (tmp_path / 'config').mkdir()
    (tmp_path / 'config' / 'nao_lattice13.yaml').write_text(
        '/**/executor:\n  ros__parameters: {target: ""}\n')
    assert bench.main(['--seeds', '3', '--first-seed', '4', '--json',
                       str(tmp_path / 't.json')]) == 0
    (row,) = json.loads((tmp_path / 't.json').read_text())['rows']
    assert (row['seeds'], row['first_seed'], row['targets'], row['partial']) == (1, 4, '', True)
    assert row['success_rate'] == 1.0 and row['p90_queries_to_success'] == 3
