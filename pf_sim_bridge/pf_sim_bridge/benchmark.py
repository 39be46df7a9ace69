"""
Benchmark plumbing shared by the world benchmarks: settings x seeds, table, JSON, plots.

A row is one (world, setting) over many seeds of run_scripted_session, pooling the seeds'
targets (rows per target may follow). Runs go to a process pool (one process per core) and
are counted as they finish on a progress bar; a world is built in each worker from a
picklable factory of the seed. An interrupt keeps the runs that finished (a partial table).
"""
from dataclasses import dataclass, fields, replace
import json
import multiprocessing as mp
import os
import sys
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np
import yaml

from pf_ros.loop import PAPER_CONFIG, PFConfig
from pf_sim_bridge.confidence import success_figures
from pf_sim_bridge.experiment import (run_scripted_session, SessionResult, SUCCESS_DEFINITION,
                                      tabular_optimiser)
from pf_sim_bridge.progress import progress

#: Query counts at which the true utility of the recommendation is reported.
CHECKPOINTS = (10, 20, 30, 60)


@dataclass(frozen=True)
class Setting:
    """
    A user competence M_E and the learner's configuration (its M_A, or learned).

    oracle: the learner's belief is the exact posterior under the law the world's targets are
    drawn from (world.target_family(), and the sphere for the share it leaves out,
    world.family_sphere_share) instead of config's prior: a bound on what any prior could give.
    user_ties: the scripted user says 'tie' between runs of equal utility, where the paper's
    flips a coin (ScriptedUser.says_ties).
    """

    name: str
    user_competence: float
    config: PFConfig
    oracle: bool = False
    user_ties: bool = False

    def told_the_family(self) -> 'Setting':
        """Return this setting with the oracle's belief (its name says so)."""
        return replace(self, name=self.name + ' oracle prior', oracle=True)

    def saying_ties(self) -> 'Setting':
        """Return this setting with a user who says 'tie' (its name says so)."""
        return replace(self, name=self.name + ' user says tie', user_ties=True)


def session(world: Any, setting: Setting, budget: int, seed: int,
            **kwargs: Any) -> SessionResult:
    """Run one scripted session of a setting on a world (run_scripted_session's kwargs)."""
    support = None
    if setting.oracle:
        support = (*world.target_family(), getattr(world, 'family_sphere_share', 0.0))
    return run_scripted_session(world, setting.user_competence, setting.config, budget, seed,
                                support=support, user_ties=setting.user_ties, **kwargs)


def learner_config(assignments: Sequence[str], base: Optional[PFConfig] = None) -> PFConfig:
    """
    Return a PFConfig with KEY=VALUE overrides (VALUE in YAML, e.g. smoothness=[0, 4]) applied.

    Raises ValueError naming the bad assignment.
    """
    config = base or PFConfig()
    names = {f.name for f in fields(PFConfig)}
    for item in assignments:
        key, sep, text = item.partition('=')
        if not sep or key not in names:
            raise ValueError(f'{item!r}: expected KEY=VALUE with KEY one of {sorted(names)}')
        try:
            value = yaml.safe_load(text)
        except yaml.YAMLError as exc:
            raise ValueError(f'{item!r}: value is not YAML ({exc})') from None
        config = replace(config, **{key: tuple(value) if isinstance(value, list) else value})
    return config


def paper_settings(base: Optional[PFConfig] = None) -> List[Setting]:
    """Return the paper's (M_E, M_A) grid, M_A learned online, and the paper's own set-up."""
    base = base or PFConfig()
    pairs = [(.25, .25), (.25, .5), (.25, 1.0), (.5, .5), (.5, 1.0), (1.0, 1.0)]
    settings = [Setting(f'M_E={me:g} M_A={ma:g}', me, replace(base, competence=ma))
                for me, ma in pairs]
    settings.extend(Setting(f'M_E={me:g} M_A=learned', me, replace(base, competence=None))
                    for me in (.25, .5, 1.0))
    settings.append(Setting('M_E=0.25 M_A=0.25 paper set-up', .25,
                            replace(PAPER_CONFIG, competence=.25)))
    return settings


def run_record(setting: Setting, seed: int, result: SessionResult,
               target: str = '') -> Dict[str, Any]:
    """Return what summarise() needs of one run, as plain data (crosses process boundaries)."""
    return {'setting': setting.name, 'seed': seed, 'target': target,
            'normalised': result.normalised, 'latencies': result.latencies,
            'user_errors': result.user_errors, 'queries_to_success': result.queries_to_success,
            'error_rate': result.error_rate, 'competence': result.competence_estimates}


