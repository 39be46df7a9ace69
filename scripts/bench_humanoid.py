#!/usr/bin/env python3
"""Benchmark of the humanoid executor and of PF on the paper's Nao posture lattices.

(a) rollout throughput: the executor running demonstrations vs bare stepSimulation of the
    same model with the same motor settings, measured in this one run (ratio, target >= 0.8);
(b) queries to success with a scripted user on the 13- and 20-posture lattices, one session
    per seed, each seed drawing its own 1,000 random triplets in the simulator;
(c) learner latency per query (answer in -> next candidate out).

Prints a table and writes JSON rows {"world", "setting", "seeds", "median_queries_to_success",
"latency_median_s", "latency_p95_s", ..., "rollout_ratio", "sim_seconds_per_wall_second"}.
The evaluator's reference model of each lattice (for the normalised true value of the
learner's recommendation, never seen by the learner) is built once per lattice and cached in
--cache; with --cache, each seed's own triplets are cached too, so a re-run with other learner
settings reuses the same physics.
"""
import argparse
from dataclasses import replace
import os
import sys
import time
from typing import Any, Dict, List, Optional

import numpy as np
import pybullet as p

from pf_ros.learner_core import LearnerConfig
from pf_ros.loop import PAPER_CONFIG, PFConfig
from pf_ros.mdp import TabularOptimiser
from pf_sim_bridge.benchmark import learner_config, print_table, rows_of, run_jobs, run_record
from pf_sim_bridge.benchmark import session, Setting, write_json
from pf_sim_bridge.humanoid.lattice import PostureLattice
from pf_sim_bridge.humanoid.lattice_spec import build_lattice, SIZES as LATTICE_SIZES
from pf_sim_bridge.humanoid.replay import ReplayLattice
from pf_sim_bridge.humanoid.robot import Humanoid, posture


def reference_model(world: PostureLattice, cache: Optional[str]) -> np.ndarray:
    """Return the world's reference model, from the cache when present."""
    path = None
    if cache:
        os.makedirs(cache, exist_ok=True)
        path = os.path.join(cache, f'reference_{world.n_states}_{world.fingerprint()}.npy')
        if os.path.exists(path):
            return np.load(path)
    model = world.reference_model()
    if path:
        np.save(path, model)
    return model


ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def task_config(path: str) -> PFConfig:
    """Read the learner's configuration in a task's parameter file (what the node would run)."""
    return LearnerConfig.from_params_file(path).pf_config()


def _session(job: Dict[str, Any]) -> Dict[str, Any]:
    """One seed: own triplets (simulated, or this seed's cached ones), one scripted session."""
    world = PostureLattice(job['n_states'], target=job['target'])
    target = world.target_name
    world.set_reference_model(np.asarray(job['reference']))
    cache, seed = job['cache'], job['seed']
    if job['replay']:
        world, cache = ReplayLattice(world), ''  # moves from the reference model, no physics
    info: Dict[str, Any] = {'triplet_wall_s': 0.0, 'triplets_cached': False}

    def make_optimiser(w: PostureLattice, rng: np.random.Generator) -> TabularOptimiser:
        path = None
        if cache:
            path = os.path.join(cache, f'triplets_{w.n_states}_{w.fingerprint()}_seed{seed}.npy')
        if path and os.path.exists(path):
            triplets = np.load(path)
            info['triplets_cached'] = True
        else:
            t0 = time.perf_counter()
            triplets = w.random_triplets(job['n_triplets'], rng)
            info['triplet_wall_s'] = time.perf_counter() - t0
            if path:
                np.save(path, triplets)
        return TabularOptimiser.from_triplets(triplets, w.n_states, w.n_actions, w.features,
                                              w.start, w.gamma, w.horizon)

    setting = job['setting']
    t0 = time.perf_counter()
    result = session(world, setting, job['budget'], seed, make_optimiser=make_optimiser)
    wall = time.perf_counter() - t0
    world.close()
    return {**run_record(setting, seed, result, target), 'wall_s': wall, **info}


