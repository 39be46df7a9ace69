"""
``pf-status``: the graph's state in one screen, from the nodes' latched /pf/status.

    pf-status                    # this shell's ROS_DOMAIN_ID / CYCLONEDDS_URI
    pf-status --session DIR      # the session scripts/teach.sh or session.sh started in DIR
    pf-status --timeout 5 --json

Lists every node that answers, the session, the open query, the answers, the rejected inputs
by node and reason, the best policy, the estimated utility weights (mean and spread, largest
first) and the user-noise estimate. Exit status 0 when a node answered, 2 when none did within
``--timeout`` (with what to check).
"""
import argparse
import json
import os
import sys
from typing import Dict, List, Optional

from pf_msgs_py import decode, MessageError, Status, to_dict
from pf_ros.graph import reader_qos, TOPICS
from pf_ros.runtime import make_runtime
from pf_ros.say import session_option


def render(statuses: Dict[str, Status], learner: str = 'learner', top: int = 5) -> str:
    """Return the one-screen text for the latest status of each node."""
    lines = ['nodes:']
    for name in sorted(statuses):
        st = statuses[name]
        extra = f', task {st.task}' if st.task else ''
        lines.append(f'  {name:<10} {st.state}{extra}, {st.n_answers} answers, '
                     f'{st.rejected_total} rejected')
    st = statuses.get(learner)
    if st is None:
        lines.append(f'no status from the learner ({learner!r}) yet')
        return '\n'.join(lines)
    open_q = f'#{st.open_query_id}' if st.open_query_id is not None else 'none'
    lines += [f'session:  {st.session or "?"} (task {st.task or "?"})',
              f'query:    open {open_q}; {st.n_queries} asked, {st.n_answers} answered',
              f'best:     policy {st.best_policy_id if st.best_policy_id is not None else "-"}']
    rejected = {n: s.rejected for n, s in statuses.items() if s.rejected}
    lines.append('rejected: ' + (', '.join(f'{n} {r}' for n, r in sorted(rejected.items()))
                                 or 'none'))
    if st.w_mean:
        order = sorted(range(len(st.w_mean)), key=lambda i: -st.w_mean[i])[:top]
        spread = st.w_spread if len(st.w_spread) == len(st.w_mean) else [0.0] * len(st.w_mean)
        lines.append(f'w:        {len(st.w_mean)} features; largest mean +- spread: '
                     + ', '.join(f'[{i}] {st.w_mean[i]:+.3f} +- {spread[i]:.3f}'
                                 for i in order))
    if st.noise_estimate is not None:
        lines.append(f'noise:    user competence estimate M = {st.noise_estimate:.3f}')
    if st.last_rejection:
        lines.append(f'last rejection: {st.last_rejection}')
    return '\n'.join(lines)


def main(args: Optional[List[str]] = None) -> int:
    argv = sys.argv[1:] if args is None else list(args)
    parser = argparse.ArgumentParser(prog='pf-status',
                                     description=__doc__.strip().split('\n')[0])
    parser.add_argument('--timeout', type=float, default=3.0,
                        help='seconds to wait for the nodes (default 3)')
    parser.add_argument('--learner', default='learner', help='node name of the learner')
    parser.add_argument('--json', action='store_true', help='print the statuses as JSON')
    session_option(parser, argv)
    try:
        rt, ros = make_runtime('pf_status', argv)
    except (ValueError, OSError) as exc:
        print(f'pf-status: {exc}', file=sys.stderr)
        return 2
    opts = parser.parse_args(ros.rest)
    statuses: Dict[str, Status] = {}
    bad = [0]

    def on_status(data: str) -> None:
        try:
            st = decode(data, Status)
        except MessageError:
            bad[0] += 1
            return
        statuses[st.node] = st

    rt.create_subscription(TOPICS['status'][0], on_status, reader_qos('status'))
    try:
        rt.spin(until=lambda: opts.learner in statuses, timeout_s=opts.timeout)
        rt.spin(timeout_s=min(0.5, opts.timeout))  # the other nodes' latched status too
    except KeyboardInterrupt:
        pass
    rt.shutdown()
    if not statuses:
        print(f'pf-status: no node answered on {TOPICS["status"][0]} within {opts.timeout:g} s '
              '(is a session running, with the same ROS_DOMAIN_ID and CYCLONEDDS_URI? '
              'try --session DIR)', file=sys.stderr)
        return 2
    try:
        if opts.json:
            print(json.dumps({n: to_dict(s) for n, s in statuses.items()}, indent=1))
        else:
            print(render(statuses, opts.learner))
            if bad[0]:
                print(f'({bad[0]} undecodable status message(s) ignored)')
        sys.stdout.flush()
    except BrokenPipeError:  # `pf-status | head`: the reader has all it wanted
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
    return 0


if __name__ == '__main__':
    sys.exit(main())
