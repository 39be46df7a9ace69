"""The person-in-the-loop benchmark: scripts/teach.sh driven through its terminal.

A scripted "person" of competence M_E sits at a pseudo-terminal: it reads each question off
the screen, looks up the two demonstrations' hidden true utilities on /pf/score (as a person
would look at the GIFs) and presses n or b. Per seed: queries to success (the one definition,
``pf_sim_bridge.experiment.queries_to_success``, over the recommendations' scores) and the
seconds from each key press to the next question on the screen. Rows like the other
benchmarks (``world``, ``median_queries_to_success``, ``success_rate``) plus
``median_seconds_answer_to_question``.
"""
import argparse
import os
import sys
import time
from typing import Any, Dict, List

import numpy as np

from pf_msgs_py import decode, MessageError, Score
from pf_ros.graph import reader_qos, TOPICS
from pf_ros.noise import ScriptedUser
from pf_ros.runtime.dds import DdsRuntime
from pf_ros.runtime.params import load_params_file
from pf_ros.session_env import apply_session_env
from pf_sim_bridge.benchmark import progress, write_json
from pf_sim_bridge.confidence import success_figures
from pf_sim_bridge.experiment import queries_to_success

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from teach_driver import QUESTION, ROOT, TeachDriver  # noqa: E402, I100


def one_seed(task: str, seed: int, budget: int, competence: float, folder: str,
             bar: Any) -> Dict[str, Any]:
    """One teaching session: answers by key until ``budget`` answers; its record."""
    env = dict(os.environ, PF_NO_VIEWER='1', PF_TRANSPORT='dds')
    for name in ('CYCLONEDDS_URI', 'ROS_DOMAIN_ID'):  # teach.sh chooses its own (free) ones
        env.pop(name, None)
    d = TeachDriver(task, ['--dir', folder, '--seed', str(seed), '--transport', 'dds'],
                    env=env, log=os.path.join(folder + '.screen.log'))
    user = ScriptedUser(competence, np.random.default_rng(1000 + seed))
    utility: Dict[int, float] = {}
    recommendation: Dict[int, float] = {}

    def on_score(data: str) -> None:
        try:
            s = decode(data, Score)
        except MessageError:
            return
        if s.subject == 'demonstration':
            utility[s.policy_id] = s.true_utility
        elif s.normalised is not None:
            recommendation[s.iteration] = s.normalised

    t0 = time.monotonic()
    waits: List[float] = []
    probe = None
    try:
        d.expect(r'pf-say --session', 120)
        apply_session_env(folder)
        probe = DdsRuntime('bench_person')
        probe.create_subscription(TOPICS['score'][0], on_score, reader_qos('score'))
        first, pressed = None, 0.0
        for n in range(budget):
            m = d.expect(QUESTION.pattern, 900 if n == 0 else 120)
            if n == 0:
                first = time.monotonic() - t0
            else:
                waits.append(time.monotonic() - pressed)
            new, best = int(m.group(2)), int(m.group(3))
            probe.spin(until=lambda: new in utility and best in utility, timeout_s=30)
            key = 'n' if user.prefers_new(utility[new], utility[best]) else 'b'
            d.key(key)
            pressed = time.monotonic()
            d.expect(r'taken: query', 60)
            bar.update(1)
        probe.spin(until=lambda: budget in recommendation, timeout_s=120)  # unrecorded: ~1 min
        d.key('q')
        d.wait(60)
    finally:
        d.close()
        if probe is not None:
            probe.shutdown()
    scores = [recommendation.get(i, 0.0) for i in range(1, budget + 1)]
    q = queries_to_success(scores)
    return {'seed': seed, 'queries_to_success': q, 'success': q is not None,
            'normalised': [round(s, 4) for s in scores],
            'seconds_to_first_question': round(first or 0.0, 2),
            'seconds_answer_to_question': [round(w, 3) for w in waits],
            'wall_time_s': round(time.monotonic() - t0, 1)}


def main(argv: List[str]) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--seeds', type=int, default=3, help='sessions, one per seed (default 3)')
    ap.add_argument('--first-seed', type=int, default=0,
                    help='seeds are first-seed, ... (default 0)')
    ap.add_argument('--budget', type=int, default=10, help='answers per session')
    ap.add_argument('--competence', type=float, default=0.25,
                    help="M_E, the scripted person's competence")
    ap.add_argument('--task', default='nao_lattice13', help='task file of config/ (default '
                    'nao_lattice13)')
    ap.add_argument('--json', default=os.path.join(ROOT, 'results', 'bench_teach.json'),
                    help='where the figures are written (default results/bench_teach.json)')
    opts = ap.parse_args(argv)
    if min(opts.seeds, opts.budget) < 1 or opts.first_seed < 0 or opts.competence <= 0:
        ap.error('--seeds, --budget and --competence must be positive, --first-seed '
                 'non-negative')
    base = os.path.join(ROOT, 'results', 'bench_teach')
    os.makedirs(base, exist_ok=True)
    runs = []
    bar = progress(opts.seeds * opts.budget, f'{opts.task} by keys')
    complete = True
    try:
        for seed in range(opts.first_seed, opts.first_seed + opts.seeds):
            folder = os.path.join(base, f'{opts.task}-seed{seed}-{int(time.time())}')
            run = one_seed(opts.task, seed, opts.budget, opts.competence, folder, bar)
            runs.append(run)
            bar.write(f'seed {seed}: queries to success {run["queries_to_success"]}, answer ->'
                      f' question median {np.median(run["seconds_answer_to_question"]):.2f} s,'
                      f' first question after {run["seconds_to_first_question"]:.0f} s')
    except KeyboardInterrupt:  # the sessions that finished are kept
        complete = False
        print(f'\ninterrupted: {len(runs)} of {opts.seeds} sessions finished', file=sys.stderr)
    bar.close()
    if not runs:
        write_json(opts.json, [], runs=runs, complete=False)
        print(f'wrote {opts.json} (no session finished)')
        return 0
    waits = [w for r in runs for w in r['seconds_answer_to_question']]
    target = load_params_file(os.path.join(ROOT, 'config', f'{opts.task}.yaml'),
                              'executor').get('target', '')
    row = {'world': opts.task, 'setting': f'M_E {opts.competence:g}, keys on a pty',
           'targets': target, 'seeds': len(runs), 'first_seed': opts.first_seed,
           'budget': opts.budget,
           **success_figures([r['queries_to_success'] for r in runs], opts.budget),
           'median_seconds_answer_to_question': round(float(np.median(waits)), 3),
           'p90_seconds_answer_to_question': round(float(np.percentile(waits, 90)), 3),
           'median_seconds_to_first_question': float(np.median(
               [r['seconds_to_first_question'] for r in runs]))}
    print('world          seeds  median queries to success  success  answer->question '
          'median / p90  first question')
    print(f'{row["world"]:<14} {row["seeds"]:>5}  {row["median_queries_to_success"]:>25g}  '
          f'{row["success_rate"]:>7.2f}  {row["median_seconds_answer_to_question"]:>9.2f} s / '
          f'{row["p90_seconds_answer_to_question"]:.2f} s  '
          f'{row["median_seconds_to_first_question"]:.0f} s')
    if not complete:
        row['partial'] = True
    write_json(opts.json, [row], runs=runs, complete=complete,
               goals={'median_queries_to_success': 6, 'median_seconds_answer_to_question': 5})
    print(f'wrote {opts.json}')
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
