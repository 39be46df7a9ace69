"""Counting refused inputs: every node core reports them in /pf/status by topic and reason."""
from typing import Any, Dict, List, Tuple


class RejectionCounter:
    """
    Mixin for node cores: count refused inputs as 'topic:reason' and report them.

    The core provides ``status()``; ``reject()`` is the error callback its shell gives the
    runtime for undecodable messages, and what its own handlers return on refused input.
    """

    rejected: Dict[str, int]
    last_rejection: str

    def clear_rejections(self) -> None:
        """Start counting afresh (a new node, or a reset)."""
        self.rejected = {}
        self.last_rejection = ''

    def reject(self, topic: str, reason: str, detail: str = '') -> List[Tuple[str, Any]]:
        """Count one refused input and return the status to publish."""
        key = f'{topic}:{reason}'
        self.rejected[key] = self.rejected.get(key, 0) + 1
        self.last_rejection = f'{key}: {detail}' if detail else key
        return [('status', self.status())]

    def rejection_fields(self) -> Dict[str, Any]:
        """Return the Status fields that report refused inputs."""
        return {'rejected': dict(self.rejected), 'rejected_total': sum(self.rejected.values()),
                'last_rejection': self.last_rejection}

    def status(self) -> Any:  # provided by the core
        raise NotImplementedError
