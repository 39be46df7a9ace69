"""Probe the runs stuck short of success: which answers would lift them.

Runs the default learner on a gridworld target family, or on a posture lattice replayed from
its reference model (--world lattice13|lattice20, the learner of the task's parameter file, as
bench_humanoid --replay), M_E = M_A = .25 unless --set. Every run that ends short of success
goes on from its final belief in two ways, each for --answers more answers of the same scripted
user: ``pairs`` compares a fresh run of the true optimum with a fresh run of the current
recommendation (what a learner that knew which pair to ask about could get); ``vs_best``
compares a fresh run of the optimum with the stored best demonstration (the PF protocol's
"better than the best so far?", the best replaced on "new"). Reports after how many answers
each probe's recommendation reaches success and stays there (docs/learner_experiments.md,
"Where the plateau comes from"). For each stuck run it also measures how weak the evidence
between its recommendation and the optimum is: over --duel-runs pairs of fresh runs of the two,
the probability ``duel_p@M`` that a user of competence M prefers the optimum's run,
``duel_answers@M``, the answers a one-sided 95% test needs to tell that from a coin flip, and
``optimum_beats_best``, how often a run of the optimum beats the stored best (how lucky it
was). Prints a table and writes JSON (--json).
"""
import argparse
import copy
import os
import sys
import time
from typing import Any, Dict, List, Optional

import numpy as np

from pf_ros.noise import preference_probability, ScriptedUser
from pf_sim_bridge.benchmark import learner_config, print_table, run_jobs, write_json
from pf_sim_bridge.confidence import success_figures
from pf_sim_bridge.experiment import normalised_scale, queries_to_success, run_scripted_session
from pf_sim_bridge.gridworld import GridWorld, TARGET_FAMILIES
from pf_sim_bridge.humanoid.lattice import PostureLattice
from pf_sim_bridge.humanoid.lattice_spec import build_lattice
from pf_sim_bridge.humanoid.replay import ReplayLattice

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_humanoid import reference_model, ROOT, task_config  # noqa: E402, I100

PROBES = ('pairs', 'vs_best')

#: Worlds the probe runs, with their query budgets (those of the benchmarks).
WORLDS = {'gridworld': 60, 'lattice13': 30, 'lattice20': 50}

#: One-sided 95% normal quantile, for the answers a test against a coin flip needs.
Z_95 = 1.645


def probe(world: Any, loop: Any, kind: str, answers: int, competence: float,
          seed: int) -> List[float]:
    """Go on from the learner's belief for `answers` answers; return the normalised scores."""
    rng = np.random.default_rng([seed, 4242])
    user = ScriptedUser(competence, rng)
    normalised = normalised_scale(world)
    optimum = world.optimal_policy()
    best = loop.archive.demos[loop.best_policy_id]
    best_y, best_u = best.features, world.true_utility(best.features)
    scores = []
    for _ in range(answers):
        new = world.run(optimum, rng)
        if kind == 'pairs':
            other = world.run(loop.recommend(), rng)
            best_y, best_u = other.y, other.utility
        won = user.prefers_new(new.utility, best_u)
        loop.posterior.observe(new.y - best_y if won else best_y - new.y)
        if won and kind == 'vs_best':
            best_y, best_u = new.y, new.utility
        scores.append(normalised(loop.recommend()))
    return scores


def duel(world: Any, policy: Any, competences: List[float], runs: int,
         seed: int, best_utility: Optional[float] = None) -> Dict[str, Optional[float]]:
    """
    How often a user prefers a run of the optimum to a run of `policy`, and what that costs.

    For each competence M: ``duel_p@M``, the mean preference probability over `runs` pairs of
    fresh runs; ``duel_answers@M``, the answers Z_95^2 p (1 - p) / (p - 1/2)^2 a one-sided 95%
    test needs to tell p from a coin flip (at least 1; None when p <= 1/2). With best_utility
    (the stored best demonstration's), ``optimum_beats_best``: the share of the optimum's runs
    whose true utility is above it (how lucky the best so far was).
    """
    rng = np.random.default_rng([seed, 4343])
    optimum = world.optimal_policy()
    pairs = np.array([(world.run(optimum, rng).utility, world.run(policy, rng).utility)
                      for _ in range(runs)])
    gaps = pairs[:, 0] - pairs[:, 1]
    out: Dict[str, Optional[float]] = {}
    if best_utility is not None:
        out['optimum_beats_best'] = round(float(np.mean(pairs[:, 0] > best_utility)), 3)
    for m in competences:
        p = float(np.mean(preference_probability(gaps, m)))
        out[f'duel_p@{m:g}'] = round(p, 3)
        out[f'duel_answers@{m:g}'] = (max(1, round(Z_95 ** 2 * p * (1 - p) / (p - 0.5) ** 2))
                                      if p > 0.5 else None)
    return out


def lattice_size(world: str) -> int:
    """Return the number of postures of a lattice world's name ('lattice13' -> 13)."""
    return int(world[len('lattice'):])


def make_world(job: Dict[str, Any]) -> Any:
    """Return the job's world: a gridworld of its target family, or a replayed lattice."""
    if job['world'] == 'gridworld':
        return GridWorld.for_seed(job['target'], job['seed'])
    lattice = PostureLattice(lattice_size(job['world']), target=job['target'])
    lattice.set_reference_model(np.asarray(job['reference']))
    return ReplayLattice(lattice)