def throughput(seconds: float, rounds: int = 5) -> Dict[str, float]:
    """Executor demonstrations vs bare stepSimulation of the same model, same process.

    Interleaved: each round runs the executor for seconds/rounds, then bare stepSimulation
    for as many steps, so a change of machine load hits both sides alike; the ratio is the
    median over rounds.
    """
    world = PostureLattice(13)
    rng = np.random.default_rng(0)
    policy = world.intended_policy()
    world.run(policy, rng)  # warm-up
    robot: Humanoid = world.robot
    dt = robot.config.time_step
    exec_rates, bare_rates, runs, steps = [], [], 0, 0
    for _ in range(rounds):
        steps0, sim0, t0 = robot.steps, robot.sim_time, time.perf_counter()
        while time.perf_counter() - t0 < seconds / rounds:
            world.run(policy, rng)
            runs += 1
        n = robot.steps - steps0
        exec_rates.append((robot.sim_time - sim0) / (time.perf_counter() - t0))
        robot.place(posture())
        t0 = time.perf_counter()
        for _ in range(n):
            p.stepSimulation(physicsClientId=robot.client)
        bare_rates.append(n * dt / (time.perf_counter() - t0))
        steps += n
    world.close()
    ratios = np.array(exec_rates) / np.array(bare_rates)
    return {'executor_sim_s_per_wall_s': float(np.median(exec_rates)),
            'bare_sim_s_per_wall_s': float(np.median(bare_rates)),
            'rollout_ratio': float(np.median(ratios)),
            'rollout_ratio_rounds': ratios.tolist(),
            'steps': steps, 'demonstrations': runs}


def main(argv: Optional[List[str]] = None) -> int:
    """Run the benchmark; print the table; write the JSON."""
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--seeds', type=int, default=21, help='seeds per target (default 21)')
    ap.add_argument('--first-seed', type=int, default=0, help='seeds are first-seed, ...')
    ap.add_argument('--replay', action='store_true',
                    help="draw triplets and demonstrations from each lattice's reference model "
                         'instead of the physics (fast; not the benchmark of record)')
    ap.add_argument('--json', default='results/bench_humanoid.json',
                    help='where the rows are written (default results/bench_humanoid.json)')
    ap.add_argument('--sizes', type=int, nargs='+', default=[13, 20],
                    help='lattices to run: 13 and/or 20 postures (default both)')
    ap.add_argument('--targets', '--target', dest='targets', default='right_hand_up',
                    help="the lattice posture the hidden utility peaks at, or 'all': every "
                         'posture but the start in turn (each row pools them; rows per '
                         'posture follow)')
    ap.add_argument('--user-competence', type=float, default=0.25, help='M_E')
    ap.add_argument('--learner-competence', type=float, default=None,
                    help='M_A (default: = M_E); <= 0: the learner estimates it')
    ap.add_argument('--with-paper', action='store_true',
                    help="also run the paper's set-up (uniform prior, 10 restarts)")
    ap.add_argument('--with-default', action='store_true',
                    help="also run the suite-wide defaults (PFConfig) instead of the task's file")
    ap.add_argument('--oracle', action='store_true',
                    help='a bound, not a learner: the learner believes exactly that the target '
                         'is one of the postures (Posterior.over PostureLattice.target_family)')
    ap.add_argument('--params-dir', default=os.path.join(ROOT, 'config'),
                    help='folder of the task parameter files nao_lattice{13,20}.yaml, whose '
                         'learner section configures the learner')
    ap.add_argument('--budget13', type=int, default=30,
                    help='queries per session on 13 postures (default 30)')
    ap.add_argument('--budget20', type=int, default=50,
                    help='queries per session on 20 postures (default 50)')
    ap.add_argument('--n-triplets', type=int, default=1000,
                    help="random (s, a, s') triplets of the learner's model (default 1000)")
    ap.add_argument('--workers', type=int, default=min(2, os.cpu_count() or 1),
                    help='sessions run at once (default: up to 2)')
    ap.add_argument('--cache', default='results/humanoid_cache',
                    help='cache of reference models and per-seed triplets ("" = none)')
    ap.add_argument('--throughput-seconds', type=float, default=5.0,
                    help='seconds of the simulator throughput measurement (default 5)')
    ap.add_argument('--set', action='append', default=[], metavar='KEY=VALUE',
                    help='override a learner parameter (PFConfig field), e.g. restarts=5')
    args = ap.parse_args(argv)
    if min(args.seeds, args.budget13, args.budget20, args.n_triplets, args.workers) < 1 \
            or args.first_seed < 0 or args.user_competence <= 0 \
            or args.throughput_seconds <= 0:
        ap.error('--seeds, --budget13, --budget20, --n-triplets, --workers, '
                 '--user-competence and --throughput-seconds must be positive, '
                 '--first-seed non-negative')
    unknown = sorted(set(args.sizes) - set(LATTICE_SIZES))
    if unknown:
        ap.error(f'--sizes: no lattice of {unknown[0]} postures; known: '
                 f'{", ".join(map(str, sorted(LATTICE_SIZES)))}')
    postures = {}  # size -> every posture but the start: the targets `all` takes in turn
    for size in args.sizes:
        spec = build_lattice(size)
        postures[size] = [n for i, n in enumerate(spec.names) if i != spec.start]
        if args.targets != 'all' and args.targets not in postures[size]:
            ap.error(f'--targets must be all or a posture of the {size}-posture lattice: '
                     f'{", ".join(postures[size])}')
    try:
        bases = {size: learner_config(args.set, task_config(
            os.path.join(args.params_dir, f'nao_lattice{size}.yaml'))) for size in args.sizes}
        default = learner_config(args.set)
    except (OSError, ValueError) as exc:
        ap.error(str(exc))
    m_a = args.user_competence if args.learner_competence is None else args.learner_competence
    m_a_cfg = None if m_a <= 0 else m_a

    tp = throughput(args.throughput_seconds)
    print(f"(a) throughput: executor {tp['executor_sim_s_per_wall_s']:.1f} sim s/wall s, bare "
          f"stepSimulation {tp['bare_sim_s_per_wall_s']:.1f}, ratio {tp['rollout_ratio']:.3f} "
          f"({tp['demonstrations']} demonstrations, {tp['steps']} steps)", flush=True)
    rows = []
    for size in args.sizes:
        t0 = time.perf_counter()
        world = PostureLattice(size)
        reference = reference_model(world, args.cache)
        world.close()
        ref_wall = time.perf_counter() - t0
        budget = args.budget13 if size == 13 else args.budget20
        name = f'M_E={args.user_competence:g} M_A={"learned" if m_a_cfg is None else m_a_cfg}'
        settings = [Setting(name, args.user_competence,
                            replace(bases[size], competence=m_a_cfg))]
        if args.with_default:
            settings.append(Setting(name + ' suite defaults', args.user_competence,
                                    replace(default, competence=m_a_cfg)))
        if args.with_paper:
            settings.append(Setting(name + ' paper set-up', args.user_competence,
                                    replace(PAPER_CONFIG, competence=m_a_cfg)))
        if args.oracle:
            settings = [s.told_the_family() for s in settings]
        targets = postures[size] if args.targets == 'all' else [args.targets]
        for setting in settings:
            rows.extend(_rows(args, size, setting, budget, targets, reference, ref_wall, tp))
            if any(r.get('partial') for r in rows):
                break  # interrupted: the rows of the runs that finished, nothing more
        if any(r.get('partial') for r in rows):
            break
    print()
    print_table(rows, extra=('rollout_ratio', 'sim_seconds_per_wall_second'))
    if args.json:
        write_json(args.json, rows, throughput=tp, command='scripts/bench_humanoid.sh',
                   overrides=args.set, oracle=args.oracle)
        print(f'wrote {args.json}')
    return 0


