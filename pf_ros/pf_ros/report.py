"""
``pf-report SESSION_DIR``: what a session learned, as an HTML page with PNG figures.

    pf-report sessions/nao_lattice13-...   # writes SESSION_DIR/report/index.html

Reads the session's store (``session.sqlite``): the answers over time, the true-utility curve
of the recommendations when the executor knew it (``score`` events kept by the session
monitor), the estimated utility weights with their spread (the paper's Fig. 2(f): mean +-
spread per feature, from the last ``belief`` event), the user-noise estimate over the
answers, the best demonstration's GIF when rendered, and the time per step. Needs matplotlib
(``pip install pf_ros[report]``; scripts/setup.sh installs it). Exit status 0 written, 2 when
the folder holds no readable session.
"""
import argparse
import html
import os
import shutil
import sqlite3
import sys
from typing import Any, Dict, List, Optional, Tuple

from pf_ros.session_store import SessionStore

Figure = Tuple[str, str, str]  # file name, title, caption


def load(folder: str) -> Dict[str, Any]:
    """Everything the report shows, read from the session folder."""
    store = SessionStore(folder, read_only=True)
    try:
        data = {'answers': store.answer_details(), 'demos': store.demonstration_times(),
                'scores': [e['body'] for e in store.events('score')],
                'beliefs': [e['body'] for e in store.events('belief')],
                'session': store.get_meta('session') or '?',
                'task': (store.get_meta('parameters') or {}).get('task', '')}
    except sqlite3.DatabaseError as exc:  # a store cut short: a table it never got
        raise ValueError(f'{store.path} cannot be read as a session ({exc})') from None
    finally:
        store.close()
    return data


def _fig(plt: Any, folder: str, name: str) -> str:
    path = os.path.join(folder, name)
    plt.tight_layout()
    plt.savefig(path, dpi=80)
    plt.close('all')
    return name


def figures(data: Dict[str, Any], out: str) -> List[Figure]:
    """Write the PNGs into ``out``; return (file, title, caption) of each written."""
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    figs: List[Figure] = []
    answers = data['answers']
    t0 = min([a['t'] for a in answers] + [t for _, t, _ in data['demos']] or [0.0])
    if answers:
        plt.figure(figsize=(6, 3))
        colours = {'new': 'tab:green', 'best': 'tab:blue', 'tie': 'tab:orange',
                   'skip': 'tab:gray'}
        for word, colour in colours.items():
            pts = [(a['t'] - t0, a['query_id']) for a in answers if a['answer'] == word]
            if pts:
                plt.scatter(*zip(*pts), label=word, color=colour)
        plt.xlabel('seconds since the start')
        plt.ylabel('query')
        plt.legend(loc='upper left')
        figs.append((_fig(plt, out, 'answers.png'), 'Answers over time',
                     f'{len(answers)} answers; colour = the answer given'))
    recs = {}
    for s in data['scores']:
        if s.get('subject') == 'recommendation' and s.get('normalised') is not None:
            recs[int(s['iteration'])] = float(s['normalised'])
    if recs:
        plt.figure(figsize=(6, 3))
        xs = sorted(recs)
        plt.plot(xs, [recs[x] for x in xs], marker='o')
        plt.axhline(0.95, color='gray', linestyle='--', label='success (0.95)')
        plt.xlabel('answers')
        plt.ylabel('true utility (0 random, 1 optimal)')
        plt.legend(loc='lower right')
        figs.append((_fig(plt, out, 'utility.png'), 'True utility of the recommendation',
                     'known to the simulator, never to the learner'))
    beliefs = [b for b in data['beliefs'] if b.get('w_mean')]
    if beliefs:
        last = beliefs[-1]
        mean = last['w_mean']
        spread = last.get('w_spread') or [0.0] * len(mean)
        side = int(round(len(mean) ** 0.5))
        if data.get('task') == 'gridworld' and side * side == len(mean):
            plt.figure(figsize=(4.8, 4.2))  # the grid itself: a cell per state, start top left
            top = max(abs(v) for v in mean) or 1.0
            plt.imshow([mean[r * side:(r + 1) * side] for r in range(side)], cmap='PuOr_r',
                       vmin=-top, vmax=top)
            plt.colorbar(label='w: mean')
            for k, (m, sd) in enumerate(zip(mean, spread)):
                plt.text(k % side, k // side, f'{m:+.2f}\n+-{sd:.2f}', ha='center',
                         va='center', fontsize=7,
                         color='white' if abs(m) > 0.6 * top else 'black')
            plt.xticks([])
            plt.yticks([])
        else:
            plt.figure(figsize=(6, 3))
            plt.bar(range(len(mean)), mean, yerr=spread[:len(mean)], capsize=2,
                    color='tab:purple')
            plt.xlabel('feature (a state, on a discrete world)')
            plt.ylabel('w: mean +- spread')
        figs.append((_fig(plt, out, 'weights.png'), 'Estimated utility weights',
                     f'after {last.get("n_answers", "?")} answers (as the paper\'s Fig. 2(f))'))
        noise = [(b['n_answers'], b['noise_estimate']) for b in beliefs
                 if b.get('noise_estimate') is not None]
        if noise:
            plt.figure(figsize=(6, 3))
            plt.plot(*zip(*noise), marker='o', color='tab:red')
            plt.xlabel('answers')
            plt.ylabel('user competence M')
            figs.append((_fig(plt, out, 'noise.png'), 'User-noise estimate',
                         'the competence the learner assumes or learns'))
    steps = step_times(data)
    if steps:
        plt.figure(figsize=(6, 3))
        xs = list(range(1, len(steps) + 1))
        plt.bar(xs, [s[0] for s in steps], label='robot and learner', color='tab:cyan')
        plt.bar(xs, [s[1] for s in steps], bottom=[s[0] for s in steps], label='person',
                color='tab:olive')
        plt.xlabel('query')
        plt.ylabel('seconds')
        plt.legend(loc='upper right')
        figs.append((_fig(plt, out, 'time.png'), 'Time per step',
                     'from one answer to the next question (robot, learner), then the person'))
    return figs


