"""Benchmark: PF on the paper's gridworld over the (M_E, M_A) grid, 21 seeds each.

Prints a table, writes JSON (--json) and PNG plots like the paper's Fig. 2(b) and 2(c).
"""
import argparse
import os
import time

from pf_sim_bridge.benchmark import learner_config, paper_settings, plot_curves, print_table
from pf_sim_bridge.benchmark import run_rows, write_json
from pf_sim_bridge.gridworld import GridWorld


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--seeds', type=int, default=21, help='runs per setting (default 21)')
    parser.add_argument('--budget', type=int, default=60, help='queries per run (default 60)')
    parser.add_argument('--json', default='results/bench_gridworld.json', help='output JSON')
    parser.add_argument('--plots', default=None,
                        help='PNG path prefix (default: beside the JSON)')
    parser.add_argument('--processes', type=int, default=None, help='worker processes')
    parser.add_argument('--set', action='append', default=[], metavar='KEY=VALUE',
                        help='override a learner parameter (PFConfig field), e.g. restarts=5')
    args = parser.parse_args()
    if args.seeds < 1 or args.budget < 1:
        parser.error('--seeds and --budget must be positive')
    try:
        base = learner_config(args.set)
    except ValueError as exc:
        parser.error(str(exc))
    start = time.time()
    rows = run_rows('gridworld', GridWorld, paper_settings(base), args.seeds, args.budget,
                    args.processes)
    print_table(rows)
    prefix = args.plots or os.path.splitext(args.json)[0]
    plots = plot_curves(rows, prefix)
    write_json(args.json, rows, command='scripts/bench_gridworld.sh', seeds=args.seeds,
               overrides=args.set,
               budget=args.budget, wall_time_s=time.time() - start, plots=plots)
    print(f'\nwrote {args.json} and {", ".join(plots)} in {time.time() - start:.0f} s')


if __name__ == '__main__':
    main()
