"""
The ``feedback`` node: answers from a script, from pf/feedback text, or from a terminal.

Subscribes pf/query, pf/score (scripted mode), pf/feedback, pf/command and pf/status (the
learner's confirms queries, see ``pf_ros.follow``); publishes pf/preference and pf/status. In
terminal mode (``pf_ros.terminal``) it also reads pf/demonstration and pf/candidate to show
the person what is going on, and reads single keys from its tty (lines when stdin is not a
tty).
Run: ``ros2 run pf_ros feedback --ros-args -p mode:=topic`` or
``pf-feedback [--transport dds] --ros-args -p mode:=scripted -p competence:=0.25``.
"""
import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
from typing import Dict, List, Optional, Tuple

from pf_msgs_py import (BestPolicy, Candidate, Command, Demonstration, Query, Score, Status,
                        to_dict)
from pf_ros.feedback_core import FeedbackConfig, FeedbackCore, MODES
from pf_ros.graph import declare, NodeShell, Out, run_node, stop_requested
from pf_ros.runtime import Runtime
from pf_ros.runtime.parameters import ParamSpec
from pf_ros.terminal import side_by_side_text, TerminalUI
from pf_ros.terminal_io import has_display, KeyReader, open_file, read_picture, Screen

#: Declared parameters and their descriptors.
PARAMS = {
    'mode': ParamSpec('scripted', 'where answers come from: scripted (pf/score), topic '
                      '(pf/feedback text) or terminal (single keys at its tty)', choices=MODES),
    'competence': ParamSpec(0.25, 'M_E of the scripted user; live', read_only=False,
                            low=1e-6, high=100.0),
    'seed': ParamSpec(0, 'scripted user random seed', low=0, high=2 ** 31 - 1),
    'learner': ParamSpec('learner', 'the node whose status confirms a query before it is '
                         'asked (and, in terminal mode, acknowledges an answer)'),
    'quit_wait_s': ParamSpec(15.0, 'terminal mode: seconds quitting waits for an answer in '
                             'flight', low=0.0, high=3600.0),
    'render_dir': ParamSpec('', "terminal mode: the executor's render_dir (the GIFs to show)"),
}
DEFAULTS = {name: spec.default for name, spec in PARAMS.items()}
#: terminal mode: how long a question's side-by-side GIF may take to appear before opening
OPEN_WAIT_S = 20.0
#: Exit status of a terminal session ended by Ctrl-C (128 + SIGINT, as a shell reports it).
INTERRUPTED_STATUS = 130


