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
query, or arrives when no query is open is refused with a reason and counted. An answer
naming the next query, which overtook it, is held until it comes (or refused as ``expired``
after ``ANSWER_HOLD_S``).

Given the learner's node name (the node does), the core follows the learner's status
(``pf_ros.follow``): a query is asked only once that status names it open, so a restarted
node never re-asks an answered query from the latched ``pf/query``, and a query of another
session is refused; an answer the learner's status shows it lacks (it restarted, or the
answer was lost) is sent again. ``undo``
retracts the last answer this node gave: it sends ``Preference(winner='undo')`` for that
query, which the learner re-opens (the re-published query is then asked again).
"""
from dataclasses import dataclass
from typing import Any, Dict, List, Optional, Set, Tuple

import numpy as np

from pf_msgs_py import Command, MessageError, parse_feedback, Preference, Query, Score, Status
from pf_msgs_py.schemas import UNDO
from pf_ros.follow import GO, HOLD_S, LearnerFollower, MAX_HELD, WAIT
from pf_ros.noise import ScriptedUser
from pf_ros.rejections import RejectionCounter

Out = List[Tuple[str, Any]]
MODES = ('scripted', 'topic', 'terminal')
#: seconds an answer naming a query not yet asked waits for it
ANSWER_HOLD_S = 30.0
#: seconds before an answer the learner's status shows missing is sent again
RESEND_S = 1.5
#: answers kept for sending again
KEEP_SENT = 32


@dataclass
class FeedbackConfig:
    """Feedback parameters; documented in config/*.yaml."""

    mode: str = 'scripted'
    competence: float = 0.25   # M_E of the scripted user
    seed: int = 0


class FeedbackCore(RejectionCounter):
    """
    Binds answers to queries; one answer per query.

    ``learner``: the learner's node name, whose status confirms queries (None: every query
    is asked as it comes, a core without a learner).
    """

    def __init__(self, config: FeedbackConfig, node_name: str = 'feedback',
                 learner: Optional[str] = None, hold_s: float = HOLD_S):
        if config.mode not in MODES:
            raise ValueError(f'mode must be one of {MODES}, got {config.mode!r}')
        self.config = config
        self.node_name = node_name
        self.user = ScriptedUser(config.competence, np.random.default_rng(config.seed))
        self.utilities: Dict[Tuple[str, int], float] = {}  # (session, policy id)
        self.follower = LearnerFollower(learner, hold_s) if learner else None
        self.open_query: Optional[Query] = None
        self.asked_at = 0.0
        self.answered: Set[int] = set()
        self.seen: Set[int] = set()
        self.history: List[int] = []  # query ids answered by this node, oldest first
        self.sent: Dict[int, Tuple[Preference, float]] = {}  # query id -> answer, when sent
        self.early: Dict[int, Tuple[str, str, float]] = {}  # query id -> winner, topic, since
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

    def _new_session(self, session: str) -> None:
        """Forget the answers of the previous session: a new (or reset) one numbers afresh."""
        self.answered.clear()
        self.seen.clear()
        self.history.clear()
        self.sent.clear()
        self.early.clear()
        if self.open_query is not None and self.open_query.session != session:
            self.open_query = None
        self.session = session

    # -- inputs --------------------------------------------------------------------------
    def on_query(self, msg: Query, now: float) -> Out:
        if self.follower is None:
            return self._open(msg, now)
        if msg.session == self.session and (msg.query_id in self.answered
                                            or msg.query_id in self.seen):
            return []  # a re-delivered query (latched topic, or sent again): already handled
        refusal = self.follower.hold(('query', msg.session, msg.query_id), msg, now)
        if refusal is not None:
            return self.reject('query', refusal, f'#{msg.query_id}: {MAX_HELD} wait already')
        return self._review(now)

    def on_learner_status(self, msg: Status, now: float) -> Out:
        """
        Take any node's status; the learner's confirms held queries.

        It also shows an answer it lacks (sent again), and an open query answered
        elsewhere (closed).
        """
        if self.follower is None or not self.follower.on_status(msg):
            return []
        out: Out = []
        if msg.session and msg.session != self.session:
            self._new_session(msg.session)
            out.append(('status', self.status()))
        q = self.open_query
        if q is not None and msg.open_query_id != q.query_id and msg.n_answers > q.iteration:
            self.open_query = None  # answered by another feedback node, or withdrawn
            out.append(('status', self.status()))
        sent = self.sent.get(msg.open_query_id) if msg.open_query_id is not None else None
        if sent is not None and msg.open_query_id in self.answered and now - sent[1] >= RESEND_S:
            self.sent[msg.open_query_id] = (sent[0], now)
            out.append(('preference', sent[0]))  # the learner lacks it: it restarted
        return out + self._review(now)

    def _review(self, now: float) -> Out:
        """Ask the held queries the learner's status confirms; refuse the stale or expired."""
        return self.follower.review(
            now, self._decide, lambda q: self._open(q, now),
            lambda q, reason, detail: self.reject('query', reason, f'#{q.query_id}: {detail}'))

    @staticmethod
    def _decide(q: Query, st: Status) -> str:
        if st.open_query_id == q.query_id:
            return GO
        return 'stale_query' if st.n_answers > q.iteration else WAIT

    def _open(self, msg: Query, now: float) -> Out:
        if msg.session != self.session:  # a new (or reset) session: its ids start again
            self._new_session(msg.session)
        if msg.query_id in self.answered or msg.query_id in self.seen:
            return []  # a re-delivered query (latched topic): already handled
        self.seen.add(msg.query_id)
        self.open_query = msg
        self.asked_at = now
        early = self.early.pop(msg.query_id, None)
        if early is not None and self.config.mode != 'scripted':
            return self._answer(early[0], 'human', now)
        return self._scripted_answer(now) or [('status', self.status())]

    def tick(self, now: float) -> Out:
        """Refuse held queries and answers that waited too long."""
        out: Out = []
        for qid, (_, topic, since) in list(self.early.items()):
            if now - since >= ANSWER_HOLD_S:
                del self.early[qid]
                out += self.reject(topic, 'expired', f'the answer to #{qid} waited '
                                                     f'{ANSWER_HOLD_S:g} s for its query')
        if self.follower is not None:
            out += self._review(now)
        return out

    def on_score(self, msg: Score, now: float) -> Out:
        if msg.subject != 'demonstration':
            return []
        if self.follower is not None and self.follower.session \
                and msg.session != self.follower.session:
            return self.reject('score', 'other_session', f'{msg.session!r} for policy '
                                                         f'{msg.policy_id}')
        self.utilities[(msg.session, msg.policy_id)] = msg.true_utility
        return self._scripted_answer(now)

    def _scripted_answer(self, now: float) -> Out:
        q = self.open_query
        if self.config.mode != 'scripted' or q is None:
            return []
        new_key, best_key = (q.session, q.new_policy_id), (q.session, q.best_policy_id)
        if new_key not in self.utilities or best_key not in self.utilities:
            return []  # wait for both scores
        answer = self.user.answer(self.utilities[new_key], self.utilities[best_key])
        return self._answer(answer, 'scripted', now)

    def _next_query_id(self) -> int:
        """Return the id of the query after every one known (the one an answer may overtake)."""
        known = set(self.answered) | set(self.seen)
        if self.open_query is not None:
            known.add(self.open_query.query_id)
        st = self.follower.status if self.follower is not None else None
        if st is not None and st.session == self.session and st.open_query_id is not None:
            known.add(st.open_query_id)
        return max(known, default=0) + 1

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
        if fb.query_id is not None and (q is None or fb.query_id > q.query_id) \
                and fb.query_id == self._next_query_id():
            if fb.query_id not in self.early and len(self.early) >= MAX_HELD:
                return self.reject(topic, 'too_many_held', f'#{fb.query_id}')
            self.early[fb.query_id] = (fb.winner, topic, now)  # it overtook its query
            return [('status', self.status())]
        if q is None and fb.query_id is not None and fb.query_id > self._next_query_id():
            return self.reject(topic, 'unknown_query', f'#{fb.query_id} is beyond the next '
                                                       f'query, #{self._next_query_id()}')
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

        With none given since it started (a resumed session), the learner's last stored
        answer, which its status names. The query and every later one are forgotten, so that
        the learner's re-opened query is asked again; the open query (if any) stays
        answerable until then.
        """
        last = self.history[-1] if self.history else self._learner_last_answer()
        if last is None:
            return self.reject(topic, 'nothing_to_undo', 'no answer stored yet')
        if query_id is not None and query_id != last:
            return self.reject(topic, 'not_last_answer', f'#{query_id}; only the last answer '
                                                         f'(#{last}) can be undone')
        if self.history:
            self.history.pop()
        self.forget(last, later=True)
        pref = Preference(query_id=last, winner=UNDO, source='human', latency_s=0.0,
                          session=self.session)
        return [('preference', pref), ('status', self.status())]

    def _learner_last_answer(self) -> Optional[int]:
        """Return the query of the learner's last stored answer in this session, if known."""
        st = self.follower.status if self.follower is not None else None
        if st is None or (self.session and st.session != self.session):
            return None
        return st.last_answer_id

    def forget(self, query_id: int, later: bool = False) -> None:
        """
        Make ``query_id`` (and with ``later`` every later id) askable again.

        After an undo, or when the learner refused the answer.
        """
        drop = {q for q in self.answered | self.seen if q == query_id or (later and q > query_id)}
        self.answered -= drop
        self.seen -= drop
        for q in drop:
            self.sent.pop(q, None)
        if query_id in self.history and not later:
            self.history.remove(query_id)

    def _answer(self, winner: str, source: str, now: float) -> Out:
        q = self.open_query
        self.answered.add(q.query_id)
        self.history.append(q.query_id)
        self.open_query = None
        self.n_answers += 1
        pref = Preference(query_id=q.query_id, winner=winner, source=source,
                          latency_s=max(0.0, now - self.asked_at), session=q.session)
        self.sent[q.query_id] = (pref, now)
        while len(self.sent) > KEEP_SENT:
            del self.sent[min(self.sent)]
        return [('preference', pref), ('status', self.status())]

    def on_command(self, msg: Command) -> Out:
        """
        Reset: drop the open query, askable again (the learner sends it again until answered).

        The learner's own reset (the same command to every node) starts a new session.
        """
        if msg.command == 'reset' and msg.target in ('', self.node_name, 'feedback'):
            if self.open_query is not None:
                self.forget(self.open_query.query_id)
            self.open_query = None
            return [('status', self.status())]
        return []