def one_seed(job: Dict[str, Any]) -> Dict[str, Any]:
    seed, competence, answers = job['seed'], job['competence'], job['answers']
    world = make_world(job)
    result = run_scripted_session(world, competence, job['config'], job['budget'], seed,
                                  keep_loop=True)
    record: Dict[str, Any] = {'seed': seed, 'target': getattr(world, 'target_name', job['target']),
                              'queries_to_success': result.queries_to_success,
                              'final': result.normalised[-1]}
    if result.queries_to_success is None:
        for kind in PROBES:
            scores = probe(world, copy.deepcopy(result.loop), kind, answers, competence, seed)
            record[kind] = queries_to_success(scores)
            record[f'{kind}_final'] = scores[-1]
        loop = result.loop
        best_u = world.true_utility(loop.archive.features(loop.best_policy_id))
        record.update(duel(world, loop.recommend(), job['duel_competences'], job['duel_runs'],
                           seed, best_u))
    close = getattr(world, 'close', None)
    if close is not None:
        close()
    return record


def lattice_targets(world: str, targets: str) -> List[str]:
    """Return the postures a lattice probe takes as targets ('all': all but the start)."""
    spec = build_lattice(lattice_size(world))
    names = [n for i, n in enumerate(spec.names) if i != spec.start]
    if targets == 'all':
        return names
    if targets not in names:
        raise ValueError(f'--targets must be all or a posture of the lattice: {", ".join(names)}')
    return [targets]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--world', default='gridworld', choices=sorted(WORLDS))
    parser.add_argument('--targets', default=None,
                        help=f'gridworld: {" or ".join(TARGET_FAMILIES)} (default corner); '
                             "lattice: a posture or 'all' (default right_hand_up)")
    parser.add_argument('--seeds', type=int, default=42, help='runs (default 42)')
    parser.add_argument('--first-seed', type=int, default=0, help='seeds are first-seed, ...')
    parser.add_argument('--budget', type=int, default=None,
                        help=f'queries per run (default {WORLDS})')
    parser.add_argument('--answers', type=int, default=30, help='answers per probe (default 30)')
    parser.add_argument('--user-competence', type=float, default=0.25, help='M_E')
    parser.add_argument('--duel-competences', default='0.25,0.5,1',
                        help='competences M of the duel columns (default 0.25,0.5,1)')
    parser.add_argument('--duel-runs', type=int, default=2000,
                        help='pairs of runs per duel measurement (default 2000)')
    parser.add_argument('--set', action='append', default=[], metavar='KEY=VALUE',
                        help='override a learner parameter (PFConfig field)')
    parser.add_argument('--processes', type=int, default=None, help='worker processes')
    parser.add_argument('--cache', default='results/humanoid_cache',
                        help="lattices: cache of reference models (bench_humanoid's)")
    parser.add_argument('--json', default='results/probe_plateau.json', help='output JSON')
    args = parser.parse_args()
    lattice = args.world != 'gridworld'
    args.targets = args.targets or ('right_hand_up' if lattice else 'corner')
    args.budget = WORLDS[args.world] if args.budget is None else args.budget
    if not lattice and args.targets not in TARGET_FAMILIES:
        parser.error(f'--targets must be one of {TARGET_FAMILIES} on the gridworld')
    if min(args.seeds, args.budget, args.answers, args.duel_runs) < 1 or args.first_seed < 0:
        parser.error('--seeds, --budget, --answers and --duel-runs must be positive')
    try:
        duel_competences = [float(m) for m in args.duel_competences.split(',')]
    except ValueError:
        duel_competences = []
    if not duel_competences or min(duel_competences) <= 0:
        parser.error(f'--duel-competences must be positive numbers separated by commas, '
                     f'got {args.duel_competences!r}')
    try:
        targets = lattice_targets(args.world, args.targets) if lattice else [args.targets]
        config = learner_config(args.set, task_config(os.path.join(
            ROOT, 'config', f'nao_{args.world}.yaml')) if lattice else None)
    except (OSError, ValueError) as exc:
        parser.error(str(exc))
    start = time.time()
    reference = None
    if lattice:
        world = PostureLattice(lattice_size(args.world))
        reference = reference_model(world, args.cache).tolist()
        world.close()
    jobs = [{'world': args.world, 'target': target, 'seed': s, 'reference': reference,
             'config': config, 'competence': args.user_competence, 'budget': args.budget,
             'answers': args.answers, 'duel_competences': duel_competences,
             'duel_runs': args.duel_runs}
            for s in range(args.first_seed, args.first_seed + args.seeds) for target in targets]
    records, complete = run_jobs(one_seed, jobs, f'probe {args.world} {args.targets}',
                                 args.processes, spawn=lattice)
    records.sort(key=lambda r: (r['target'], r['seed']))
    stuck = [r for r in records if r['queries_to_success'] is None]
    rows: List[Dict[str, Optional[Any]]] = [
        {'seed': r['seed'], 'target': r['target'], 'first_seed': args.first_seed,
         'targets': args.targets, 'final': round(r['final'], 3),
         **{k: r[k] for k in PROBES},
         **{f'{k}_final': round(r[f'{k}_final'], 3) for k in PROBES},
         **{k: v for k, v in r.items() if k.startswith(('duel_', 'optimum_'))}}
        for r in stuck]
    summary = {'world': args.world, 'targets': args.targets, 'first_seed': args.first_seed,
               'runs': len(records),
               **(success_figures([r['queries_to_success'] for r in records], args.budget)
                  if records else {}),
               'stuck': len(stuck),
               **{f'{k}_lifted': sum(r[k] is not None for r in stuck) for k in PROBES}}
    if rows:
        print_table(rows, extra=list(rows[0]))
    else:
        print('no run ended short of success')
    print(', '.join(f'{k} {v}' for k, v in summary.items()))
    write_json(args.json, rows, summary=summary, command='scripts/probe_plateau.sh',
               overrides=args.set, answers=args.answers, budget=args.budget,
               complete=complete, wall_time_s=time.time() - start)
    print(f'\nwrote {args.json} in {time.time() - start:.0f} s')


if __name__ == '__main__':
    main()