class FeedbackNode(NodeShell):
    """Shell around :class:`FeedbackCore`; in terminal mode a thread reads stdin."""

    def __init__(self, rt: Runtime):
        super().__init__(rt)
        p = declare(rt, PARAMS)
        self.quit_wait_s = float(p.pop('quit_wait_s'))
        learner, render_dir = p.pop('learner'), p.pop('render_dir')
        self.core = FeedbackCore(FeedbackConfig(**p), node_name=rt.node_name, learner=learner)
        self.advertise('preference', 'status')
        self.ui: Optional[TerminalUI] = None
        if p['mode'] == 'terminal':
            self.ui = TerminalUI(self.core, learner=learner, render_dir=render_dir)
            self.screen = Screen()
            self.keys = KeyReader().start()
            self.candidates: Dict[int, Candidate] = {}
            self._to_open: Dict[str, float] = {}
            self._unsent: Out = []
            ui = self.ui
            self.subscribe('demonstration', Demonstration,
                           lambda m: self._show(ui.on_demonstration(m)))
            self.subscribe('candidate', Candidate, self._on_candidate)
            # the recommendation's kind: a resumed session shows no candidate before its query
            self.subscribe('best_policy', BestPolicy, ui.on_best_policy)
            rt.create_timer(0.1, self._on_tick)
            self.screen.say('PF teaching session: the robot shows demonstrations, you say '
                            'whether the new one is better than the best so far.\n'
                            + ('single keys: ' if self.keys.raw else 'one word a line: ')
                            + 'n new | b best | t tie | s skip | u undo | r replay | q quit')
        else:
            rt.create_timer(0.5, lambda: self.publish_all(self._opened(
                lambda: self.core.tick(self.rt.now()))))
        self.subscribe('status', Status, self._on_status, self.core.reject)
        self.subscribe('query', Query, self._on_query, self.core.reject)
        self.subscribe('score', Score, self._on_score, self.core.reject)
        self.subscribe('feedback', None, self._on_feedback_text)
        self.subscribe('command', Command, self._on_command, self.core.reject)
        rt.add_on_set_parameter(self._on_parameter)
        self.count_refused_parameters(self.core.reject)
        self.publish('status', self.core.status())
        rt.logger.info(f'feedback ready: mode={p["mode"]} backend={rt.backend}')

    def _on_query(self, msg: Query):
        if self.ui is not None:
            return self._show(self.ui.on_query(msg, self.rt.now()))
        return self._opened(lambda: self.core.on_query(msg, self.rt.now()))

    def _on_status(self, msg: Status):
        """Any node's status: the learner's confirms queries (see FeedbackCore)."""
        if self.ui is not None:
            return self._show(self.ui.on_status(msg, self.rt.now()))
        return self._opened(lambda: self.core.on_learner_status(msg, self.rt.now()))

    def _opened(self, step) -> Out:
        """Run a core step; in topic mode, log the prompt of a query it opened."""
        before = self.core.open_query
        out = step()
        q = self.core.open_query
        if self.core.config.mode == 'topic' and q is not None and q is not before:
            self.rt.logger.info(self.core.prompt() + '(answer: pf-say new|best|tie|skip)')
        return out

    def _on_feedback_text(self, text: str):
        """
        Take pf/feedback text (pf-say).

        In terminal mode it is shown and handled like the person's own keys, so that the
        terminal acknowledges it too.
        """
        if self.ui is None:
            return self.core.on_text(text, self.rt.now())
        self.screen.say(f'from another terminal (pf-say): {text.strip()[:40]}')
        return self._show(self.ui.on_text(text, self.rt.now(), topic='feedback'))

    def _on_score(self, msg: Score):
        if self.ui is not None:
            self.ui.on_score(msg)
        return self.core.on_score(msg, self.rt.now())

    def _on_candidate(self, msg: Candidate):
        self.candidates[msg.policy_id] = msg
        return self._show(self.ui.on_candidate(msg, self.rt.now()))

    # -- terminal mode: the effects of the UI core --------------------------------------
    def _show(self, out: Out) -> Out:
        """
        Carry out the UI's effects in order, publishing as they come.

        So "sent" is shown after the message left; what a Ctrl-C interrupted is sent by
        close().
        """
        self._unsent = [(k, v) for k, v in out if k in ('preference', 'status')]
        for key, value in out:
            if key in ('preference', 'status'):
                self.publish(key, value)
                self._unsent.pop(0)
            elif key == 'say':
                self.screen.say(value)
            elif key == 'open':
                self._to_open[value] = time.monotonic() + OPEN_WAIT_S
            elif key == 'picture':
                self._picture(*value)
            elif key == 'replay':
                self._replay(*value)
            elif key == 'quit':
                self.rt.request_shutdown()
        return []

    def _on_tick(self) -> None:
        now = self.rt.now()
        for key in self.keys.take():
            self._show(self.ui.on_text(key, now))
        if self.keys.closed and not self.keys.raw and not self.ui.quitting:
            self._show(self.ui.on_key('q', now))  # end of piped input
        self._show(self.ui.tick(now))
        self._show(self.ui.opened(self.core.tick(now), None))
        for path, deadline in list(self._to_open.items()):
            if os.path.exists(path) or time.monotonic() > deadline:
                del self._to_open[path]
                open_file(path)
        self.screen.status(self.ui.status_line(now))

    def _picture(self, new_path: str, best_path: str, titles: Tuple[str, str]) -> None:
        """Show two demonstrations' text maps side by side (only where both were written)."""
        texts = [read_picture(p) for p in (new_path, best_path)]
        if None not in texts:  # else not rendered as text (or elsewhere): the GIF is all
            columns = shutil.get_terminal_size((120, 24)).columns
            self.screen.say(side_by_side_text(texts[0], texts[1], titles, columns=columns))

    def _replay(self, new_id: int, best_id: int) -> None:
        """Replay both demonstrations live in the PyBullet GUI, when there is a display."""
        chosen = [self.candidates.get(i) for i in (new_id, best_id)]
        why = ('no display' if not has_display() else
               'policies not seen by this node' if None in chosen else
               '' if chosen[0].task.startswith('nao_') else
               f'the {chosen[0].task} has no live view')
        if why:
            self.screen.say(f'no live replay ({why}); the side-by-side GIF shows both')
            return
        fd, path = tempfile.mkstemp(prefix='pf_replay_', suffix='.json')
        with os.fdopen(fd, 'w', encoding='utf-8') as fh:
            json.dump([to_dict(c) for c in chosen], fh)
        try:
            subprocess.Popen([sys.executable, '-m', 'pf_sim_bridge.humanoid.live_replay', path],
                             stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                             stderr=subprocess.DEVNULL, start_new_session=True)
        except OSError as exc:
            self.screen.say(f'no live replay: {exc}')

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

    def exit_status(self, interrupted: bool) -> int:
        """
        Return 130 (a shell's "ended by Ctrl-C") when a terminal session was interrupted, else 0.

        Said by the process that handled the Ctrl-C, so a script running it (teach.sh) passes it
        on whatever its own shell did with the signal.
        """
        return INTERRUPTED_STATUS if interrupted and self.ui is not None else 0

    def close(self) -> None:
        """
        Wait for an answer sent but not yet taken, then give the terminal back.

        Terminal mode only: Ctrl-C or q never loses an answer.
        """
        if self.ui is None:
            return
        try:
            self.publish_all(self._unsent)  # interrupted while publishing
            self._unsent = []
            now = self.rt.now()
            for key in self.keys.take():  # keys typed before the Ctrl-C count
                self._show(self.ui.on_text(key, now))
            if self.ui.pending is not None:
                self.ui.quitting = True
                self.screen.say('waiting for the learner to store your last answer '
                                '(Ctrl-C again quits without waiting)')
                deadline = time.monotonic() + self.quit_wait_s
                while self.ui.pending is not None and time.monotonic() < deadline:
                    try:
                        self.rt.spin_once(0.05)
                    except KeyboardInterrupt:
                        raise
                    except Exception:  # noqa: B902 - a middleware already shut down (rclpy)
                        break
                    time.sleep(0.02)
                if self.ui.pending is not None:
                    self.screen.say('the learner did not confirm your last answer: it may be '
                                    'missing from the session')
            self.screen.end()
            st = self.ui.statuses.get(self.ui.learner)
            self.screen.say(f'session left with {st.n_answers if st else "?"} answers stored'
                            ' (start again on the same folder to resume)')
        except KeyboardInterrupt:
            pass
        finally:
            self.keys.restore()


def main(args: Optional[List[str]] = None) -> int:
    return run_node('feedback', FeedbackNode, args, PARAMS)


if __name__ == '__main__':
    sys.exit(main())