def _rows(args: argparse.Namespace, size: int, setting: Setting, budget: int,
          targets: List[str], reference: np.ndarray, ref_wall: float,
          tp: Dict[str, Any]) -> List[Dict[str, Any]]:
    """Return the rows of one setting on one lattice: all targets pooled, then one per target."""
    jobs = [{'n_states': size, 'target': target, 'reference': reference.tolist(),
             'cache': args.cache, 'seed': seed, 'n_triplets': args.n_triplets,
             'budget': budget, 'setting': setting, 'replay': args.replay}
            for seed in range(args.first_seed, args.first_seed + args.seeds)
            for target in targets]
    t0 = time.perf_counter()
    results, complete = run_jobs(_session, jobs, f'lattice{size} {setting.name}', args.workers,
                                 spawn=True)
    rows = rows_of(f'nao_lattice{size}', [setting], results, budget, args.targets, complete)
    for row in rows:
        row.update({
            'replay': args.replay,
            'triplet_wall_s_median': float(np.median([r['triplet_wall_s'] for r in results])),
            'triplets_cached': any(r['triplets_cached'] for r in results),
            'reference_wall_s': ref_wall, 'wall_s': time.perf_counter() - t0,
            'rollout_ratio': tp['rollout_ratio'],
            'sim_seconds_per_wall_second': tp['executor_sim_s_per_wall_s'],
            'bare_sim_seconds_per_wall_second': tp['bare_sim_s_per_wall_s'],
        })
    return rows


if __name__ == '__main__':
    sys.exit(main())
