"""Watch a running PF session on the graph: one line per query, a summary, an exit status.

Listens to /pf/preference, /pf/score and /pf/status (any backend: ``--transport``). Success is
the first recommendation whose exact true value is within the executor's success tolerance
of the optimum (``--confirm K``: K such recommendations in a row). Exit status: 0 success,
1 query budget spent without success, 3 timeout, 4 a watched process died.
Used by scripts/session.sh; ``--json PATH`` writes the summary. ``--dir SESSION_DIR`` also keeps
every score and each new learner belief in the session's store (events ``score`` and
``belief``) for ``pf-report``; ``--record-only`` (scripts/teach.sh) only keeps them, until
stopped. A progress bar with an ETA goes to stderr when it is a terminal.
"""
import argparse
import json
import sys
import time
from typing import Dict, List

from pf_msgs_py import decode, MessageError, Preference, Score, Status, to_dict
from pf_ros.domain import alive
from pf_ros.graph import reader_qos, TOPICS
from pf_ros.runtime import install_signal_handlers, make_runtime, shutdown_or_leave
from pf_ros.session_store import SessionStore
from pf_sim_bridge.progress import progress


def main(argv: List[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--budget', type=int, default=30, help='queries allowed')
    parser.add_argument('--timeout', type=float, default=300.0, help='seconds allowed')
    parser.add_argument('--confirm', type=int, default=1)
    parser.add_argument('--pids', default='', help='comma-separated PIDs that must stay alive')
    parser.add_argument('--json', default='')
    parser.add_argument('--task', default='')
    parser.add_argument('--dir', default='', help='session folder: keep scores and beliefs')
    parser.add_argument('--record-only', action='store_true',
                        help='only keep scores and beliefs in --dir, until stopped')
    rt, ros = make_runtime('pf_session_monitor', argv)
    opts = parser.parse_args(ros.rest)
    install_signal_handlers(rt)
    store = SessionStore(opts.dir) if opts.dir else None
    bar = None if opts.record_only else progress(opts.budget, opts.task or 'session')
    pids = [int(p) for p in opts.pids.split(',') if p.strip()]
    answers: Dict[int, Preference] = {}
    lines: List[dict] = []
    statuses: Dict[str, Status] = {}
    state = {'streak': 0, 'success_at': None, 'last_iteration': 0, 'code': None}
    t0 = time.monotonic()

    def say(line: str) -> None:
        if bar is not None:
            bar.write(line, file=sys.stdout)
        else:
            print(line, flush=True)   # record-only: no bar

    def on_preference(data: str) -> None:
        try:
            p = decode(data, Preference)
        except MessageError:
            return
        answers[p.query_id] = p

    def on_status(data: str) -> None:
        try:
            st = decode(data, Status)
        except MessageError:
            return
        old = statuses.get(st.node)
        statuses[st.node] = st
        if (store is not None and st.node == 'learner' and st.w_mean
                and (old is None or old.n_answers != st.n_answers or not old.w_mean)):
            store.log_event('belief', {'n_answers': st.n_answers, 'w_mean': st.w_mean,
                                       'w_spread': st.w_spread,
                                       'noise_estimate': st.noise_estimate,
                                       'best_policy_id': st.best_policy_id})

    def on_score(data: str) -> None:
        try:
            s = decode(data, Score)
        except MessageError:
            return
        if store is not None:
            store.log_event('score', to_dict(s))
        if opts.record_only:
            return
        if (s.subject != 'recommendation' or s.iteration <= state['last_iteration']
                or (opts.task and s.task != opts.task)):
            return
        state['last_iteration'] = s.iteration
        learner = statuses.get('learner')
        pref = answers.get(s.iteration)
        state['streak'] = state['streak'] + 1 if s.success else 0
        row = {'query': s.iteration, 'answer': pref.winner if pref else '?',
               'normalised': round(float(s.normalised or 0.0), 4), 'success': s.success,
               'noise_estimate': learner.noise_estimate if learner else None,
               't': round(time.monotonic() - t0, 3)}
        lines.append(row)
        if bar is not None:
            bar.update(s.iteration - bar.n)
            bar.set_postfix_str(f'recommendation {row["normalised"]:+.2f}')
        say(f'query {s.iteration:3d}  answer {row["answer"]:<4}  recommendation '
            f'{row["normalised"]:+.3f} of optimum{"  SUCCESS" if s.success else ""}  '
            f'(t={row["t"]:.1f}s)')
        if state['streak'] >= opts.confirm and state['success_at'] is None:
            state['success_at'] = s.iteration - opts.confirm + 1
            state['code'] = 0
        elif s.iteration >= opts.budget and state['code'] is None:
            state['code'] = 1

    rt.create_subscription(TOPICS['preference'][0], on_preference, reader_qos('preference'))
    rt.create_subscription(TOPICS['status'][0], on_status, reader_qos('status'))
    rt.create_subscription(TOPICS['score'][0], on_score, reader_qos('score'))
    deadline = t0 + opts.timeout
    next_check = 0.0
    next_news = t0 + 10.0
    if opts.record_only:
        try:
            rt.spin()
        except KeyboardInterrupt:
            pass
        rt.shutdown()
        return 0
    while rt.ok() and state['code'] is None:
        rt.spin_once(0.1)
        now = time.monotonic()
        if now > deadline:
            state['code'] = 3
        elif state['last_iteration'] == 0 and now > next_news:  # progress from the start
            next_news = now + 15.0
            news = ', '.join(f'{n} {st.state}' for n, st in sorted(statuses.items())) or \
                'no node status yet'
            say(f'waiting for the first answer ({now - t0:.0f} s): {news}')
        elif now > next_check:
            next_check = now + 0.5
            dead = [p for p in pids if not alive(p)]
            if dead:
                print(f'session: process(es) {dead} died', flush=True)
                state['code'] = 4
    if bar is not None:
        bar.close()
    code = state['code'] if state['code'] is not None else 3
    rejected = {n: st.rejected for n, st in statuses.items() if st.rejected}
    summary = {'task': opts.task, 'result': {0: 'success', 1: 'budget_spent', 3: 'timeout',
                                             4: 'process_died'}[code],
               'queries_to_success': state['success_at'], 'queries': state['last_iteration'],
               'budget': opts.budget, 'wall_time_s': round(time.monotonic() - t0, 3),
               'rejected': rejected, 'lines': lines}
    print(f'summary: {summary["result"]}; queries to success '
          f'{summary["queries_to_success"]}; {summary["queries"]} queries in '
          f'{summary["wall_time_s"]:.1f}s; rejected inputs {rejected or "none"}', flush=True)
    if code == 0 and opts.confirm > 1:
        print(f'(success: the recommendation stayed within the tolerance for {opts.confirm} '
              f'queries in a row from query {state["success_at"]}; the session stops there)',
              flush=True)
    if opts.json:
        with open(opts.json, 'w', encoding='utf-8') as fh:
            json.dump(summary, fh, indent=1)
    shutdown_or_leave(rt, code)
    return code


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
