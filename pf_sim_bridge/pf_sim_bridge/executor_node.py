"""
The ``executor`` node: demonstrates candidate policies in the task's world.

Subscribes pf/candidate, pf/best_policy, pf/command, pf/status (the learner's, which
confirms a candidate before it runs) and pf/query (when rendering: the side-by-side GIF of
each question); publishes pf/transitions,
pf/demonstration, pf/score, pf/status, /diagnostics and, on the humanoid, robot_description
(the URDF, latched) and joint_states during demonstrations; Trigger service ~/replay_best.
Run: ``ros2 run pf_sim_bridge executor --ros-args --params-file config/gridworld.yaml`` or
``pf-executor [--transport dds] --ros-args -p task:=nao_lattice13``.
"""
from dataclasses import fields
import os
import sys
import time
from typing import Any, Callable, List, Optional

from pf_msgs_py import BestPolicy, Candidate, Command, Query, Status
from pf_ros.graph import declare, NodeShell, run_node, stop_requested
from pf_ros.runtime import Runtime
from pf_ros.runtime.parameters import ParamSpec
from pf_ros.standard_msgs import joint_state
from pf_sim_bridge.executor_core import ExecutorConfig, ExecutorCore, TASKS
from pf_sim_bridge.progress import progress

JOINT_STATE_RATE_HZ = 30.0
_D = ExecutorConfig()
#: Declared parameters (ExecutorConfig's fields) and their descriptors.
#: the most triplets one Transitions message carries within the codec's 4 MiB (the paper: 1,000)
MAX_TRIPLETS = 100_000
_SPECS = {
    'task': ParamSpec(_D.task, 'the world the executor runs', choices=tuple(sorted(TASKS))),
    'target': ParamSpec(_D.target, 'lattices: the target posture (empty: right_hand_up); the '
                        'gridworld and the continuous tasks have one target (empty)'),
    'seed': ParamSpec(_D.seed, 'world random seed (triplets and demonstrations)', low=0,
                      high=2 ** 31 - 1),
    'n_triplets': ParamSpec(_D.n_triplets, "discrete worlds: random (s, a, s') triplets sent "
                            'to the learner (at most MAX_TRIPLETS: they travel in one message, '
                            'of at most 4 MiB)',
                            low=1, high=MAX_TRIPLETS),
    'success_tolerance': ParamSpec(float(_D.success_tolerance), 'a recommendation within this '
                                   'of the optimum (0..1 scale) is a success', low=0.0,
                                   high=1.0),
    'render_dir': ParamSpec(_D.render_dir, 'write each demonstration as '
                            'render_dir/policy_<id>.gif (worlds without a camera also .txt, '
                            'a text map or summary; empty: off); live', read_only=False),
}
#: every ExecutorConfig field is declared; one missing above gets a bare, read-only spec
#: (tests/test_runtime_params.py checks that none is missing)
PARAMS = {f.name: _SPECS.get(f.name, ParamSpec(getattr(_D, f.name)))
          for f in fields(ExecutorConfig)}
PARAMS['learner'] = ParamSpec('learner', 'the node whose status confirms a candidate before '
                              'it runs (a stale or foreign one is refused)')
DEFAULTS = {name: spec.default for name, spec in PARAMS.items()}


class JointStateStream:
    """
    Publish the joints of a humanoid run as sensor_msgs/JointState.

    The recorder hook of a humanoid run: its joints as sensor_msgs/JointState, at most
    ``rate_hz`` per wall-clock second (the simulation runs faster than real time).
    """

    def __init__(self, publish: Callable[[dict], None], rate_hz: float = JOINT_STATE_RATE_HZ,
                 clock: Callable[[], float] = time.time):
        from pf_sim_bridge.humanoid.robot import JOINT_NAMES
        self.names = JOINT_NAMES
        self.publish, self.period, self.clock = publish, 1.0 / rate_hz, clock
        self.last = -float('inf')
        self.sent = 0

    def __call__(self, robot: Any) -> None:
        now = self.clock()
        if now - self.last >= self.period:
            self.last = now
            self.sent += 1
            self.publish(joint_state(self.names, robot.joint_positions(),
                                     robot.joint_velocities(), now))


