"""Pool benchmark rows over several JSON files (e.g. seed halves) into one row each.

The rows of the same (world, setting, targets) in every file are pooled over their runs, with
the median, p90 and success rate of queries to success and their 95% intervals
(pf_sim_bridge.confidence). What the README's "pooled over the 84 seeds" figures are:

    scripts/pool_rows.sh results/corner_0.json results/corner_42.json [--json PATH]

A seed in two files would count twice, so rows of two files that share a seed are refused.
"""
import argparse
import json
import sys
from typing import Any, Dict, List, Sequence

from pf_sim_bridge.benchmark import print_table, write_json
from pf_sim_bridge.confidence import success_figures

KEY = ('world', 'setting', 'targets')


def load_rows(path: str) -> List[Dict[str, Any]]:
    """Return the rows of a benchmark JSON that list their runs; ValueError naming the file."""
    try:
        with open(path, encoding='utf-8') as fh:
            rows = json.load(fh)['rows']
    except (OSError, ValueError, KeyError, TypeError) as exc:
        raise ValueError(f'{path}: not a benchmark JSON ({exc})') from None
    usable = [r for r in rows if isinstance(r, dict)
              and {'queries_to_success', 'run_seeds', 'budget', *KEY} <= set(r)]
    if not usable:
        raise ValueError(f'{path}: no row lists its runs (queries_to_success, run_seeds)')
    return usable


def pool(sources: Sequence[Sequence[Dict[str, Any]]]) -> List[Dict[str, Any]]:
    """Pool rows of equal (world, setting, targets) across sources, in first-seen order."""
    groups: Dict[tuple, List[Dict[str, Any]]] = {}
    for rows in sources:
        for row in rows:
            groups.setdefault(tuple(row[k] for k in KEY), []).append(row)
    pooled = []
    for key, rows in groups.items():
        budgets = {int(r['budget']) for r in rows}
        if len(budgets) > 1:
            raise ValueError(f'{key}: rows with different budgets {sorted(budgets)}')
        seen: set = set()
        for row in rows:  # (a row over every target lists each seed once per target)
            if seen & set(row['run_seeds']):
                raise ValueError(f'{key}: a seed appears in more than one file; pooling would '
                                 'count its runs twice')
            seen |= set(row['run_seeds'])
        seeds = [s for r in rows for s in r['run_seeds']]
        budget = budgets.pop()
        queries = [q for r in rows for q in r['queries_to_success']]
        pooled.append({**dict(zip(KEY, key)), 'seeds': len(seeds), 'first_seed': min(seeds),
                       'budget': budget, **success_figures(queries, budget),
                       'queries_to_success': queries,
                       'run_seeds': seeds, 'pooled_rows': len(rows)})
    return pooled


def main(argv: Sequence[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('files', nargs='+', help='benchmark JSON files to pool')
    parser.add_argument('--json', default='', help='also write the pooled rows here')
    args = parser.parse_args(argv)
    try:
        rows = pool([load_rows(path) for path in args.files])
    except ValueError as exc:
        print(f'pool_rows: {exc}', file=sys.stderr)
        return 2
    print_table(rows)
    if args.json:
        write_json(args.json, rows, sources=list(args.files))
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