def step_times(data: Dict[str, Any]) -> List[Tuple[float, float]]:
    """Per answer: (seconds from the previous answer to this question, the person's time)."""
    out = []
    prev = None
    for a in data['answers']:
        person = float(a['latency_s'])
        if prev is not None:
            out.append((max(0.0, a['t'] - prev - person), person))
        prev = a['t']
    return out


def best_gif(folder: str, data: Dict[str, Any], out: str) -> Optional[str]:
    """Copy the best demonstration's GIF (the last answer's winner) into the report."""
    if not data['answers']:
        return None
    last = data['answers'][-1]
    best = last['new_policy_id'] if last['answer'] == 'new' else last['best_policy_id']
    src = os.path.join(folder, 'render', f'policy_{best}.gif')
    if not os.path.isfile(src):
        return None
    shutil.copyfile(src, os.path.join(out, 'best.gif'))
    return 'best.gif'


def write_report(folder: str) -> str:
    """Write ``folder/report/index.html`` and its images; return the page's path."""
    data = load(folder)
    out = os.path.join(folder, 'report')
    os.makedirs(out, exist_ok=True)
    figs = figures(data, out)
    gif = best_gif(folder, data, out)
    if gif:
        figs.append((gif, 'Best demonstration so far', 'rendered by the executor'))
    esc = html.escape
    body = [f'<h1>PF session {esc(str(data["session"]))}</h1>',
            f'<p>{len(data["answers"])} answers, {len(data["demos"])} demonstrations; '
            f'folder {esc(os.path.abspath(folder))}</p>']
    if not figs:
        body.append('<p>Nothing to plot yet: no answers.</p>')
    for name, title, caption in figs:
        body.append(f'<figure><img src="{esc(name)}" alt="{esc(title)}">'
                    f'<figcaption><b>{esc(title)}</b>: {esc(caption)}</figcaption></figure>')
    page = ('<!DOCTYPE html><html><head><meta charset="utf-8"><title>PF session report'
            '</title></head><body>\n' + '\n'.join(body) + '\n</body></html>\n')
    path = os.path.join(out, 'index.html')
    with open(path, 'w', encoding='utf-8') as fh:
        fh.write(page)
    return path


def main(args: Optional[List[str]] = None) -> int:
    parser = argparse.ArgumentParser(prog='pf-report',
                                     description=__doc__.strip().split('\n')[0])
    parser.add_argument('session_dir')
    opts = parser.parse_args(sys.argv[1:] if args is None else args)
    try:
        path = write_report(opts.session_dir)
    except ValueError as exc:
        print(f'pf-report: {exc}', file=sys.stderr)
        return 2
    except OSError as exc:  # the report folder cannot be written (a file in its place, ...)
        print(f'pf-report: cannot write the report in {opts.session_dir}: {exc}',
              file=sys.stderr)
        return 2
    except ImportError as exc:
        print(f'pf-report: {exc}; install matplotlib (pip install "pf_ros[report]")',
              file=sys.stderr)
        return 2
    print(f'wrote {path}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