def _one_run(job: tuple) -> Dict[str, Any]:
    make_world, setting, seed, budget, make_optimiser = job
    world = make_world(seed)
    result = session(world, setting, budget, seed, make_optimiser=make_optimiser)
    record = run_record(setting, seed, result, str(getattr(world, 'target_name', '')))
    close = getattr(world, 'close', None)
    if close is not None:
        close()
    return record


def run_jobs(worker: Callable[[Any], Dict[str, Any]], jobs: Sequence[Any], desc: str,
             processes: Optional[int] = None,
             spawn: bool = False) -> Tuple[List[Dict[str, Any]], bool]:
    """
    Run jobs on a process pool as they finish, with a progress bar.

    Returns (records, complete); an interrupt (Ctrl-C) stops the pool and returns what has
    finished, so a partial table survives. spawn: fresh worker processes (for simulators
    that must not be forked).
    """
    processes = processes or min(os.cpu_count() or 1, len(jobs))
    records: List[Dict[str, Any]] = []
    bar = progress(len(jobs), desc, report=True)
    context = mp.get_context('spawn' if spawn else 'fork')
    pool = context.Pool(processes) if processes > 1 else None
    try:
        results = (pool.imap_unordered(worker, jobs, chunksize=1) if pool is not None
                   else map(worker, jobs))
        for record in results:
            records.append(record)
            bar.update(1)
        return records, True
    except KeyboardInterrupt:
        print(f'\ninterrupted: {len(records)} of {len(jobs)} runs finished', file=sys.stderr)
        return records, False
    finally:
        bar.close()
        if pool is not None:
            pool.terminate()
            pool.join()


def run_rows(world_name: str, make_world: Callable[[int], Any], settings: Sequence[Setting],
             seeds: Sequence[int], budget: int, processes: Optional[int] = None,
             make_optimiser: Callable = tabular_optimiser, targets: str = '',
             ) -> Tuple[List[Dict[str, Any]], bool]:
    """
    Run every setting on every seed (make_world(seed) gives that seed's world) and summarise.

    Per setting one row pooling all targets, then one row per target when there are several.
    Returns (rows, complete).
    """
    jobs = [(make_world, s, seed, budget, make_optimiser) for s in settings for seed in seeds]
    runs, complete = run_jobs(_one_run, jobs, world_name, processes)
    return rows_of(world_name, settings, runs, budget, targets, complete), complete


def rows_of(world_name: str, settings: Sequence[Setting], runs: List[Dict[str, Any]],
            budget: int, targets: str, complete: bool = True) -> List[Dict[str, Any]]:
    """Rows of finished runs: each setting pooled over its targets, then per target."""
    rows = []
    for s in settings:
        mine = sorted((r for r in runs if r['setting'] == s.name), key=lambda r: r['seed'])
        if not mine:
            continue
        rows.append(summarise(world_name, s, mine, budget, targets, complete))
        labels = sorted({r['target'] for r in mine})
        if len(labels) > 1:
            rows.extend(summarise(world_name, s, [r for r in mine if r['target'] == t], budget,
                                  t, complete) for t in labels)
    return rows


def summarise(world_name: str, setting: Setting, runs: List[Dict[str, Any]],
              budget: int, targets: str = '', complete: bool = True) -> Dict[str, Any]:
    """One JSON row from the runs of one setting; failures to succeed count as budget + 1."""
    curves = np.array([r['normalised'] for r in runs])
    errors = np.array([r['user_errors'] for r in runs], dtype=float)
    lat = np.concatenate([r['latencies'] for r in runs])
    row = {
        'world': world_name, 'setting': setting.name, 'targets': targets,
        'seeds': len({r['seed'] for r in runs}), 'runs': len(runs),  # a seed per target
        'first_seed': int(min(r['seed'] for r in runs)),
        'user_competence': setting.user_competence,
        'learner_competence': setting.config.competence,
        'prior': setting.config.prior, 'smoothness': list(setting.config.smoothness),
        'restarts': setting.config.restarts,
        'budget': budget,
        **success_figures([r['queries_to_success'] for r in runs], budget),
        'queries_to_success': [r['queries_to_success'] for r in runs],
        'run_seeds': [r['seed'] for r in runs],
        'user_error_rate': float(errors.mean()),
        'latency_median_s': float(np.median(lat)),
        'latency_p95_s': float(np.percentile(lat, 95)),
        'utility_curve': curves.mean(axis=0).tolist(),
        'error_curve': errors.mean(axis=0).tolist(),
        'final_competence_estimate': float(np.mean([r['competence'][-1] for r in runs])),
    }
    if not complete:
        row['partial'] = True
    for q in CHECKPOINTS:
        if q <= budget:
            row[f'utility_after_{q}'] = float(curves[:, q - 1].mean())
    return row


