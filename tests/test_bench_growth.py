"""scripts/bench_growth.py measures on the learner as it is (a small cell, end to end)."""


def test_a_growth_cell_times_queries_after_archived_answers(script):
    from pf_ros.loop import PFConfig
    row = script('bench_growth').measure(4, 12, 3, 0, PFConfig(n_samples=200))
    assert row['dim'] == 4 and row['answers'] == 12 and row['queries'] == 3
    assert 0 < row['latency_median_s'] <= row['latency_max_s']
    assert row['rejuvenation_s'] > 0 and row['learner_bytes'] > 200 * 4 * 8
