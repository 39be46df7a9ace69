"""Benchmark: PF on the paper's gridworld over the (M_E, M_A) grid.

Prints a table, writes JSON (--json) and PNG plots like the paper's Fig. 2(b) and 2(c).
--targets corner is the paper's task; random draws each seed's hidden utility from the
families of gridworld.target_weights (a 2x2 block, a single state, three states of equal
value, a dense random w, in turn). Each setting's first row pools its seeds' targets; rows
per target kind follow.
"""
import argparse
from functools import partial
import os
import time

from pf_sim_bridge.benchmark import learner_config, paper_settings, plot_curves, print_table
from pf_sim_bridge.benchmark import run_rows, write_json
from pf_sim_bridge.gridworld import GridWorld, TARGET_FAMILIES


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--seeds', type=int, default=21, help='runs per setting (default 21)')
    parser.add_argument('--first-seed', type=int, default=0, help='seeds are first-seed, ...')
    parser.add_argument('--targets', default='corner', choices=TARGET_FAMILIES,
                        help="hidden utilities: the paper's corner block, or random families")
    parser.add_argument('--budget', type=int, default=60, help='queries per run (default 60)')
    parser.add_argument('--json', default='results/bench_gridworld.json', help='output JSON')
    parser.add_argument('--plots', default=None,
                        help='PNG path prefix (default: beside the JSON)')
    parser.add_argument('--processes', type=int, default=None, help='worker processes')
    parser.add_argument('--only', default='',
                        help='comma-separated setting names to run (default: all)')
    parser.add_argument('--oracle', action='store_true',
                        help="a bound, not a learner: the learner's prior is the law random "
                             'targets are drawn from, a quarter each on the blocks, the single '
                             'states, the triples (gridworld.target_family) and the sphere '
                             '(dense targets; Posterior.over with sphere_share)')
    parser.add_argument('--ties', action='store_true',
                        help="a user who says 'tie' between runs of equal utility, where the "
                             "paper's flips a coin (settings named '... user says tie')")
    parser.add_argument('--set', action='append', default=[], metavar='KEY=VALUE',
                        help='override a learner parameter (PFConfig field), e.g. restarts=5')
    args = parser.parse_args()
    if args.seeds < 1 or args.budget < 1 or args.first_seed < 0:
        parser.error('--seeds and --budget must be positive, --first-seed non-negative')
    try:
        base = learner_config(args.set)
    except ValueError as exc:
        parser.error(str(exc))
    settings = paper_settings(base)
    if args.only:
        wanted = {name.strip() for name in args.only.split(',')}
        settings = [s for s in settings if s.name in wanted]
        if not settings:
            parser.error(f'--only matches no setting; known: '
                         f'{", ".join(s.name for s in paper_settings(base))}')
    if args.oracle:
        settings = [s.told_the_family() for s in settings]
    if args.ties:
        settings = [s.saying_ties() for s in settings]
    start = time.time()
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    rows, complete = run_rows('gridworld', partial(GridWorld.for_seed, args.targets), settings,
                              seeds, args.budget, args.processes, targets=args.targets)
    print_table(rows)
    prefix = args.plots or os.path.splitext(args.json)[0]
    pooled = [r for r in rows if r['targets'] == args.targets]
    plots = plot_curves(pooled, prefix) if pooled else []
    write_json(args.json, rows, command='scripts/bench_gridworld.sh', seeds=args.seeds,
               first_seed=args.first_seed, targets=args.targets, overrides=args.set,
               oracle=args.oracle, ties=args.ties,
               budget=args.budget, wall_time_s=time.time() - start, plots=plots,
               complete=complete)
    print(f'\nwrote {args.json} and {", ".join(plots)} in {time.time() - start:.0f} s'
          + ('' if complete else ' (partial: interrupted)'))


if __name__ == '__main__':
    main()
