"""
Which executor runs the pending candidate: several robots or simulation workers, one learner.

Executors make themselves known by describing the world (Transitions) and by the
demonstrations they return. The pending candidate goes to one of them; when its
demonstration does not come back within the timeout, that executor is suspected dead and the
candidate goes to the next one (or to the same one again when it is the only one), so a dead
executor's work is taken over and a lost candidate is re-sent.
"""
from typing import Dict, List, Optional, Tuple


class Dispatcher:
    """Assign the pending candidate to an executor; reassign it when it is overdue."""

    def __init__(self, timeout_s: float):
        if not timeout_s >= 0:
            raise ValueError(f'demonstration timeout must be >= 0 s, got {timeout_s!r}')
        self.timeout_s = float(timeout_s)
        self.last_seen: Dict[str, float] = {}
        self.suspects: set = set()
        self.assignment: Optional[Tuple[int, str, float]] = None  # policy id, executor, sent
        self.reassigned = 0

    @property
    def executors(self) -> List[str]:
        """Known executors, in name order."""
        return sorted(self.last_seen)

    def seen(self, name: str, now: float) -> None:
        """Note that an executor is alive (it described the world or returned a run)."""
        if name:
            self.last_seen[name] = now
            self.suspects.discard(name)

    def assign(self, policy_id: int, now: float) -> str:
        """Return the executor asked to run policy_id ('' = any, when none is known)."""
        if self.assignment is not None and self.assignment[0] == policy_id:
            return self.assignment[1]
        name = self._choose(after=None)
        self.assignment = (int(policy_id), name, now)
        return name

    def overdue(self, now: float) -> bool:
        """Tell whether the assigned demonstration is later than the timeout (0: never)."""
        return (self.assignment is not None and self.timeout_s > 0
                and now - self.assignment[2] > self.timeout_s)

    def reassign(self, now: float) -> str:
        """Suspect the assigned executor and give its candidate to the next one."""
        policy_id, late, _ = self.assignment
        if late:
            self.suspects.add(late)
        name = self._choose(after=late)
        self.assignment = (policy_id, name, now)
        self.reassigned += 1
        return name

    def done(self, policy_id: int, executor: str, now: float) -> None:
        """Note the demonstration of policy_id, run by executor."""
        self.seen(executor, now)
        if self.assignment is not None and self.assignment[0] == policy_id:
            self.assignment = None

    def _choose(self, after: Optional[str]) -> str:
        names = self.executors
        if not names:
            return ''
        live = [n for n in names if n not in self.suspects] or names
        if after is None or after not in names:
            return live[0]
        later = [n for n in live if n > after]
        return (later or live)[0]
