"""
Record each continuous humanoid task's optimum: a long CMA-ES run on the hidden utility.

The optimum (1 on the normalised scale of queries to success) is the best true utility found
by CMA-ES (pycma) on the hidden utility, directly on the executor's robot ("the real one"):
the search scores each candidate by one run (a random start phase) and each generation's best
by policy_value(theta), the mean utility of the executor's n_eval fixed-seed runs (the scale
recommendations are scored on); the optimum is the largest such policy_value. The search
starts from the best of the hand-made examples. The random value (0 on that scale) is the mean
utility of uniformly random parameter vectors. Written once to
pf_sim_bridge/data/humanoid_optima.json with the command that produced it.
"""
import argparse
import json
import multiprocessing as mp
import os
import sys
import time
from typing import Dict, List, Optional

import cma
import numpy as np

from pf_sim_bridge.humanoid.continuous import ContinuousTask, example_params, N_PARAMS
from pf_sim_bridge.humanoid.continuous import OPTIMA_PATH, TASKS

_TASK: Optional[ContinuousTask] = None


def _init(task: str, duration: float) -> None:
    global _TASK
    _TASK = ContinuousTask(task, duration)


def _value(theta: np.ndarray) -> float:
    return _TASK.policy_value(np.clip(theta, -1.0, 1.0))


def _one_run(job: tuple) -> float:
    theta, seed = job
    return _TASK.run(np.clip(theta, -1.0, 1.0), np.random.default_rng(seed)).utility


def _random_value(seed: int) -> float:
    rng = np.random.default_rng(seed)
    return _TASK.run(rng.uniform(-1.0, 1.0, N_PARAMS), rng).utility


def optimise(task: str, duration: float, evals: int, n_random: int, processes: int,
             seed: int) -> Dict[str, object]:
    """Return the task's record: optimum, its parameters, the random value, the search."""
    t0 = time.time()
    with mp.get_context('fork').Pool(processes, _init, (task, duration)) as pool:
        starts = [example_params(k) for k in ('rest', 'raise_right', 'wave_right',
                                              'reach_forward')]
        values = pool.map(_value, starts)
        x0 = starts[int(np.argmax(values))]
        es = cma.CMAEvolutionStrategy(np.clip(x0, -0.999, 0.999), 0.3, {
            'popsize': 16, 'bounds': [-1.0, 1.0], 'seed': seed, 'verbose': -9,
            'maxfevals': evals})
        best_x, best_v, n = x0, float(max(values)), len(starts)
        rng = np.random.default_rng(seed)
        while not es.stop():
            xs = es.ask()
            vs = pool.map(_one_run, [(x, int(s)) for x, s in
                                     zip(xs, rng.integers(2 ** 31, size=len(xs)))])
            es.tell(xs, [-v for v in vs])
            n += len(xs)
            top = np.clip(xs[int(np.argmax(vs))], -1.0, 1.0)
            value = pool.apply(_value, (top,))
            if value > best_v:
                best_x, best_v = top, float(value)
            print(f'{task}: {n} evaluations, best {best_v:.4f}', file=sys.stderr, flush=True)
        randoms = pool.map(_random_value, range(seed, seed + n_random))
    return {'duration_s': duration, 'optimum': best_v, 'params': [float(v) for v in best_x],
            'random_value': float(np.mean(randoms)), 'n_random': n_random,
            'evaluations': n, 'start': ['rest', 'raise_right', 'wave_right',
                                        'reach_forward'][int(np.argmax(values))],
            'wall_time_s': round(time.time() - t0, 1)}


def main(argv: Optional[List[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument('--tasks', default=','.join(TASKS))
    ap.add_argument('--duration', type=float, default=4.0, help='demonstration length (s)')
    ap.add_argument('--evals', type=int, default=600, help='CMA-ES evaluations per task')
    ap.add_argument('--random', type=int, default=64, help='random parameter vectors')
    ap.add_argument('--processes', type=int, default=2)
    ap.add_argument('--seed', type=int, default=1)
    ap.add_argument('--out', default=OPTIMA_PATH)
    args = ap.parse_args(argv)
    record = {'tasks': {}}
    if os.path.exists(args.out):
        with open(args.out, encoding='utf-8') as fh:
            record = json.load(fh)
    for task in [t for t in args.tasks.split(',') if t]:
        record['tasks'][task] = optimise(task, args.duration, args.evals, args.random,
                                         args.processes, args.seed)
        record['tasks'][task]['command'] = ('scripts/humanoid_optimum.sh ' + ' '.join(
            sys.argv[1:] if argv is None else argv)).strip()
    record['definition'] = ('optimum = max over a CMA-ES run of policy_value (mean hidden '
                            'utility of ContinuousTask.n_eval runs from eval_seed on the '
                            "executor's robot); random_value = mean utility of uniformly "
                            'random parameters')
    with open(args.out, 'w', encoding='utf-8') as fh:
        json.dump(record, fh, indent=1)
        fh.write('\n')
    print(json.dumps({t: {k: v for k, v in e.items() if k != 'params'}
                      for t, e in record['tasks'].items()}, indent=1))
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
