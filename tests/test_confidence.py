"""Confidence intervals of the benchmarks' figures, and pooling rows over seed halves."""
import json

import numpy as np
import pytest

from pf_ros.loop import PFConfig
from pf_sim_bridge.benchmark import rows_of, Setting
from pf_sim_bridge.confidence import median_interval, rate_interval, success_figures


def test_wilson_interval_matches_its_closed_form_and_stays_in_the_unit_interval():
    assert rate_interval(5, 10) == pytest.approx((0.2366, 0.7634), abs=1e-4)
    low, high = rate_interval(0, 10)
    assert low == 0.0 and high == pytest.approx(0.2775, abs=1e-4)
    low, high = rate_interval(10, 10)
    assert low == pytest.approx(0.7225, abs=1e-4) and high == pytest.approx(1.0)
    narrow, wide = rate_interval(75, 84), rate_interval(75, 84, confidence=0.99)
    assert wide[0] < narrow[0] < 75 / 84 < narrow[1] < wide[1]
    for bad in [(3, 2), (-1, 5), (0, 0)]:
        with pytest.raises(ValueError):
            rate_interval(*bad)


def test_median_interval_takes_the_exact_order_statistics():
    x = np.arange(1.0, 43.0)  # 42 runs: the 15th and 28th smallest cover the median at 95%
    assert median_interval(x) == (15.0, 28.0)
    assert median_interval(x[::-1]) == (15.0, 28.0)  # order of the runs does not matter
    assert median_interval([4.0, 1.0, 3.0]) == (1.0, 4.0)  # too few: the whole range
    with pytest.raises(ValueError):
        median_interval([])
    with pytest.raises(ValueError):
        median_interval([1.0, np.nan])


def test_median_interval_covers_the_median_of_a_bimodal_law_at_least_95_percent():
    rng = np.random.default_rng(0)
    # runs that succeed early (log-normal about 6) or late (uniform 20-61), 40% late
    n, trials = 42, 4000
    late = rng.random((trials, n)) < 0.4
    draws = np.where(late, rng.uniform(20, 61, (trials, n)), rng.lognormal(np.log(6), .5,
                                                                           (trials, n)))
    big = rng.random(400_000) < 0.4
    population = np.where(big, rng.uniform(20, 61, big.size),
                          rng.lognormal(np.log(6), .5, big.size))
    median = np.median(population)
    intervals = np.array([median_interval(d) for d in draws])
    covered = np.mean((intervals[:, 0] <= median) & (median <= intervals[:, 1]))
    assert covered >= 0.94
    assert np.mean(intervals[:, 1] - intervals[:, 0]) < np.mean(np.ptp(draws, axis=1)) / 2


def test_success_figures_count_failures_at_the_budget_plus_one():
    figures = success_figures([2, 4, 61, 99], budget=60)
    assert figures['success_rate'] == 0.5
    assert figures['median_queries_to_success'] == pytest.approx((4 + 61) / 2)
    assert figures['p90_queries_to_success'] == pytest.approx(np.percentile([2, 4, 61, 61], 90))
    assert figures['median_queries_to_success_ci95'] == [2.0, 61.0]
    assert figures['success_rate_ci95'] == pytest.approx(list(rate_interval(2, 4)))


def _run(seed, qts, budget=10):
    curve = [0.0] * budget if qts is None else [0.0] * (qts - 1) + [1.0] * (budget - qts + 1)
    return {'setting': 's', 'seed': seed, 'target': 't', 'normalised': curve,
            'latencies': [0.01] * budget, 'user_errors': [False] * budget,
            'queries_to_success': qts, 'error_rate': 0.0, 'competence': [0.25] * budget}


def _write(path, runs):
    rows = rows_of('w', [Setting('s', .25, PFConfig())], runs, 10, 'corner')
    path.write_text(json.dumps({'rows': rows}))
    return str(path)


def test_pooling_two_halves_gives_the_row_of_all_their_runs(script, tmp_path):
    pool_rows = script('pool_rows')
    runs = [_run(s, q) for s, q in enumerate([2, None, 5, 3, 9, None, 4, 7, 1, 6])]
    a, b = _write(tmp_path / 'a.json', runs[:5]), _write(tmp_path / 'b.json', runs[5:])
    whole = rows_of('w', [Setting('s', .25, PFConfig())], runs, 10, 'corner')[0]
    pooled = pool_rows.pool([pool_rows.load_rows(a), pool_rows.load_rows(b)])
    assert len(pooled) == 1
    for key in ('seeds', 'first_seed', 'median_queries_to_success', 'p90_queries_to_success',
                'success_rate', 'median_queries_to_success_ci95', 'success_rate_ci95',
                'queries_to_success', 'run_seeds'):
        assert pooled[0][key] == whole[key], key
    out = tmp_path / 'pooled.json'
    assert pool_rows.main([a, b, '--json', str(out)]) == 0
    assert json.loads(out.read_text())['rows'][0]['success_rate'] == 0.8


def test_pooling_refuses_a_seed_twice_and_non_benchmark_files(script, tmp_path, capsys):
    pool_rows = script('pool_rows')
    a = _write(tmp_path / 'a.json', [_run(0, 2), _run(1, 3)])
    b = _write(tmp_path / 'b.json', [_run(1, 3), _run(2, 4)])
    assert pool_rows.main([a, b]) == 2
    assert 'more than one file' in capsys.readouterr().err
    junk = tmp_path / 'junk.json'
    junk.write_text('{"rows": [{"world": "w"}]}')
    assert pool_rows.main([a, str(junk)]) == 2
    assert 'no row lists its runs' in capsys.readouterr().err
    assert pool_rows.main([a, str(tmp_path / 'missing.json')]) == 2
    assert 'not a benchmark JSON' in capsys.readouterr().err