class ExecutorNode(NodeShell):
    """Shell around :class:`ExecutorCore`."""

    def __init__(self, rt: Runtime):
        super().__init__(rt)
        p = declare(rt, PARAMS)
        learner = p.pop('learner')
        self.core = ExecutorCore(ExecutorConfig(**p), node_name=rt.node_name, learner=learner)
        self.advertise('transitions', 'demonstration', 'score', 'status')
        if getattr(self.core.world, 'robot', None) is not None:  # a humanoid: show it to RViz
            from pf_sim_bridge.humanoid.urdf import urdf_path
            self.advertise('robot_description', 'joint_states')
            with open(urdf_path(), encoding='utf-8') as fh:
                self.publish('robot_description', fh.read())
            self.core.recorder = JointStateStream(lambda m: self.publish('joint_states', m),
                                                  clock=rt.now)
        self.subscribe('candidate', Candidate, lambda m: self.core.on_candidate(m, rt.now()),
                       self.core.reject)
        self.subscribe('status', Status, lambda m: self.core.on_learner_status(m, rt.now()),
                       self.core.reject)
        rt.create_timer(0.5, lambda: self.publish_all(self.core.tick(rt.now())))
        self.subscribe('best_policy', BestPolicy, self.core.on_best_policy, self.core.reject)
        self.subscribe('command', Command, self._on_command, self.core.reject)
        # render_dir (live) on: the side-by-side GIF of each question
        self.subscribe('query', Query, self.core.on_query, self.core.reject)
        rt.create_service('~/replay_best', self._replay)
        rt.add_on_set_parameter(self._on_parameter)
        self.count_refused_parameters(self.core.reject)
        self.publish_all(self.core.start())
        self._bar = progress(0 if self.core.continuous else self.core.config.n_triplets,
                             'triplets')
        self._collector = rt.create_timer(0.01, self._collect)
        rt.logger.info(f'executor ready: task={p["task"]} backend={rt.backend}')

    def _collect(self) -> None:
        """Timer: a chunk of triplets, then of the evaluator; stops when both are done."""
        was_collecting = self.core.collecting
        self.publish_all(self.core.collect())
        if was_collecting:
            self._bar.update(self.core.n_collected - self._bar.n)
            if not self.core.collecting:
                self._bar.close()
        if was_collecting and not self.core.collecting:
            self.rt.logger.info(f'world described: {self.core.config.n_triplets} triplets')
        if not self.core.collecting and not self.core.preparing:
            self._collector.cancel()

    def _on_parameter(self, name: str, value) -> Optional[str]:
        """
        Apply a live parameter change (render_dir: from the next demonstration on).

        A render_dir that cannot be made or written is refused with the reason (counted as
        every refused set is), rather than failing every demonstration after it.
        """
        if name == 'render_dir':
            if value:
                try:
                    os.makedirs(value, exist_ok=True)
                except OSError as exc:
                    return f'render_dir {value!r} cannot be made: {exc}'
                if not os.access(value, os.W_OK | os.X_OK):
                    return f'render_dir {value!r} cannot be written'
            self.core.config.render_dir = value
        return None

    def _on_command(self, msg: Command):
        if stop_requested(self.rt, msg):
            return []
        out, (ok, text) = self.core.on_command(msg)
        self.rt.logger.info(f'command {msg.command}: {text}')
        return out

    def _replay(self):
        ok, text = self.core.replay_best()
        self.rt.logger.info(text)
        return ok, text

    def close(self) -> None:
        close = getattr(self.core.world, 'close', None)
        if close is not None:
            close()


def main(args: Optional[List[str]] = None) -> int:
    return run_node('executor', ExecutorNode, args, PARAMS)


if __name__ == '__main__':
    sys.exit(main())
