"""
The ``feedback`` node: answers from a script, from pf/feedback text, or from a terminal.

Subscribes pf/query, pf/score (scripted mode), pf/feedback, pf/command; publishes
pf/preference and pf/status.
Run: ``ros2 run pf_ros feedback --ros-args -p mode:=topic`` or
``pf-feedback [--transport dds] --ros-args -p mode:=scripted -p competence:=0.25``.
"""
import queue
import sys
import threading
from typing import List, Optional

from pf_msgs_py import Command, Query, Score
from pf_ros.feedback_core import FeedbackConfig, FeedbackCore, MODES
from pf_ros.graph import declare, NodeShell, run_node, stop_requested
from pf_ros.runtime import Runtime
from pf_ros.runtime.parameters import ParamSpec

#: Declared parameters and their descriptors.
PARAMS = {
    'mode': ParamSpec('scripted', 'where answers come from: scripted (pf/score), topic '
                      '(pf/feedback text) or terminal (stdin)', choices=MODES),
    'competence': ParamSpec(0.25, 'M_E of the scripted user; live', read_only=False,
                            low=1e-6, high=100.0),
    'seed': ParamSpec(0, 'scripted user random seed', low=0, high=2 ** 31 - 1),
}
DEFAULTS = {name: spec.default for name, spec in PARAMS.items()}


class FeedbackNode(NodeShell):
    """Shell around :class:`FeedbackCore`; in terminal mode a thread reads stdin."""

    def __init__(self, rt: Runtime):
        super().__init__(rt)
        p = declare(rt, PARAMS)
        self.core = FeedbackCore(FeedbackConfig(**p), node_name=rt.node_name)
        self.advertise('preference', 'status')
        self.subscribe('query', Query, self._on_query, self.core.reject)
        self.subscribe('score', Score, lambda m: self.core.on_score(m, rt.now()),
                       self.core.reject)
        self.subscribe('feedback', None, lambda text: self.core.on_text(text, rt.now()))
        self.subscribe('command', Command, self._on_command, self.core.reject)
        self._lines: 'queue.Queue[str]' = queue.Queue()
        if p['mode'] == 'terminal':
            threading.Thread(target=self._read_stdin, daemon=True).start()
            rt.create_timer(0.05, self._on_lines)
        rt.add_on_set_parameter(self._on_parameter)
        self.count_refused_parameters(self.core.reject)
        self.publish('status', self.core.status())
        rt.logger.info(f'feedback ready: mode={p["mode"]} backend={rt.backend}')

    def _on_query(self, msg: Query):
        out = self.core.on_query(msg, self.rt.now())
        if self.core.config.mode == 'terminal' and self.core.open_query is not None:
            print(self.core.prompt(), end='', flush=True)
        elif self.core.config.mode == 'topic' and self.core.open_query is not None:
            self.rt.logger.info(self.core.prompt() + '(answer: pf-say new|best|tie|skip)')
        return out

    def _on_parameter(self, name: str, value) -> Optional[str]:
        """Apply a live parameter change (the scripted user's competence)."""
        if name == 'competence':
            self.core.config.competence = value
            self.core.user.competence = float(value)
        return None

    def _on_command(self, msg: Command):
        if stop_requested(self.rt, msg):
            return []
        return self.core.on_command(msg)

    def _read_stdin(self) -> None:
        for line in sys.stdin:
            self._lines.put(line)

    def _on_lines(self) -> None:
        while not self._lines.empty():
            out = self.core.on_text(self._lines.get(), self.rt.now(), topic='terminal')
            self.publish_all(out)
            if self.core.last_rejection and out and out[0][0] == 'status':
                print(f'not taken: {self.core.last_rejection}', flush=True)


def main(args: Optional[List[str]] = None) -> int:
    return run_node('feedback', FeedbackNode, args)


if __name__ == '__main__':
    sys.exit(main())
