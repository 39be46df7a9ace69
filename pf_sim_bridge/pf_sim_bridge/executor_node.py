"""The ``executor`` node: demonstrates candidate policies in the task's world.

Subscribes /pf/candidate, /pf/best_policy, /pf/command (/pf/query when rendering: the
side-by-side GIF of each question); publishes /pf/transitions,
/pf/demonstration, /pf/score, /pf/status; Trigger service ~/replay_best.
Run: ``ros2 run pf_sim_bridge executor --ros-args --params-file config/executor.yaml`` or
``pf-executor [--transport dds] --ros-args -p task:=nao_lattice13``.
"""
from dataclasses import fields
import sys
from typing import List, Optional

from pf_msgs_py import BestPolicy, Candidate, Command, Query
from pf_ros.graph import declare, NodeShell, run_node, stop_requested
from pf_ros.runtime import Runtime
from pf_sim_bridge.executor_core import ExecutorConfig, ExecutorCore

#: Declared parameters and their defaults: ExecutorConfig's fields.
DEFAULTS = {f.name: f.default for f in fields(ExecutorConfig)}


class ExecutorNode(NodeShell):
    """Shell around :class:`ExecutorCore`."""

    def __init__(self, rt: Runtime):
        super().__init__(rt)
        p = declare(rt, DEFAULTS)
        self.core = ExecutorCore(ExecutorConfig(**p), node_name=rt.node_name)
        self.advertise('transitions', 'demonstration', 'score', 'status')
        self.subscribe('candidate', Candidate, self.core.on_candidate, self.core.reject)
        self.subscribe('best_policy', BestPolicy, self.core.on_best_policy, self.core.reject)
        self.subscribe('command', Command, self._on_command, self.core.reject)
        if p['render_dir']:  # the side-by-side GIF of each question
            self.subscribe('query', Query, self.core.on_query, self.core.reject)
        rt.create_service('/' + rt.node_name + '/replay_best', self._replay)
        self.publish_all(self.core.start())
        rt.logger.info(f'executor ready: task={p["task"]} backend={rt.backend}')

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
    return run_node('executor', ExecutorNode, args)


if __name__ == '__main__':
    sys.exit(main())
