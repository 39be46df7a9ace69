"""
The feedback node's core: turns answers into strict ``Preference`` messages.

Modes:

- ``scripted``: an emulated user of competence M_E answers every query from the hidden true
  utilities on ``/pf/score`` (the paper's experimental protocol).
- ``topic``: a person's lenient text on ``/pf/feedback`` (``new``, ``best``, ``tie``, ``skip``,
  ``1``, ``0``, optionally ``#<query id>``) is bound to the open query.
- ``terminal``: single keys at the node's own terminal (``pf_ros.terminal``), or lines when
  stdin is not a terminal.

Each query is answered at most once; text that cannot be read, names an unknown or stale
query, or arrives when no query is open is refused with a reason and counted. ``undo``
retracts the last answer this node gave: it sends ``Preference(winner='undo')`` for that
query, which the learner re-opens (the re-published query is then asked again).
"""
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Set, Tuple

import numpy as np

from pf_msgs_py import Command, MessageError, parse_feedback, Preference, Query, Score, Status
from pf_msgs_py.schemas import UNDO
from pf_ros.noise import ScriptedUser
from pf_ros.rejections import RejectionCounter

Out = List[Tuple[str, Any]]
MODES = ('scripted', 'topic', 'terminal')


@dataclass
class FeedbackConfig:
    """Feedback parameters; documented in config/*.yaml."""

    mode: str = 'scripted'
    competence: float = 0.25   # M_E of the scripted user
    seed: int = 0


class FeedbackCore(RejectionCounter):
    """Binds answers to queries; one answer per query."""

    def __init__(self, config: FeedbackConfig, node_name: str = 'feedback'):
        if config.mode not in MODES:
            raise ValueError(f'mode must be one of {MODES}, got {config.mode!r}')
        self.config = config
        self.node_name = node_name
        self.user = ScriptedUser(config.competence, np.random.default_rng(config.seed))
        self.utilities: Dict[Tuple[str, int], float] = {}  # (session, policy id)
        self.open_query: Optional[Query] = None
        self.asked_at = 0.0
        self.answered: Set[int] = set()
        self.seen: Set[int] = set()
        self.history: List[int] = []  # query ids answered by this node, oldest first
        self.session = ''
        self.clear_rejections()
        self.n_answers = 0

    def status(self) -> Status:
        q = self.open_query
        return Status(node=self.node_name, state='waiting_answer' if q else 'idle',
                      n_answers=self.n_answers, open_query_id=q.query_id if q else None,
                      session=self.session, **self.rejection_fields())

    def prompt(self) -> str:
        """Return what a person is asked for the open query."""
        q = self.open_query
        if q is None:
            return 'no open query'
        return (f'query #{q.query_id}: is demonstration {q.new_policy_id} (new) better than '
                f'{q.best_policy_id} (best so far)? [new/best/tie/skip] ')

    # -- inputs --------------------------------------------------------------------------
    def on_query(self, msg: Query, now: float) -> Out:
        if msg.session != self.session:  # a new (or reset) session: its ids start again
            self.answered.clear()
            self.seen.clear()
            self.history.clear()
            self.session = msg.session
        if msg.query_id in self.answered or msg.query_id in self.seen:
            return []  # a re-delivered query (latched topic): already handled
        self.seen.add(msg.query_id)
        self.open_query = msg
        self.asked_at = now
        return self._scripted_answer(now)

    def on_score(self, msg: Score, now: float) -> Out:
        if msg.subject != 'demonstration':
            return []
        self.utilities[(msg.session, msg.policy_id)] = msg.true_utility
        return self._scripted_answer(now)

    def _scripted_answer(self, now: float) -> Out:
        q = self.open_query
        if self.config.mode != 'scripted' or q is None:
            return []
        new_key, best_key = (q.session, q.new_policy_id), (q.session, q.best_policy_id)
        if new_key not in self.utilities or best_key not in self.utilities:
            return []  # wait for both scores
        new = self.user.prefers_new(self.utilities[new_key], self.utilities[best_key])
        return self._answer('new' if new else 'best', 'scripted', now)

    def on_text(self, text: str, now: float, topic: str = 'feedback') -> Out:
        """Take a person's answer text (topic or terminal mode)."""
        if self.config.mode == 'scripted':
            return self.reject(topic, 'scripted_mode', 'this feedback node answers by script')
        try:
            fb = parse_feedback(text)
        except MessageError as exc:
            return self.reject(topic, exc.reason, exc.detail)
        if fb.winner == UNDO:
            return self.undo(now, fb.query_id, topic)
        q = self.open_query
        if fb.query_id is not None and fb.query_id in self.answered:
            return self.reject(topic, 'duplicate_answer', f'query {fb.query_id} was answered')
        if q is None:
            return self.reject(topic, 'no_open_query', 'nothing is being asked')
        if fb.query_id is not None and fb.query_id != q.query_id:
            reason = 'stale_query' if fb.query_id < q.query_id else 'unknown_query'
            return self.reject(topic, reason, f'#{fb.query_id}; the open query is '
                                              f'#{q.query_id}')
        return self._answer(fb.winner, 'human', now)

    def undo(self, now: float, query_id: Optional[int] = None, topic: str = 'feedback') -> Out:
        """
        Retract the last answer this node gave (``query_id``, when given, must name it).

        The query and every later one are forgotten, so that the learner's re-opened query is
        asked again; the open query (if any) stays answerable until then.
        """
        if not self.history:
            return self.reject(topic, 'nothing_to_undo', 'no answer given by this node yet')
        last = self.history[-1]
        if query_id is not None and query_id != last:
            return self.reject(topic, 'not_last_answer', f'#{query_id}; only the last answer '
                                                         f'(#{last}) can be undone')
        self.history.pop()
        self.forget(last, later=True)
        pref = Preference(query_id=last, winner=UNDO, source='human', latency_s=0.0)
        return [('preference', pref), ('status', self.status())]

    def forget(self, query_id: int, later: bool = False) -> None:
        """
        Make ``query_id`` (and with ``later`` every later id) askable again.

        After an undo, or when the learner refused the answer.
        """
        drop = {q for q in self.answered | self.seen if q == query_id or (later and q > query_id)}
        self.answered -= drop
        self.seen -= drop
        if query_id in self.history and not later:
            self.history.remove(query_id)

    def _answer(self, winner: str, source: str, now: float) -> Out:
        q = self.open_query
        self.answered.add(q.query_id)
        self.history.append(q.query_id)
        self.open_query = None
        self.n_answers += 1
        pref = Preference(query_id=q.query_id, winner=winner, source=source,
                          latency_s=max(0.0, now - self.asked_at))
        return [('preference', pref), ('status', self.status())]

    def on_command(self, msg: Command) -> Out:
        if msg.command == 'reset' and msg.target in ('', self.node_name, 'feedback'):
            self.open_query = None
            return [('status', self.status())]
        return []
