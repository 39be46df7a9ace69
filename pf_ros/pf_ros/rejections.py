"""Counting refused inputs: every node core reports them in /pf/status by topic and reason."""
from collections import deque
from typing import Any, Deque, Dict, List, Tuple

#: The first LOG_FIRST refusals of each kind are logged, then every LOG_EVERY-th (a flood of
#: bad input must not flood the log; the counters keep every one).
LOG_FIRST = 3
LOG_EVERY = 100


class RejectionCounter:
    """
    Mixin for node cores: count refused inputs as 'topic:reason' and report them.

    The core provides ``status()``; ``reject()`` is the error callback its shell gives the
    runtime for undecodable messages, and what its own handlers return on refused input.
    """

    rejected: Dict[str, int]
    last_rejection: str
    refusal_log: Deque[str]

    def clear_rejections(self) -> None:
        """Start counting afresh (a new node, or a reset)."""
        self.rejected = {}
        self.last_rejection = ''
        if not hasattr(self, 'refusal_log'):
            self.refusal_log = deque(maxlen=100)

    def reject(self, topic: str, reason: str, detail: str = '',
               log: bool = True) -> List[Tuple[str, Any]]:
        """
        Count one refused input and return the status to publish.

        log False: counted only, for a refusal its source has logged already (a parameter).
        """
        key = f'{topic}:{reason}'
        n = self.rejected[key] = self.rejected.get(key, 0) + 1
        self.last_rejection = f'{key}: {detail}' if detail else key
        if log and (n <= LOG_FIRST or n % LOG_EVERY == 0):
            more = f' ({n} so far; logging every {LOG_EVERY}th)' if n > LOG_FIRST else ''
            self.refusal_log.append(f'refused {self.last_rejection[:300]}{more}')
        return [('status', self.status())]

    def take_refusal_log(self) -> List[str]:
        """Return the refusals to log (rate-limited per kind) and forget them."""
        lines = list(self.refusal_log)
        self.refusal_log.clear()
        return lines

    def rejection_fields(self) -> Dict[str, Any]:
        """Return the Status fields that report refused inputs."""
        return {'rejected': dict(self.rejected), 'rejected_total': sum(self.rejected.values()),
                'last_rejection': self.last_rejection}

    def status(self) -> Any:  # provided by the core
        raise NotImplementedError
