"""The ``learner`` node: PF's posterior, query selection and policy optimisation on the graph.

Subscribes /pf/transitions, /pf/demonstration, /pf/preference, /pf/command; publishes
/pf/candidate, /pf/query, /pf/status, /pf/best_policy; Trigger services ~/reset and ~/save.
Run: ``ros2 run pf_ros learner --ros-args --params-file config/gridworld.yaml`` or
``pf-learner [--transport dds] --ros-args -p task:=gridworld``.
"""
import sys
from typing import List, Optional

from pf_msgs_py import Command, Demonstration, Preference, Transitions
from pf_ros.graph import declare, NodeShell, run_node, stop_requested
from pf_ros.learner_core import LearnerConfig, LearnerCore
from pf_ros.runtime import Runtime
from pf_ros.session_store import SessionStore

#: Declared parameters and their defaults: LearnerConfig's fields but the competence grid.
DEFAULTS = {k: v for k, v in LearnerConfig().parameters().items() if k != 'competence_grid'}


class LearnerNode(NodeShell):
    """Shell around :class:`LearnerCore`."""

    def __init__(self, rt: Runtime):
        super().__init__(rt)
        p = declare(rt, DEFAULTS)
        config = LearnerConfig(**p)
        store = SessionStore(p['session_dir']) if p['session_dir'] else None
        self.core = LearnerCore(config, store, node_name=rt.node_name)
        self.advertise('candidate', 'query', 'status', 'best_policy')
        self.subscribe('transitions', Transitions, self.core.on_transitions, self.core.reject)
        self.subscribe('demonstration', Demonstration, self.core.on_demonstration,
                       self.core.reject)
        self.subscribe('preference', Preference, self.core.on_preference, self.core.reject)
        self.subscribe('command', Command, self._on_command, self.core.reject)
        for name, command in (('~/reset', 'reset'), ('~/save', 'save')):
            rt.create_service(name.replace('~', '/' + rt.node_name),
                              lambda c=command: self._trigger(c))
        self.publish('status', self.core.status())
        rt.logger.info(f'learner ready: task={config.task} M_A={config.competence} '
                       f'session_dir={p["session_dir"] or "(memory)"} backend={rt.backend}')

    def _on_command(self, msg: Command):
        if stop_requested(self.rt, msg):
            return []
        out, (ok, text) = self.core.on_command(msg)
        self.rt.logger.info(f'command {msg.command}: {text}')
        return out + [('status', self.core.status())]

    def _trigger(self, command: str):
        out, result = self.core.on_command(Command(command=command))
        self.publish_all(out + [('status', self.core.status())])
        return result

    def close(self) -> None:
        if self.core.store is not None:
            self.core.store.close()


def main(args: Optional[List[str]] = None) -> int:
    return run_node('learner', LearnerNode, args)


if __name__ == '__main__':
    sys.exit(main())