def print_table(rows: List[Dict[str, Any]], extra: Sequence[str] = ()) -> str:
    """Format the rows as an aligned text table, with the definition of queries to success."""
    cols = (['world', 'setting', 'targets', 'seeds', 'median_queries_to_success',
             'median_queries_to_success_ci95', 'p90_queries_to_success', 'success_rate',
             'success_rate_ci95']
            + [f'utility_after_{q}' for q in CHECKPOINTS]
            + ['user_error_rate', 'latency_median_s', 'latency_p95_s'] + list(extra))
    cols = [c for i, c in enumerate(cols) if c not in cols[:i] and any(c in r for r in rows)]
    short = {'median_queries_to_success': 'median_qts', 'success_rate': 'success',
             'median_queries_to_success_ci95': 'median_ci95', 'success_rate_ci95': 'success_ci95',
             'p90_queries_to_success': 'p90_qts',
             'user_error_rate': 'user_err', 'latency_median_s': 'lat_med_s',
             'latency_p95_s': 'lat_p95_s'}
    head = [short.get(c, c.replace('utility_after_', 'U@')) for c in cols]

    def fmt(v: Any) -> str:
        if isinstance(v, (list, tuple)) and len(v) == 2:  # an interval
            return '-'.join(f'{x:.3g}' for x in v)
        return f'{v:.3f}' if isinstance(v, float) else str(v)

    table = [head] + [[fmt(r.get(c, '')) for c in cols] for r in rows]
    widths = [max(len(line[i]) for line in table) for i in range(len(cols))]
    lines = ['  '.join(cell.ljust(w) for cell, w in zip(line, widths)) for line in table]
    text = '\n'.join(lines) + '\n\n' + SUCCESS_DEFINITION + (
        '; runs that never succeed count as budget + 1. U@q: mean normalised true utility of'
        ' the recommended policy after q queries.')
    print(text)
    return text


def write_json(path: str, rows: List[Dict[str, Any]], **meta: Any) -> None:
    """Write {"rows": [...], ...meta} to path (folders created)."""
    os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
    with open(path, 'w') as f:
        json.dump({'rows': rows, 'success_definition': SUCCESS_DEFINITION, **meta}, f, indent=1)


def print_figures(result: Dict[str, Any], path: str = '') -> None:
    """Print one figure a line (name, value) and write them as JSON to path, if given."""
    width = max(len(k) for k in result)
    for key, value in result.items():
        print(f'{key:<{width}}  {value}')
    if path:
        os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
        with open(path, 'w', encoding='utf-8') as fh:
            json.dump(result, fh, indent=1)


def plot_curves(rows: List[Dict[str, Any]], prefix: str) -> List[str]:
    """Plot like the paper's Fig. 2(b) (true utility vs queries) and 2(c) (user error rate)."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt

    paths = []
    for key, ylabel, suffix in (('utility_curve', 'true utility of the recommendation '
                                 '(normalised)', 'utility'),
                                ('error_curve', 'user error rate (sliding mean over 5)',
                                 'user_error')):
        fig, ax = plt.subplots(figsize=(7, 4.5))
        for r in rows:
            y = np.asarray(r[key])
            if suffix == 'user_error':
                y = np.convolve(y, np.ones(5) / 5, mode='valid')
            ax.plot(np.arange(1, len(y) + 1), y, label=r['setting'])
        ax.set_xlabel('number of queries')
        ax.set_ylabel(ylabel)
        ax.set_title(f"{rows[0]['world']}: {suffix.replace('_', ' ')}")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
        fig.tight_layout()
        path = f'{prefix}_{suffix}.png'
        os.makedirs(os.path.dirname(os.path.abspath(path)), exist_ok=True)
        fig.savefig(path, dpi=110)
        plt.close(fig)
        paths.append(path)
    return paths
