"""
The person's terminal: single keys in, questions, acknowledgements and a status line out.

A pure class over decoded messages and keys (functional core): it returns what to publish
as ``(topic key, message)`` pairs and what to show as ``('say', text)``, ``('open', path)``
(a GIF for a viewer), ``('picture', (new_path, best_path, titles))`` (the two runs' text the
executor wrote beside their GIFs, shown side by side where both exist), ``('replay', (new_id,
best_id))`` (a live replay) and ``('quit', None)``.
The tty, the viewer and the clock are the shell's (``pf_ros.terminal_io``, ``feedback_node``).

An answer is shown as *taken* only when the learner's ``Status`` shows it (its answer count
or open query changed); a refusal is shown with the learner's reason and the question is
asked again. Quitting waits for the learner to take a pending answer, so none is lost.
"""
from dataclasses import dataclass
import os
from typing import Any, Dict, List, Optional, Tuple

from pf_msgs_py import (
    BestPolicy, Candidate, Demonstration, MessageError, parse_feedback, Query, Score, Status,
)
from pf_ros.feedback_core import FeedbackCore

Out = List[Tuple[str, Any]]

#: key -> answer word given to the feedback core
ANSWER_KEYS = {'n': 'new', 'b': 'best', 't': 'tie', 's': 'skip'}
#: words (line mode, pf-say) -> key
WORD_KEYS = {'new': 'n', 'best': 'b', 'tie': 't', 'skip': 's', 'undo': 'u', 'replay': 'r',
             'quit': 'q', 'exit': 'q', '1': 'n', '0': 'b', 'help': 'h', '?': 'h'}
WORDS = {'new': 'NEW is better', 'best': 'BEST stays', 'tie': 'a tie', 'skip': 'skipped'}
HELP = ('keys: n new is better | b best stays | t tie | s skip | u undo last answer | '
        'r replay | q quit')
SPINNER = '|/-\\'
#: seconds without an acknowledgement before the person is told
ACK_PATIENCE_S = 10.0


def pair_gif_path(frames_path: str, new_id: int, best_id: int) -> str:
    """Where the executor writes the side-by-side GIF of a query (new left, best right)."""
    return os.path.join(os.path.dirname(frames_path), f'pair_{new_id}_{best_id}.gif')


def side_by_side_text(left: str, right: str, titles: Tuple[str, str], gap: int = 8,
                      columns: int = 120) -> str:
    """
    Return two text pictures side by side under their titles (new left, best right).

    A last paragraph (after a blank line) that the two share, a legend, is shown once, below
    both; pictures too wide to stand side by side in the columns are shown one above the other.
    """
    left, right = left.rstrip('\n'), right.rstrip('\n')
    footer: List[str] = []
    if '\n\n' in left and left.rsplit('\n\n', 1)[1] == right.rsplit('\n\n', 1)[-1]:
        left, legend = left.rsplit('\n\n', 1)
        right = right.rsplit('\n\n', 1)[0]
        footer = [''] + legend.split('\n')
    a, b = [titles[0]] + left.split('\n'), [titles[1]] + right.split('\n')
    if max(map(len, a)) + gap + max(map(len, b)) > columns:
        return '\n'.join(a + b + footer)
    n = max(len(a), len(b))
    a, b = a + [''] * (n - len(a)), b + [''] * (n - len(b))
    width = max(len(line) for line in a) + gap
    return '\n'.join([f'{x:<{width}}{y}'.rstrip() for x, y in zip(a, b)] + footer)


@dataclass
class Pending:
    """An answer (or undo) sent to the learner, not yet acknowledged by its status."""

    query: Optional[Query]
    query_id: int
    winner: str
    before: Optional[Tuple[int, int, Optional[int]]]  # learner (answers, rejected, open id)
    sent_at: float
    warned: bool = False


