"""
How far a benchmark's figures would move with other seeds: confidence intervals.

Queries to success are bimodal (a run succeeds within a few queries or late, or never), so a
median of 42 runs moves by several queries between seed sets (gridworld corner: 7.5 on seeds
0-83, 21.5 on 84-125). Every benchmark row carries these intervals beside its figures, so that
two learners are not told apart on a difference the seeds alone make.

The median's interval is distribution-free (order statistics, exact binomial coverage); the
success rate's is Wilson's score interval (sensible at rates near 0 or 1 and for few runs).
"""
from typing import Dict, Optional, Sequence, Tuple

import numpy as np
from scipy.stats import binom, norm

#: Coverage of the intervals the benchmarks report.
CONFIDENCE = 0.95


def median_interval(values: Sequence[float],
                    confidence: float = CONFIDENCE) -> Tuple[float, float]:
    """
    Return (low, high): order statistics that cover the population median with `confidence`.

    Distribution-free: x_(k) <= median <= x_(n+1-k) with probability 1 - 2 P(Bin(n, 1/2) < k),
    k the largest for which that is at least `confidence`. Below 6 values no k qualifies, and
    the range (min, max) is returned, which covers less (n = 5: 94%).
    """
    x = np.sort(np.asarray(values, dtype=float))
    if x.size == 0 or not np.all(np.isfinite(x)):
        raise ValueError('need at least one finite value')
    if not 0.0 < confidence < 1.0:
        raise ValueError(f'confidence must lie in (0, 1), got {confidence!r}')
    n = x.size
    ks = np.arange(1, n // 2 + 2)
    ok = 1.0 - 2.0 * binom.cdf(ks - 1, n, 0.5) >= confidence
    k = int(ks[ok].max()) if ok.any() else 1
    return float(x[k - 1]), float(x[n - k])


def rate_interval(successes: int, n: int,
                  confidence: float = CONFIDENCE) -> Tuple[float, float]:
    """Return Wilson's score interval (low, high) for a rate of successes in n trials."""
    if n < 1 or not 0 <= successes <= n:
        raise ValueError(f'need 0 <= successes <= n and n >= 1, got {successes} of {n}')
    if not 0.0 < confidence < 1.0:
        raise ValueError(f'confidence must lie in (0, 1), got {confidence!r}')
    z = float(norm.ppf(0.5 + confidence / 2.0))
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z * np.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / (1 + z * z / n)
    return float(max(0.0, centre - half)), float(min(1.0, centre + half))


def success_figures(queries: Sequence[Optional[float]], budget: int) -> Dict[str, object]:
    """
    Return a row's figures of queries to success, with their intervals.

    queries: per run, the queries to success; None (or more than budget) for a run that never
    succeeded. The median and p90 count those runs at budget + 1.
    """
    q = np.array([budget + 1 if x is None else min(x, budget + 1) for x in queries],
                 dtype=float)
    if q.size == 0:
        raise ValueError('no runs')
    succeeded = int(np.sum(q <= budget))
    return {
        'median_queries_to_success': float(np.median(q)),
        'median_queries_to_success_ci95': list(median_interval(q)),
        'p90_queries_to_success': float(np.percentile(q, 90)),
        'success_rate': succeeded / q.size,
        'success_rate_ci95': list(rate_interval(succeeded, q.size)),
    }
