"""Benchmark: learner latency per query as the archive of answers grows and as D grows.

A synthetic linear world: 500 candidate demonstrations drawn in the unit ball of R^D, a hidden
w*, a scripted user of competence M_E = M_A = 0.25. For each (D, t) the learner is given t
answers to random pairs (its posterior conditioned on all of them, then rejuvenated once),
then answers `--queries` more real queries; the latency of each (posterior update, any
rejuvenation it triggers, and the EUS_NL query sequence over an argmax optimiser) is timed,
and so is one forced rejuvenation (resample and MCMC over all t answers), an answer's worst
case.
Memory: the bytes held by the posterior (samples, weights, archive of answer gaps) and the
learner's archive, and the process's peak RSS.
"""
import argparse
import json
import os
import resource
import sys
import time
from typing import Any, Dict, List, Optional, Tuple

import numpy as np

from pf_ros.loop import AnswerRecord, DemoRecord, PFConfig, PFLoop
from pf_ros.noise import ScriptedUser


class CandidateSet:
    """A LinearOptimiser over a fixed set of demonstrations: argmax_i <w, y_i>."""

    def __init__(self, y: np.ndarray):
        self.y, self.dim = y, y.shape[1]

    def optimise(self, w: np.ndarray) -> Tuple[List[int], np.ndarray]:
        idx = np.argmax(np.atleast_2d(w) @ self.y.T, axis=1)
        return [int(i) for i in idx], self.y[idx]


def _unit_ball(rng: np.random.Generator, n: int, d: int) -> np.ndarray:
    x = rng.standard_normal((n, d))
    return x / np.linalg.norm(x, axis=1, keepdims=True) * rng.random((n, 1)) ** (1.0 / d)


def measure(dim: int, answers: int, queries: int, seed: int,
            config: PFConfig) -> Dict[str, Any]:
    """Latencies of `queries` queries after `answers` archived answers, and memory."""
    rng = np.random.default_rng(seed)
    y = _unit_ball(rng, 500, dim)
    w_star = rng.standard_normal(dim)
    w_star /= np.linalg.norm(w_star)
    user = ScriptedUser(0.25, rng)
    opt = CandidateSet(y)
    loop = PFLoop(opt, config, np.random.default_rng(seed + 1))
    # t archived answers to random pairs, installed in one go (as a restored session would
    # be, without replaying every rejuvenation on the way)
    a, b = rng.integers(len(y), size=(2, answers))
    new = np.array([user.prefers_new(w_star @ y[i], w_star @ y[j]) for i, j in zip(a, b)])
    diffs = np.where(new[:, None], y[a] - y[b], y[b] - y[a])
    post = loop.posterior
    post.diffs = diffs
    post.log_weights = post.log_likelihood(post.samples, post.competences)
    post.rejuvenate()
    loop.archive.demos = {k: DemoRecord(k, int(v), y[v], y[v])
                          for k, v in enumerate(np.concatenate([a, b]))}
    loop.archive.answers = [AnswerRecord(q + 1, q, answers + q, 'new' if n else 'best')
                            for q, n in enumerate(new)]
    loop.best_policy_id = int(answers)
    loop._next_policy_id, loop._next_query_id = 2 * answers, answers + 1
    candidate = loop.propose()
    latencies = []
    for _ in range(queries):
        query = loop.on_demonstration(candidate.policy_id, y[candidate.policy])
        win = user.prefers_new(w_star @ y[candidate.policy], w_star @ loop.best_features)
        start = time.perf_counter()
        candidate = loop.on_answer(query.query_id, 'new' if win else 'best')
        latencies.append(time.perf_counter() - start)
    start = time.perf_counter()
    post.rejuvenate()   # the worst case of an answer: one resample-move over the archive
    rejuvenation = time.perf_counter() - start
    held = (post.samples.nbytes + post.log_weights.nbytes + post.diffs.nbytes
            + post._latent.nbytes
            + sum(d.features.nbytes + d.expected.nbytes for d in loop.archive.demos.values()))
    return {'dim': dim, 'answers': answers, 'queries': queries,
            'latency_median_s': float(np.median(latencies)),
            'latency_p95_s': float(np.percentile(latencies, 95)),
            'latency_max_s': float(np.max(latencies)),
            'rejuvenation_s': rejuvenation,
            'learner_bytes': int(held),
            'peak_rss_mb': resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0}


def main(argv: Optional[List[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument('--answers', default='10,100,1000', help='archive sizes t')
    ap.add_argument('--dims', default='5,25,100', help='feature dimensions D')
    ap.add_argument('--queries', type=int, default=20, help='timed queries per cell')
    ap.add_argument('--first-seed', '--seed', dest='seed', type=int, default=0,
                    help='seed of the random answers and the learner (default 0)')
    ap.add_argument('--json', default='results/bench_growth.json', help='output JSON')
    args = ap.parse_args(argv)
    config = PFConfig(competence=0.25)
    rows = []
    start = time.time()
    complete = True
    try:
        for dim in [int(d) for d in args.dims.split(',')]:
            for t in [int(a) for a in args.answers.split(',')]:
                rows.append(measure(dim, t, args.queries, args.seed, config))
                r = rows[-1]
                print(f"D={dim:4d} t={t:5d}  latency median {r['latency_median_s']:.3f} s  p95 "
                      f"{r['latency_p95_s']:.3f} s  max {r['latency_max_s']:.3f} s  one "
                      f"rejuvenation {r['rejuvenation_s']:.2f} s  learner "
                      f"{r['learner_bytes'] / 1e6:.2f} MB  peak RSS {r['peak_rss_mb']:.0f} MB",
                      flush=True)
    except KeyboardInterrupt:  # the cells measured so far are kept
        complete = False
        print(f'\ninterrupted: {len(rows)} cells measured', file=sys.stderr)
    os.makedirs(os.path.dirname(os.path.abspath(args.json)), exist_ok=True)
    with open(args.json, 'w') as f:
        json.dump({'rows': rows, 'command': 'scripts/bench_growth.sh', 'complete': complete,
                   'n_samples': config.n_samples, 'mcmc_steps': config.mcmc_steps,
                   'wall_time_s': time.time() - start}, f, indent=1)
    print(f'\nwrote {args.json} in {time.time() - start:.0f} s')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