class TerminalUI:
    """Key-driven teaching session over a :class:`FeedbackCore` in terminal mode."""

    def __init__(self, core: FeedbackCore, learner: str = 'learner',
                 executor: str = 'executor', render_dir: str = ''):
        self.core = core
        self.render_dir = render_dir  # the executor's: where the GIFs are (also on resume)
        self.learner, self.executor = learner, executor
        self.statuses: Dict[str, Status] = {}
        self.frames: Dict[int, str] = {}  # policy id -> rendered GIF
        self.demonstrating: Optional[Tuple[int, float]] = None  # policy id, since
        self.vector_policies = False  # a continuous world's: the belief names features
        self.recommendation: Optional[Score] = None
        self.pending: Optional[Pending] = None
        self.quitting = False
        self.taken = 0  # answers (and undos) acknowledged in this run
        self._told_resumed = False
        self._ticks = 0
        self._asked: Optional[Query] = None

    # -- messages ------------------------------------------------------------------------
    def on_query(self, msg: Query, now: float) -> Out:
        """Ask a query from the learner (once per opening)."""
        before = self.core.open_query
        return self.opened(self.core.on_query(msg, now), before)

    def opened(self, out: Out, before: Optional[Query]) -> Out:
        """
        Return what a core step gave, and the question when it opened a query.

        ``before``: the open query before that step (None: any open query that is not
        being asked yet counts as new).
        """
        q = self.core.open_query
        if q is None or q is before or (before is None and q is self._asked):
            return out
        self.demonstrating = None
        return out + self._ask(q)

    def _ask(self, q: Query) -> Out:
        self._asked = q
        lines = [f'\n== query #{q.query_id} ==  Is the NEW demonstration (policy '
                 f'{q.new_policy_id}) better than the BEST so far (policy {q.best_policy_id})?']
        out: Out = []
        gif = self.pair_gif(q)
        if gif:
            lines.append(f'   side by side (new left, best right): {gif}')
            out.append(('open', gif))
        lines.append('   ' + HELP)
        return [('say', '\n'.join(lines))] + self.pictures(q, gif) + out

    @staticmethod
    def pictures(q: Query, gif: str) -> Out:
        """Return the query's texts to show side by side, beside its pair GIF (if rendered)."""
        if not gif:
            return []
        folder = os.path.dirname(gif)
        paths = tuple(os.path.join(folder, f'policy_{i}.txt')
                      for i in (q.new_policy_id, q.best_policy_id))
        return [('picture', paths + ((f'NEW (policy {q.new_policy_id})',
                                      f'BEST so far (policy {q.best_policy_id})'),))]

    def pair_gif(self, q: Query) -> str:
        """Return the side-by-side GIF of a query, when the demonstrations were rendered."""
        path = self.frames.get(q.new_policy_id) or self.frames.get(q.best_policy_id)
        if self.render_dir:
            path = os.path.join(self.render_dir, f'policy_{q.new_policy_id}.gif')
        return pair_gif_path(path, q.new_policy_id, q.best_policy_id) if path else ''

    def on_status(self, msg: Status, now: float) -> Out:
        """
        Any node's status; the learner's acknowledges (or refuses) what was sent.

        It also confirms held queries (FeedbackCore.on_learner_status).
        """
        self.statuses[msg.node] = msg
        before = self.core.open_query
        out = self.opened(self.core.on_learner_status(msg, now), before)
        if msg.node != self.learner:
            return out
        if not self._told_resumed and msg.state != 'waiting_world':  # the session is loaded
            self._told_resumed = True
            if msg.n_answers > 0 and not self.core.history:
                out.append(('say', f'resumed session {msg.session}: {msg.n_answers} answers '
                                   'already stored'))
        p = self.pending
        if p is None:
            return out
        answers, rejected, open_id = _key(msg)
        if p.before is not None and rejected > p.before[1]:
            self.pending = None
            self._refused(p)
            out.append(('say', f'NOT taken by the learner: {msg.last_rejection}'))
            if p.query is not None and p.winner != 'undo':
                out += self._ask(p.query)
        elif p.before is None or answers != p.before[0] or open_id != p.before[2]:
            self.pending = None
            self.taken += 1
            if p.winner == 'undo':
                out.append(('say', f'undone: your answer to query #{p.query_id} is retracted '
                                   f'({answers} answers stand); it will be asked again'))
            else:
                out.append(('say', f'taken: query #{p.query_id}: {WORDS[p.winner]} '
                                   f'({answers} answers stored)'))
        if self.quitting and self.pending is None:
            out.append(('quit', None))
        return out

    def _refused(self, p: Pending) -> None:
        """Undo the core's bookkeeping of a refused answer, so it can be given again."""
        if p.winner == 'undo':
            self.core.history.append(p.query_id)
            self.core.answered.add(p.query_id)
            self.core.seen.add(p.query_id)
        else:
            self.core.forget(p.query_id)
            self.core.open_query = p.query
            self.core.seen.add(p.query_id)

    def on_demonstration(self, msg: Demonstration) -> Out:
        if msg.frames_path:
            self.frames[msg.policy_id] = msg.frames_path
        if self.demonstrating and self.demonstrating[0] == msg.policy_id:
            self.demonstrating = None
        return []

    def on_candidate(self, msg: Candidate, now: float) -> Out:
        self.demonstrating = (msg.policy_id, now)
        self.vector_policies = msg.kind == 'vector'  # features of a motion, not of states
        return []

    def on_best_policy(self, msg: BestPolicy) -> Out:
        """Take the recommendation's kind (what the belief's weights are of)."""
        self.vector_policies = msg.kind == 'vector'
        return []

    def on_score(self, msg: Score) -> Out:
        if msg.subject == 'recommendation' and msg.normalised is not None:
            self.recommendation = msg
        return []

    # -- the person ----------------------------------------------------------------------
    def on_text(self, text: str, now: float, topic: str = 'terminal') -> Out:
        """
        Take a line (no tty) or pf/feedback text.

        A key word, or an answer as ``pf-say`` takes it (``best #12``); an answer naming
        another query is refused, with the reason.
        """
        k = text.strip().lower()
        if k in WORD_KEYS or len(k) <= 1:
            return self.on_key(k, now, topic)
        try:
            fb = parse_feedback(k)
        except MessageError as exc:
            return self.core.reject(topic, exc.reason, exc.detail) + [
                ('say', f'not understood: {exc.detail}')]
        q = self.core.open_query
        if fb.winner != 'undo' and fb.query_id is not None and (
                q is None or q.query_id != fb.query_id):
            out = self.core.on_text(k, now, topic)
            return out + [('say', f'not sent: {self.core.last_rejection}')]
        if fb.winner == 'undo':
            return self._undo(now, topic, fb.query_id)
        return self.on_key(WORD_KEYS[fb.winner], now, topic)

    def on_key(self, key: str, now: float, topic: str = 'terminal') -> Out:
        """One key from the person (a word too: see :meth:`on_text`)."""
        k = key.strip().lower()
        word = WORD_KEYS.get(k, k)
        if word in ANSWER_KEYS:
            return self._answer(ANSWER_KEYS[word], now, topic)
        if word == 'u':
            return self._undo(now, topic)
        if word == 'r':
            q = self.core.open_query
            if q is None:
                return [('say', 'nothing to replay: no question is open')]
            text = f'replaying policy {q.new_policy_id} (new) and {q.best_policy_id} (best)'
            gif = self.pair_gif(q)
            out: Out = [('say', text)] + self.pictures(q, gif)
            return out + ([('open', gif)] if gif else []) + [
                ('replay', (q.new_policy_id, q.best_policy_id))]
        if word == 'q':
            self.quitting = True
            if self.pending is not None:
                return [('say', 'quitting once the learner has stored your last answer '
                                '(Ctrl-C again quits without waiting)')]
            return [('say', 'bye: every answer given is stored'), ('quit', None)]
        if word in ('h', '', '\n'):
            return [('say', HELP)]
        return self.core.reject(topic, 'bad_feedback', f'unknown key {key.strip()!r}') + [
            ('say', f'unknown key {key.strip()!r}; {HELP}')]

    def _learner_key(self) -> Optional[Tuple[int, int, Optional[int]]]:
        st = self.statuses.get(self.learner)
        return None if st is None else _key(st)

    def _answer(self, winner: str, now: float, topic: str = 'terminal') -> Out:
        if self.pending is not None:
            return [('say', 'wait: the learner has not taken your last answer yet')]
        q = self.core.open_query
        if q is None:
            return [('say', 'no question is open yet; ' + self.activity(now))]
        out = self.core.on_text(winner, now, topic=topic)
        if not any(k == 'preference' for k, _ in out):
            return out + [('say', f'not sent: {self.core.last_rejection}')]
        self.pending = Pending(q, q.query_id, winner, self._learner_key(), now)
        return out + [('say', f'{_sent(topic)}: query #{q.query_id}: {WORDS[winner]} ...')]

    def _undo(self, now: float, topic: str = 'terminal', query_id: Optional[int] = None) -> Out:
        if self.pending is not None:
            return [('say', 'wait: the learner has not taken your last answer yet')]
        out = self.core.undo(now, query_id, topic=topic)
        undone = [m.query_id for k, m in out if k == 'preference']
        if not undone:
            return out + [('say', f'nothing to undo: {self.core.last_rejection}')]
        last = undone[0]
        self.pending = Pending(None, last, 'undo', self._learner_key(), now)
        return out + [('say', f'{_sent(topic)}: undo your answer to query #{last} ...')]

    # -- the clock -----------------------------------------------------------------------
    def tick(self, now: float) -> Out:
        """Periodic: warn once when an acknowledgement is late."""
        p = self.pending
        if p is not None and not p.warned and now - p.sent_at > ACK_PATIENCE_S:
            p.warned = True
            return [('say', f'the learner has not acknowledged query #{p.query_id} after '
                            f'{ACK_PATIENCE_S:.0f} s (is it running?); still waiting')]
        return []

    def activity(self, now: float) -> str:
        """Say what is happening right now, in a few words."""
        spin = SPINNER[self._ticks % len(SPINNER)]
        learner = self.statuses.get(self.learner)
        executor = self.statuses.get(self.executor)
        if self.pending is not None:
            return f'{spin} the learner is storing your answer'
        if self.demonstrating is not None:
            pid, since = self.demonstrating
            return f'{spin} the robot is demonstrating policy {pid} ({now - since:.0f} s)'
        if learner is None:
            return f'{spin} waiting for the learner'
        if learner.state == 'waiting_world' and learner.last_rejection.startswith(
                'transitions:'):
            return f'the learner refuses the world described: {learner.last_rejection[:200]}'
        if learner.state == 'waiting_world':
            what = executor.state if executor is not None else 'not seen yet'
            if executor is not None and executor.progress is not None:
                what += f' {100 * executor.progress:.0f}%'
            return f'{spin} the robot is exploring its moves for the learner (executor: {what})'
        if self.core.open_query is not None:
            return 'your turn'
        return f'{spin} the learner is choosing the next demonstration'

    def status_line(self, now: float) -> str:
        """
        Return the one status line.

        Answers, what is happening, the recommendation's estimated quality and the learner's
        belief (its largest weight, with spread, and the noise estimate).
        """
        self._ticks += 1
        st = self.statuses.get(self.learner)
        parts = [f'{st.n_answers if st else "?"} answers', self.activity(now)]
        if self.recommendation is not None:
            parts.append(f'recommendation {self.recommendation.normalised:.2f} of optimum')
        elif st is not None and st.best_policy_id is not None:
            parts.append(f'best: policy {st.best_policy_id}')
        if st is not None and st.w_mean:
            i = max(range(len(st.w_mean)), key=lambda j: st.w_mean[j])
            spread = st.w_spread[i] if i < len(st.w_spread) else float('nan')
            what = 'feature' if self.vector_policies else 'state'
            belief = f'belief: {what} {i} best (w {st.w_mean[i]:+.2f} +- {spread:.2f})'
            if st.noise_estimate is not None:
                belief += f', noise M {st.noise_estimate:.2f}'
            parts.append(belief)
        return ' | '.join(parts)

    def ready_to_quit(self) -> bool:
        return self.quitting and self.pending is None


def _sent(topic: str) -> str:
    """Return how an answer sent on is shown: the person's keys, or another terminal's."""
    return 'sent' if topic == 'terminal' else 'sent from pf-say (pf/feedback)'


def _key(st: Status) -> Tuple[int, int, Optional[int]]:
    return st.n_answers, st.rejected_total, st.open_query_id
