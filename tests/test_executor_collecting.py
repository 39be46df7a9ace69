"""The executor collects its triplets after start-up, in chunks, and answers meanwhile."""
import time

from pf_msgs_py import decode, Status, Transitions
from pf_ros.graph import reader_qos, TOPICS
from pf_ros.runtime.local import LocalBus, LocalRuntime, spin_all
from pf_sim_bridge.executor_core import ExecutorConfig, ExecutorCore


def test_cheap_world_draws_what_describe_draws():
    a, b = ExecutorCore(ExecutorConfig(seed=3)), ExecutorCore(ExecutorConfig(seed=3))
    assert a.start()[0][1].state == 'collecting'
    out = dict(a.collect())
    assert out['transitions'] == b.describe() and out['status'].state == 'ready'
    assert out['status'].progress == 1.0 and a.collect() == []


def test_humanoid_executor_answers_while_collecting():
    from pf_sim_bridge.executor_node import ExecutorNode
    bus = LocalBus()
    rt = LocalRuntime('executor', bus, parameters={'task': 'nao_lattice13', 'n_triplets': 25})
    probe = LocalRuntime('probe', bus)
    statuses, worlds = [], []
    probe.create_subscription(TOPICS['status'][0], lambda d: statuses.append(decode(d, Status)),
                              reader_qos('status'))
    probe.create_subscription(TOPICS['transitions'][0],
                              lambda d: worlds.append(decode(d, Transitions)),
                              reader_qos('transitions'))
    command = probe.create_publisher(TOPICS['command'][0])
    node = ExecutorNode(rt)  # returns at once: nothing collected yet
    # a triplet as slow as the slowest machine's (50 ms), so that collection spans several
    # chunks however fast this one simulates
    draw = node.core.world.random_triplets
    node.core.world.random_triplets = lambda k, rng: (time.sleep(0.05 * k), draw(k, rng))[1]
    try:
        assert node.core.collecting and node.core.status().progress == 0.0
        assert spin_all([rt, probe], lambda: any(
            s.state == 'collecting' and 0 < s.progress < 1 for s in statuses), timeout_s=30)
        command.publish('not a command')  # answered (refused and counted) mid-collection
        assert spin_all([rt, probe], lambda: any(
            s.rejected_total == 1 and s.state == 'collecting' for s in statuses), timeout_s=30)
        assert spin_all([rt, probe], lambda: worlds, timeout_s=60)
        assert len(worlds[0].triplets) == 25 and statuses[-1].state == 'ready'
        progress = [s.progress for s in statuses if s.state == 'collecting']
        assert progress == sorted(progress) and len(progress) >= 3
    finally:
        node.close()


def _executor_stderr(tty: bool) -> str:
    """Run an executor alone (local backend) until its world is sent; return its stderr."""
    import fcntl
    import os
    import pty
    import select
    import struct
    import subprocess
    import sys
    import termios
    import time
    argv = [sys.executable, '-P', '-m', 'pf_sim_bridge.executor_node', '--transport', 'local',
            '--ros-args', '-p', 'n_triplets:=300']
    if not tty:
        proc = subprocess.Popen(argv, stderr=subprocess.PIPE, text=True)
        time.sleep(4)
        proc.terminate()
        return proc.communicate(timeout=20)[1]
    leader, follower = pty.openpty()
    fcntl.ioctl(follower, termios.TIOCSWINSZ, struct.pack('HHHH', 24, 100, 0, 0))
    proc = subprocess.Popen(argv, stderr=follower, stdout=subprocess.DEVNULL)
    os.close(follower)
    out, deadline = b'', time.time() + 30
    while time.time() < deadline and b'world described' not in out:
        if select.select([leader], [], [], 0.5)[0]:
            try:
                out += os.read(leader, 4096)
            except OSError:
                break
    proc.terminate()
    proc.wait(timeout=20)
    os.close(leader)
    return out.decode(errors='replace')


def test_triplet_collection_shows_a_progress_bar_only_on_a_terminal():
    import pytest
    pytest.importorskip('tqdm')
    shown = _executor_stderr(tty=True)
    assert 'triplets' in shown and '300/300' in shown, shown
    assert '300/300' not in _executor_stderr(tty=False)
