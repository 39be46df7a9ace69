"""scripts/bench_growth.py measures on the learner as it is (a small cell, end to end)."""
import importlib.util
import os

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def _bench():
    spec = importlib.util.spec_from_file_location(
        'bench_growth', os.path.join(ROOT, 'scripts', 'bench_growth.py'))
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_a_growth_cell_times_queries_after_archived_answers():
    from pf_ros.loop import PFConfig
    row = _bench().measure(4, 12, 3, 0, PFConfig(n_samples=200))
    assert row['dim'] == 4 and row['answers'] == 12 and row['queries'] == 3
    assert 0 < row['latency_median_s'] <= row['latency_max_s']
    assert row['rejuvenation_s'] > 0 and row['learner_bytes'] > 200 * 4 * 8
