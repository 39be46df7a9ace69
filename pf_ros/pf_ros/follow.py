"""
Following the learner: the nodes that serve it act on what its ``pf/status`` says.

The learner publishes its status (transient local) after every event: its session, the open
query, the candidate whose demonstration it waits for, the answers stored. A node that serves
it (the feedback node, an executor) holds what it receives (a query, a candidate) until the
learner's status confirms it current. So a restarted node never acts on a stale latched
sample (an answered query, a demonstrated candidate), a message of another session (forged,
or a second session on the same domain) is refused, and a message that overtakes the
learner's status is held, not dropped. A held item that is neither confirmed nor refused
within ``hold_s`` is refused with its reason (``other_session``, ``no_learner`` or
``unconfirmed``); at most ``MAX_HELD`` wait at a time (``too_many_held`` beyond).
"""
from typing import Any, Callable, Dict, Hashable, List, Optional, Tuple

from pf_msgs_py import Status

#: seconds an unconfirmed message waits for the learner's status
HOLD_S = 10.0
#: messages held at a time
MAX_HELD = 16
#: a decision on a held item: act on it now, keep waiting, or refuse it with this reason
GO, WAIT = 'go', 'wait'


class LearnerFollower:
    """The latest status of one learner, and the messages held until it confirms them."""

    def __init__(self, learner: str = 'learner', hold_s: float = HOLD_S):
        self.learner = learner
        self.hold_s = float(hold_s)
        self.status: Optional[Status] = None
        self.held: Dict[Hashable, Tuple[Any, float]] = {}

    @property
    def session(self) -> str:
        """Return the learner's session id, empty before its first status."""
        return self.status.session if self.status is not None else ''

    def on_status(self, msg: Status) -> bool:
        """Take a status of any node; return True when it is the learner's."""
        if msg.node != self.learner:
            return False
        self.status = msg
        return True

    def hold(self, key: Hashable, item: Any, now: float) -> Optional[str]:
        """Hold ``item`` under ``key`` (a re-delivery keeps its first time); or say why not."""
        if key in self.held:
            self.held[key] = (item, self.held[key][1])
            return None
        if len(self.held) >= MAX_HELD:
            return 'too_many_held'
        self.held[key] = (item, now)
        return None

    def review(self, now: float, decide: Callable[[Any, Status], str],
               act: Callable[[Any], List[Any]],
               refuse: Callable[[Any, str, str], List[Any]]) -> List[Any]:
        """
        Decide on every held item; return what acting on it or refusing it gives.

        ``decide(item, status)`` is called with the learner's status of the item's session
        (``item.session``) and returns GO, WAIT or a refusal reason; without such a status
        the item waits. ``act(item)`` and ``refuse(item, reason, detail)`` return what to
        publish.
        """
        out: List[Any] = []
        for key, (item, since) in list(self.held.items()):
            st = self.status
            verdict = WAIT
            if st is not None and st.session == item.session:
                verdict = decide(item, st)
            if verdict == WAIT and now - since >= self.hold_s:
                if st is None:
                    verdict, detail = 'no_learner', f'no status of {self.learner!r} came'
                elif st.session != item.session:
                    verdict, detail = 'other_session', (f'{item.session!r}; this session is '
                                                        f'{st.session!r}')
                else:
                    verdict, detail = 'unconfirmed', "the learner's status never named it"
                detail += f' within {self.hold_s:g} s'
            else:
                detail = 'the learner is past it'
            if verdict == WAIT:
                continue
            del self.held[key]
            out += act(item) if verdict == GO else refuse(item, verdict, detail)
        return out
