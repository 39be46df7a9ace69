"""
``pf-say``: answer the open query (or send a command) from the command line, once.

    pf-say new            # the new demonstration is better
    pf-say best '#12'     # the best so far is better, for query 12 only
    pf-say tie | skip | 1 | 0
    pf-say undo           # retract the last answer (the learner asks that query again)
    pf-say --session DIR new   # reach the session scripts/teach.sh started in DIR
    pf-say --command reset|save|replay_best|stop

Publishes the text on /pf/feedback (a command on /pf/command) and waits until the learner's
/pf/status shows it taken (an answer more) or refused (a rejection more). Exit status: 0
taken, 1 refused, 2 no acknowledgement within --timeout. With ROS 2 the same answer is
``ros2 topic pub --once /pf/feedback std_msgs/msg/String "{data: new}"``.
"""
import argparse
import sys
import time
from typing import Dict, List, Optional

from pf_msgs_py import Command, decode, encode, MessageError, parse_feedback, Status
from pf_ros.graph import reader_qos, TOPICS
from pf_ros.runtime import make_runtime
from pf_ros.session_env import apply_session_env


def session_option(parser: argparse.ArgumentParser, argv: List[str]) -> None:
    """
    Add ``--session DIR``: the discovery settings of the session in DIR (its pf.env).

    They are applied before the middleware starts; exits 2 with the reason when they cannot
    be read.
    """
    parser.add_argument('--session', default='', metavar='DIR',
                        help='session folder whose pf.env (domain, discovery) to use')
    pre = argparse.ArgumentParser(add_help=False)
    pre.add_argument('--session', default='')
    folder = pre.parse_known_args(argv)[0].session
    if folder:
        try:
            apply_session_env(folder)
        except ValueError as exc:
            parser.exit(2, f'{parser.prog}: {exc}\n')


#: the refusals an answer can meet: the feedback node's of its text, the learner's of the
#: Preference it becomes (others, such as a re-sent query the feedback node finds stale,
#: may be counted meanwhile and are not this answer's)
ANSWER_TOPICS = ('feedback', 'preference')


def _ours(st: Status) -> Dict[str, int]:
    """Return a node's counts of refusals an answer can meet."""
    return {k: n for k, n in st.rejected.items() if k.split(':')[0] in ANSWER_TOPICS}


def _new_refusal(before: Dict[str, int], st: Status) -> str:
    """Return the refusal counted since `before`, with its reason when the status has it."""
    key = next(k for k, n in _ours(st).items() if n != before.get(k))
    return st.last_rejection if st.last_rejection.startswith(key) else key


def main(args: Optional[List[str]] = None) -> int:
    argv = sys.argv[1:] if args is None else list(args)
    parser = argparse.ArgumentParser(prog='pf-say',
                                     description=__doc__.strip().split('\n')[0])
    parser.add_argument('answer', nargs='*',
                        help='new | best | tie | skip | 1 | 0 | undo [#query]')
    session_option(parser, argv)
    parser.add_argument('--command', choices=('reset', 'save', 'replay_best', 'stop'))
    parser.add_argument('--target', default='', help='node a command is for (default: all)')
    parser.add_argument('--timeout', type=float, default=10.0)
    parser.add_argument('--learner', default='learner', help='node name of the learner')
    rt, ros = make_runtime('pf_say', argv)
    opts = parser.parse_args(ros.rest)
    text = ' '.join(opts.answer).strip()
    if not opts.command:
        try:
            parse_feedback(text)
        except MessageError as exc:
            print(f'pf-say: {exc.detail}', file=sys.stderr)
            rt.shutdown()
            return 1
    latest: Dict[str, Status] = {}

    def on_status(data: str) -> None:
        try:
            st = decode(data, Status)
        except MessageError:
            return
        latest[st.node] = st

    rt.create_subscription(TOPICS['status'][0], on_status, reader_qos('status'))
    key = 'command' if opts.command else 'feedback'
    pub = rt.create_publisher(*TOPICS[key])
    deadline = time.monotonic() + opts.timeout
    # wait for discovery: a matched subscriber and the learner's latched status
    rt.spin(until=lambda: pub.matched() != 0 and opts.learner in latest, timeout_s=opts.timeout)
    rt.spin(timeout_s=0.3)  # the other nodes' latched status (the feedback node's, say)
    before = {name: (st.n_answers, _ours(st), st.session) for name, st in latest.items()}
    if opts.command:
        pub.publish(encode(Command(command=opts.command, target=opts.target)))
    else:
        pub.publish(text)

    def changed() -> List[str]:
        return [name for name, st in latest.items()
                if before.get(name) != (st.n_answers, _ours(st), st.session)]

    def acknowledged() -> bool:
        if opts.command:
            return True
        return any(name == opts.learner or _ours(latest[name]) != before[name][1]
                   for name in changed() if name in before)

    rt.spin(until=acknowledged, timeout_s=max(0.5, deadline - time.monotonic()))
    rt.spin(timeout_s=0.2)  # let the reliable writer deliver before the participant goes
    code = 2
    refused = [(latest[n], _new_refusal(before[n][1], latest[n])) for n in changed()
               if n in before and _ours(latest[n]) != before[n][1]]
    learner = latest.get(opts.learner)
    if opts.command:
        print(f'sent command {opts.command}')
        code = 0
    elif refused:
        print(f'refused by {refused[0][0].node}: {refused[0][1]}')
        code = 1
    elif acknowledged() and learner is not None and parse_feedback(text).winner == 'undo':
        print(f'undone: the last answer is retracted; {learner.n_answers} answers stand, '
              f'open query {learner.open_query_id}')
        code = 0
    elif acknowledged() and learner is not None:
        print(f'taken: {text}; learner state {learner.state}, {learner.n_answers} answers')
        code = 0
    elif learner is None:
        print('pf-say: sent, but no learner status seen (is the learner running with the '
              'same discovery settings?)', file=sys.stderr)
    else:
        print('pf-say: sent, no acknowledgement (is a feedback node running in topic mode?)',
              file=sys.stderr)
    rt.shutdown()
    return code


if __name__ == '__main__':
    sys.exit(main())
