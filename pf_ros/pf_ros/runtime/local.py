"""
In-process backend: a deterministic bus for fast tests of node wiring.

Delivery is asynchronous like DDS (a publish queues the sample; the receiving runtime's
``spin_once`` runs the callback) and transient-local publishers replay their last ``depth``
samples to late subscriptions. Trigger services are plain calls through the bus.
"""
import collections
import time
from typing import Any, Callable, Deque, Dict, List, Optional, Sequence, Tuple

from pf_ros.runtime.names import RemapRule
from pf_ros.runtime.port import (
    DEFAULT_QOS, MESSAGE_TYPES, Publisher, QosProfile, Runtime, STRING, TriggerCallback,
)


class LocalBus:
    """Topics shared by the runtimes of one process."""

    def __init__(self) -> None:
        self.subs: Dict[str, List['_LocalSub']] = collections.defaultdict(list)
        self.pubs: Dict[str, List['_LocalPub']] = collections.defaultdict(list)
        self.services: Dict[str, TriggerCallback] = {}
        self.delivered = 0

    def call(self, service: str, timeout_s: float = 1.0) -> Optional[Tuple[bool, str]]:
        """Call a Trigger service; None when nobody offers it."""
        cb = self.services.get(service)
        return None if cb is None else cb()


class _LocalSub:
    def __init__(self, rt: 'LocalRuntime', topic: str, callback: Callable[[str], None],
                 qos: QosProfile):
        self.rt, self.topic, self.callback, self.qos = rt, topic, callback, qos


class _LocalPub(Publisher):
    """A publisher on the in-process bus (transient local: keeps its last samples)."""

    def __init__(self, bus: LocalBus, topic: str, qos: QosProfile, msg_type: str = STRING):
        if msg_type not in MESSAGE_TYPES:
            raise ValueError(f'unknown message type {msg_type!r}')
        self.bus, self.topic, self.qos, self.msg_type = bus, topic, qos, msg_type
        self.history: Deque[str] = collections.deque(maxlen=max(1, qos.depth))

    def publish(self, data: Any) -> None:
        if self.msg_type == STRING and not isinstance(data, str):
            raise TypeError('std_msgs/String data must be str')
        if self.msg_type != STRING and not isinstance(data, dict):
            raise TypeError(f'{self.msg_type} data must be a dict')
        if self.qos.transient_local:
            self.history.append(data)
        for sub in list(self.bus.subs[self.topic]):
            sub.rt._inbox.append((sub, data))
            self.bus.delivered += 1

    def matched(self) -> int:
        return len(self.bus.subs[self.topic])


class LocalRuntime(Runtime):
    """A node on a :class:`LocalBus`."""

    backend = 'local'

    def __init__(self, node_name: str, bus: Optional[LocalBus] = None, namespace: str = '/',
                 parameters: Optional[Dict] = None, remaps: Sequence[RemapRule] = ()):
        super().__init__(node_name, namespace, parameters, remaps)
        self.bus = bus if bus is not None else LocalBus()
        self._inbox: Deque[Tuple[_LocalSub, str]] = collections.deque()
        self._mine: List[object] = []

    def create_publisher(self, topic: str, qos: QosProfile = DEFAULT_QOS,
                         msg_type: str = STRING) -> Publisher:
        name = self.resolve_topic_name(topic)
        pub = _LocalPub(self.bus, name, qos, msg_type)
        self.bus.pubs[name].append(pub)
        self._mine.append(pub)
        return pub

    def create_subscription(self, topic: str, callback: Callable[[Any], None],
                            qos: QosProfile = DEFAULT_QOS, msg_type: str = STRING) -> _LocalSub:
        name = self.resolve_topic_name(topic)
        sub = _LocalSub(self, name, callback, qos)
        self.bus.subs[name].append(sub)
        self._mine.append(sub)
        if qos.transient_local:
            for pub in self.bus.pubs[name]:
                if pub.qos.transient_local:
                    for data in list(pub.history)[-max(1, qos.depth):]:
                        self._inbox.append((sub, data))
        return sub

    def create_service(self, name: str, callback: TriggerCallback) -> bool:
        self.bus.services[self.resolve_service_name(name)] = callback
        return True

    def pending(self) -> int:
        return len(self._inbox)

    def spin_once(self, timeout_s: float = 0.0) -> None:
        wait = self._run_timers()
        if not self._inbox and timeout_s > 0:
            time.sleep(min(timeout_s, wait))
            self._run_timers()
        n = len(self._inbox)
        for _ in range(n):
            sub, data = self._inbox.popleft()
            self._guarded(sub.callback, data)

    def shutdown(self) -> None:
        self._stopped = True
        for obj in self._mine:
            for table in (self.bus.subs, self.bus.pubs):
                for lst in table.values():
                    if obj in lst:
                        lst.remove(obj)


def spin_all(runtimes: Sequence[LocalRuntime], until: Callable[[], bool],
             max_rounds: int = 100000, timeout_s: float = 60.0) -> bool:
    """Spin several local runtimes round-robin until ``until()``; return whether it held."""
    deadline = time.monotonic() + timeout_s
    for _ in range(max_rounds):
        if until():
            return True
        busy = False
        for rt in runtimes:
            busy = busy or rt.pending() > 0
            rt.spin_once(0.0)
        if time.monotonic() > deadline:
            break
        if not busy:
            time.sleep(0.001)
    return until()
