"""Benchmark: PF on the continuous worlds (cartpole, bicycle, the humanoid's tasks).

Each row is a (world, optimiser, M_E, M_A) setting over seeds first-seed, ...; the scripted
user judges the true utility of each demonstration (cartpole: fraction of the 3,000 steps
balanced; bicycle: 1 - mean squared tilt over 30,000 steps; humanoid nao_reach / nao_wave /
nao_balance: the task's hidden utility of the motion on the executor's robot, normalised
between random parameters and the recorded optimum); the definition of queries to success is
the shared one (pf_sim_bridge.experiment). Besides the usual columns a row reports the
learner's rollouts (mean per run) and those its archive saved. The humanoid's learner rolls
out on its own nominal robot (the plugin's model), the demonstrations run on the executor's.
"""
import argparse
from dataclasses import replace
from functools import partial
import os
import time
from typing import Any, Callable, Dict, List, Optional

import numpy as np

from pf_ros.loop import PFConfig
from pf_sim_bridge.benchmark import learner_config, print_table, run_record, Setting, summarise
from pf_sim_bridge.benchmark import run_jobs, write_json
from pf_sim_bridge.experiment import run_scripted_session

WORLDS = ('cartpole', 'bicycle', 'nao_reach', 'nao_wave', 'nao_balance')


def _humanoid_cmaes(world, rng, processes: int = 1, model_budget: int = 0):
    from pf_sim_bridge.humanoid.model import learner_cmaes
    options = {'budget': model_budget} if model_budget else {}
    return learner_cmaes(rng, world.task, world.duration, processes=processes, **options)


def _world(name: str, model_processes: int = 1, bicycle_features: str = 'quadratic',
           model_budget: int = 0) -> tuple:
    """(world factory, {optimiser name: factory(world, rng)}, default budget in queries)."""
    if name.startswith('nao_'):
        from pf_sim_bridge.humanoid.continuous import ContinuousTask
        return (partial(ContinuousTask, name[len('nao_'):]),
                {'cmaes': partial(_humanoid_cmaes, processes=model_processes,
                                  model_budget=model_budget)}, 15)
    if name == 'cartpole':
        from pf_sim_bridge import cartpole
        return (cartpole.CartPole, {'lspi': cartpole.lspi_optimiser,
                                    'cmaes': cartpole.cmaes_optimiser}, 15)
    from pf_sim_bridge import bicycle
    return (partial(bicycle.Bicycle, features=bicycle_features),
            {'cmaes': bicycle.cmaes_optimiser}, 20)


def settings(base: PFConfig) -> List[Setting]:
    """Return the paper's setting M_E = M_A = 1, and the competent user .25 / .25."""
    return [Setting(f'M_E={m:g} M_A={m:g}', m, replace(base, competence=m)) for m in (1.0, .25)]


def _one(job: tuple) -> Dict[str, Any]:
    world_name, opt_name, setting, seed, budget, model_processes, bicycle_features, mbudget = job
    factory, optimisers, _ = _world(world_name, model_processes, bicycle_features, mbudget)
    make: Callable = optimisers[opt_name]
    made: List[Any] = []

    def tracked(world: Any, rng: np.random.Generator) -> Any:
        made.append(make(world, rng))
        return made[-1]
    world = factory()
    result = run_scripted_session(world, setting.user_competence, setting.config, budget,
                                  seed, make_optimiser=tracked)
    for thing in [world] + made:  # simulators and rollout workers of the humanoid
        if hasattr(thing, 'close'):
            thing.close()
    record = run_record(setting, seed, result)
    record.update(world=world_name, optimiser=opt_name, counters=result.counters)
    return record


