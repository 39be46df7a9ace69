"""Node-graph overhead: one scripted PF session over the dds node graph vs in one process.

The in-process run wires the very same node shells and cores over the local backend (same
seeds, same parameters), so both runs are the same session, answer for answer (checked and
reported as ``same_session``). Timed from the learner's first candidate (world received) to
its N-th answer. Then the round-trip latency of a message between two dds processes.
Prints a table and writes JSON (``--json``): graph_over_inprocess_ratio, rtt_median_ms, ...
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from typing import Dict, List

from pf_msgs_py import decode, encode, Query, Status
from pf_ros.domain import free_domain
from pf_ros.graph import reader_qos, TOPICS
from pf_ros.runtime.dds import DdsRuntime
from pf_ros.runtime.local import LocalBus, LocalRuntime, spin_all
from pf_sim_bridge.benchmark import print_figures
from pf_sim_bridge.executor_core import TASKS

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.path.dirname(sys.executable)


def inprocess(task: str, queries: int, params: Dict) -> Dict:
    from pf_ros.feedback_node import FeedbackNode
    from pf_ros.learner_node import LearnerNode
    from pf_sim_bridge.executor_node import ExecutorNode
    bus = LocalBus()
    rts = [LocalRuntime(n, bus, parameters=dict(params, task=task))
           for n in ('executor', 'learner', 'feedback')]
    ExecutorNode(rts[0])
    learner = LearnerNode(rts[1]).core
    FeedbackNode(rts[2])
    spin_all(rts, lambda: learner.loop is not None, timeout_s=600)
    t0 = time.perf_counter()
    spin_all(rts, lambda: learner.loop.n_answers >= queries, timeout_s=3600)
    wall = time.perf_counter() - t0
    answers = [a.answer for a in learner.loop.archive.answers][:queries]
    return {'wall_s': wall, 'answers': answers}


def graph(task: str, queries: int, params: Dict, workdir: str) -> Dict:
    env = dict(os.environ)
    env.setdefault('CYCLONEDDS_URI', 'file://' + os.path.join(ROOT, 'config',
                                                              'cyclonedds_loopback.xml'))
    if not env.get('ROS_DOMAIN_ID'):  # a free one, claimed while this process lives
        env['ROS_DOMAIN_ID'] = str(free_domain(os.getpid()))
    os.environ.update({k: env[k] for k in ('CYCLONEDDS_URI', 'ROS_DOMAIN_ID')})
    args = ['--transport', 'dds', '--ros-args', '-p', f'task:={task}']
    for k, v in params.items():
        args += ['-p', f'{k}:={v}']
    probe = DdsRuntime('bench_graph')
    status: Dict[str, Status] = {}
    marks: Dict[str, float] = {}
    answers: List[str] = []

    def on_status(data: str) -> None:
        st = decode(data, Status)
        status[st.node] = st
        if st.node == 'learner':
            if st.state != 'waiting_world' and 'start' not in marks:
                marks['start'] = time.perf_counter()
            if st.n_answers >= queries and 'end' not in marks:
                marks['end'] = time.perf_counter()

    def on_pref(data: str) -> None:
        answers.append(json.loads(data)['winner'])

    probe.create_subscription(TOPICS['status'][0], on_status, reader_qos('status'))
    probe.create_subscription(TOPICS['preference'][0], on_pref, reader_qos('preference'))
    procs = []
    try:
        for exe in ('pf-executor', 'pf-learner', 'pf-feedback'):
            log = open(os.path.join(workdir, exe + '.log'), 'w')
            procs.append(subprocess.Popen([os.path.join(BIN, exe)] + args, cwd=workdir,
                                          env=env, stdout=log, stderr=subprocess.STDOUT))
        ok = probe.spin(until=lambda: 'end' in marks, timeout_s=3600)
        if not ok:
            raise RuntimeError(f'graph session did not finish; logs in {workdir}')
    finally:
        for p in procs:
            p.terminate()
        for p in procs:
            p.wait(timeout=30)
        probe.shutdown()
    return {'wall_s': marks['end'] - marks['start'], 'answers': answers[:queries]}


ECHO = """
from pf_ros.runtime.dds import DdsRuntime
rt = DdsRuntime('bench_echo')
pub = rt.create_publisher('/pf/bench_pong')
rt.create_subscription('/pf/bench_ping', pub.publish)
print('ready', flush=True)
rt.spin(timeout_s=600)
"""


def rtt(samples: int, workdir: str) -> List[float]:
    """Round trips of a Query-sized String between two dds processes (ms)."""
    child = subprocess.Popen([sys.executable, '-c', ECHO], cwd=workdir,
                             stdout=subprocess.PIPE, text=True)
    try:
        child.stdout.readline()
        rt = DdsRuntime('bench_ping')
        got: List[str] = []
        rt.create_subscription('/pf/bench_pong', got.append)
        pub = rt.create_publisher('/pf/bench_ping')
        rt.wait_for_subscribers(pub, timeout_s=10)
        payload = encode(Query(query_id=12, new_policy_id=13, best_policy_id=9, iteration=11,
                               session='0123456789ab'))
        while not got:  # both directions matched
            pub.publish(payload)
            rt.spin(until=lambda: got, timeout_s=0.2)
        rt.spin(timeout_s=0.2)
        out = []
        for _ in range(samples):
            got.clear()
            t0 = time.perf_counter()
            pub.publish(payload)
            while not got:
                rt.spin_once(0.01)
            out.append((time.perf_counter() - t0) * 1000.0)
        rt.shutdown()
        return out
    finally:
        child.terminate()
        child.wait(timeout=10)


def main(argv: List[str]) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    parser.add_argument('--task', default='gridworld', help='task file of config/ (default '
                        'gridworld)')
    parser.add_argument('--queries', type=int, default=100,
                        help='answers per session (default 100)')
    parser.add_argument('--repeat', type=int, default=3, help='median over interleaved runs')
    parser.add_argument('--rtt-samples', type=int, default=500,
                        help='pf/feedback round trips timed between two processes (default 500)')
    parser.add_argument('--first-seed', '--seed', dest='seed', type=int, default=0,
                        help='seed of the sessions (default 0)')
    parser.add_argument('--json', default='', help='write the figures as JSON here')
    opts = parser.parse_args(argv)
    if min(opts.queries, opts.repeat) < 1 or opts.rtt_samples < 2 or opts.seed < 0:
        parser.error('--queries and --repeat must be positive, --rtt-samples at least 2, '
                     '--first-seed non-negative')
    if opts.task not in TASKS:
        parser.error(f'--task: unknown task {opts.task!r}; known: {", ".join(sorted(TASKS))}')
    params = {'seed': opts.seed}
    locals_, graphs, same, trips = [], [], True, []
    try:
        with tempfile.TemporaryDirectory(prefix='pf_bench_graph_') as workdir:
            for k in range(opts.repeat):  # interleaved, so that machine load hits both alike
                local = inprocess(opts.task, opts.queries, params)
                dds = graph(opts.task, opts.queries, params, workdir)
                locals_.append(local['wall_s'])
                graphs.append(dds['wall_s'])
                same = same and local['answers'] == dds['answers']
                print(f'[pair {k + 1}/{opts.repeat}: in-process {local["wall_s"]:.2f} s, '
                      f'three processes {dds["wall_s"]:.2f} s]', file=sys.stderr, flush=True)
            trips = rtt(opts.rtt_samples, workdir)
    except KeyboardInterrupt:  # the pairs that finished are kept
        print(f'\ninterrupted: {len(graphs)} of {opts.repeat} pairs finished'
              + ('' if trips else ', no round trips measured'), file=sys.stderr)
    if not graphs:
        print_figures({'complete': False, 'pairs': 0}, opts.json)
        return 0
    q = statistics.quantiles(trips, n=20) if len(trips) > 1 else [float('nan')] * 19
    t_local, t_graph = statistics.median(locals_), statistics.median(graphs)
    result = {
        'task': opts.task, 'queries': opts.queries, 'seed': opts.seed, 'repeat': opts.repeat,
        'inprocess_wall_s': round(t_local, 4), 'graph_wall_s': round(t_graph, 4),
        'graph_over_inprocess_ratio': round(statistics.median(
            [g / x for g, x in zip(graphs, locals_)]), 4),  # median of the paired runs
        'ratios': [round(g / x, 4) for g, x in zip(graphs, locals_)],
        'same_session': same,
        'per_query_overhead_ms': round((t_graph - t_local) / opts.queries * 1e3, 3),
        'rtt_median_ms': round(statistics.median(trips), 4) if trips else None,
        'rtt_p95_ms': round(q[18], 4) if trips else None, 'rtt_samples': len(trips),
        'complete': len(graphs) == opts.repeat and bool(trips),
        'inprocess': 'same node shells and cores over the local backend, one process',
        'graph': 'pf-executor, pf-learner, pf-feedback as processes over dds (loopback)',
    }
    print_figures(result, opts.json)
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1:]))