def main(argv: Optional[List[str]] = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument('--seeds', type=int, default=21, help='runs per row (default 21)')
    ap.add_argument('--first-seed', type=int, default=0, help='seeds are first-seed, ...')
    ap.add_argument('--worlds', default=','.join(WORLDS),
                    help=f'comma-separated, of {",".join(WORLDS)}')
    ap.add_argument('--optimisers', default='', help='restrict to these (e.g. lspi,cmaes)')
    ap.add_argument('--settings', default='', help='restrict to these M values (e.g. 1,0.25)')
    ap.add_argument('--budget', type=int, default=0, help='queries per run (default per world)')
    ap.add_argument('--json', default='results/bench_continuous.json', help='output JSON')
    ap.add_argument('--processes', type=int, default=None, help='worker processes')
    ap.add_argument('--model-processes', type=int, default=0,
                    help="humanoid: the learner model's rollout processes (default: the cores "
                    'left per run, at least 1)')
    ap.add_argument('--model-budget', type=int, default=0,
                    help="humanoid: rollouts per optimise call (default: the plugin's)")
    ap.add_argument('--bicycle-features', default='quadratic',
                    help="the bicycle's features: quadratic (default) or bumps (the first set)")
    ap.add_argument('--set', action='append', default=[], metavar='KEY=VALUE',
                    help='override a learner parameter (PFConfig field), e.g. prior=sphere')
    args = ap.parse_args(argv)
    try:
        base = learner_config(args.set)
    except ValueError as exc:
        ap.error(str(exc))
    worlds = [w for w in args.worlds.split(',') if w]
    from pf_sim_bridge.bicycle import FEATURE_SETS
    if args.bicycle_features not in FEATURE_SETS:
        ap.error(f'--bicycle-features must be one of {sorted(FEATURE_SETS)}')
    if any(w not in WORLDS for w in worlds) or args.seeds < 1:
        ap.error(f'--worlds must name some of {WORLDS}; --seeds must be positive')
    if min(args.first_seed, args.budget, args.model_processes, args.model_budget) < 0:
        ap.error('--first-seed, --budget, --model-processes and --model-budget must not be '
                 'negative (0: the default)')
    wanted_opt = {o for o in args.optimisers.split(',') if o}
    try:
        wanted_m = {float(m) for m in args.settings.split(',') if m}
    except ValueError:
        wanted_m = None
    if wanted_m is None or min(wanted_m, default=1.0) <= 0:
        ap.error(f'--settings must be positive competences separated by commas, '
                 f'got {args.settings!r}')
    rows_spec = []
    for w in worlds:
        _, optimisers, budget = _world(w)
        for opt in optimisers:
            if wanted_opt and opt not in wanted_opt:
                continue
            for s in settings(base):
                if wanted_m and s.user_competence not in wanted_m:
                    continue
                rows_spec.append((w, opt, s, args.budget or budget))
    runs_at_once = args.processes or os.cpu_count() or 1
    model_processes = args.model_processes or max(1, (os.cpu_count() or 1) // runs_at_once)
    jobs = [(w, o, s, seed, b, model_processes, args.bicycle_features, args.model_budget)
            for w, o, s, b in rows_spec
            for seed in range(args.first_seed, args.first_seed + args.seeds)]
    start = time.time()
    runs, complete = run_jobs(_one, jobs, 'continuous', args.processes)
    rows = []
    for w, o, s, b in rows_spec:
        mine = [r for r in runs if (r['world'], r['optimiser'], r['setting']) == (w, o, s.name)]
        if not mine:
            continue
        row = summarise(w, s, mine, b, w, complete)
        row.update(optimiser=o, setting=f'{o} {s.name}')
        for key in ('rollouts_run', 'rollouts_saved_by_archive', 'rollouts_dropped'):
            values = [r['counters'].get(key, 0) for r in mine]
            row[key] = float(np.mean(values))
        row['learner_rollouts_total'] = int(sum(r['counters'].get('rollouts_run', 0)
                                                for r in mine))
        rows.append(row)
    print_table(rows, extra=('p90_queries_to_success', 'rollouts_run',
                             'rollouts_saved_by_archive'))
    write_json(args.json, rows, command='scripts/bench_continuous.sh', seeds=args.seeds,
               first_seed=args.first_seed, overrides=args.set,
               bicycle_features=args.bicycle_features, model_budget=args.model_budget,
               wall_time_s=time.time() - start,
               note='rollouts_* are means per run (learner side); latency is per query',
               complete=complete)
    print(f'\nwrote {args.json} in {time.time() - start:.0f} s')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
