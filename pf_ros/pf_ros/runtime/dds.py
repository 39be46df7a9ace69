"""
ROS 2-compatible backend over the PyPI ``cyclonedds`` package (no ROS install needed).

Follows ROS 2 Jazzy's wire conventions (see shared/reference/ros2_dds_mapping.md): topic
``/x`` is DDS topic ``rt/x`` of type ``std_msgs::msg::dds_::String_`` in XCDR1 (little
endian), QoS as rclpy's (RELIABLE, VOLATILE, KEEP_LAST 10; latched = TRANSIENT_LOCAL), the
RIHS01 type hash in endpoint USER_DATA, ``ROS_DOMAIN_ID`` as the domain, participant USER_DATA
``enclave=/;`` and a ``ros_discovery_info`` publication so that ``ros2 node list`` shows the
node. Services follow rmw_cyclonedds' request/reply layout (``rq/<name>Request``,
``rr/<name>Reply``, a ``{uint64 guid; int64 seq}`` header in the payload): std_srvs/Trigger
and the parameter services of ``dds_parameters.py``.

Note: no ``from __future__ import annotations`` here (cyclonedds-python issue 305).
"""
from dataclasses import dataclass
import os
import time
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

from cyclonedds.core import (
    DDSException, Entity, GuardCondition, InstanceState, Policy, Qos, ReadCondition, SampleState,
    ViewState, WaitSet,
)
from cyclonedds.domain import DomainParticipant
import cyclonedds.idl as idl
import cyclonedds.idl.types as types
from cyclonedds.pub import DataWriter
from cyclonedds.sub import DataReader
from cyclonedds.topic import Topic
from cyclonedds.util import duration

from pf_ros.runtime import dds_types
from pf_ros.runtime.names import RemapRule
from pf_ros.runtime.port import (
    DEFAULT_QOS, Publisher, QosProfile, Runtime, STRING, TriggerCallback,
)
from pf_ros.runtime.typehash import (
    PARTICIPANT_ENTITIES_INFO_HASH, STRING_HASH, TRIGGER_REQUEST_HASH, TRIGGER_RESPONSE_HASH,
    user_data_for,
)

U64 = 0xFFFFFFFFFFFFFFFF


@dataclass
class String(idl.IdlStruct, typename='std_msgs::msg::dds_::String_'):
    """std_msgs/msg/String as ROS 2 puts it on DDS."""

    data: str


@dataclass
class Gid(idl.IdlStruct, typename='rmw_dds_common::msg::dds_::Gid_'):
    data: types.array[types.uint8, 16]


@dataclass
class NodeEntitiesInfo(idl.IdlStruct, typename='rmw_dds_common::msg::dds_::NodeEntitiesInfo_'):
    node_namespace: types.bounded_str[256]
    node_name: types.bounded_str[256]
    reader_gid_seq: types.sequence[Gid]
    writer_gid_seq: types.sequence[Gid]


@dataclass
class ParticipantEntitiesInfo(idl.IdlStruct,
                              typename='rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_'):
    gid: Gid
    node_entities_info_seq: types.sequence[NodeEntitiesInfo]


@dataclass
class TriggerRequest(idl.IdlStruct, typename='std_srvs::srv::dds_::Trigger_Request_'):
    """Trigger request with rmw_cyclonedds' request header in front of the body."""

    client_guid: types.uint64
    sequence: types.int64
    structure_needs_at_least_one_member: types.uint8


@dataclass
class TriggerResponse(idl.IdlStruct, typename='std_srvs::srv::dds_::Trigger_Response_'):
    client_guid: types.uint64
    sequence: types.int64
    success: bool
    message: str


def message_type(msg_type: str) -> Tuple[type, str]:
    """Return the IdlStruct class and type hash of a ROS message type name."""
    if msg_type == STRING:
        return String, STRING_HASH
    try:
        return dds_types.TYPES[msg_type]
    except KeyError:
        raise ValueError(f'unknown message type {msg_type!r}') from None


def string_payload(data: str) -> bytes:
    """Return the serialized sample (encapsulation header + XCDR1 body) we put on the wire."""
    return String(data=data).serialize()


def domain_id_from_env() -> int:
    """``ROS_DOMAIN_ID`` (unset or empty: 0)."""
    raw = os.environ.get('ROS_DOMAIN_ID', '').strip()
    return int(raw) if raw else 0


def ros_qos(profile: QosProfile, type_hash: str, writer: bool) -> Qos:
    """Return the cyclonedds QoS that an rclpy endpoint with ``profile`` would use."""
    policies = [
        Policy.Reliability.Reliable(duration(seconds=1)) if profile.reliable
        else Policy.Reliability.BestEffort,
        Policy.History.KeepAll if profile.keep_all
        else Policy.History.KeepLast(max(1, profile.depth)),
        Policy.Userdata(user_data_for(type_hash)),
        Policy.DataRepresentation(use_cdrv0_representation=True),
    ]
    if profile.transient_local:
        policies += [
            Policy.Durability.TransientLocal,
            Policy.DurabilityService(cleanup_delay=0,
                                     history=Policy.History.KeepLast(max(1, profile.depth)),
                                     max_samples=-1, max_instances=-1,
                                     max_samples_per_instance=-1),
        ]
    else:
        policies.append(Policy.Durability.Volatile)
    if writer:
        policies.append(Policy.WriterDataLifecycle(autodispose=False))
    elif profile.keep_all:
        policies.append(Policy.ResourceLimits(max_samples=max(1, profile.depth),
                                              max_instances=-1,
                                              max_samples_per_instance=max(1, profile.depth)))
    return Qos(*policies)


#: what writing with a deleted writer (a node that has shut down) returns: not worth retrying
GONE = (DDSException.DDS_RETCODE_BAD_PARAMETER, DDSException.DDS_RETCODE_ALREADY_DELETED,
        DDSException.DDS_RETCODE_PRECONDITION_NOT_MET)


class _DdsPub(Publisher):
    """
    A DataWriter of one ROS topic.

    A write that a full reader holds up beyond the reliability's blocking time (a flooded
    node) is tried again up to ``WRITE_TRIES`` times, then logged as undelivered; it never
    ends the node.
    """

    WRITE_TRIES = 5

    def __init__(self, writer: DataWriter, topic: str, cls: type = String,
                 logger: Any = None):
        self.writer = writer
        self.topic = topic
        self.cls = cls
        self.logger = logger
        self.undelivered = 0

    def publish(self, data: Any) -> None:
        if self.cls is String:
            if not isinstance(data, str):
                raise TypeError('std_msgs/String data must be str')
            sample = String(data=data)
        else:
            sample = dds_types.to_struct(self.cls, data)
        why = f'a reader stayed full for {self.WRITE_TRIES} s'
        for _ in range(self.WRITE_TRIES):
            try:
                self.writer.write(sample)
                return
            except DDSException as exc:
                if exc.code in GONE:
                    why = 'the node has shut down'
                    break
                # else timed out: a reader's history is full; it may drain meanwhile
        self.undelivered += 1
        if self.logger is not None:
            self.logger.warning(f'{self.topic}: a sample could not be delivered ({why}); '
                                f'{self.undelivered} so far')

    def matched(self) -> int:
        return len(self.writer.get_matched_subscriptions())


def participant_children(participant: DomainParticipant) -> List[Entity]:
    """Return the live entities (topics, readers, writers, waitsets, guards) in a participant."""
    children = []
    for entity in list(Entity._entities.values()):
        try:
            if entity is not participant and entity.get_participant() is participant:
                children.append(entity)
        except DDSException:
            continue
    return children


def delete_participant(participant: DomainParticipant) -> None:
    """
    Delete a participant and every entity in it, now, in one call.

    Left to the garbage collector, entities go one by one when their last wrapper does. For
    the readers, writers, waitset and guard a node holds, that is at interpreter exit, which is
    outside the bound a caller puts on shutdown (shutdown_within). Cyclone DDS was seen to hang
    there: a session monitor printed its summary, then did not exit for 6 minutes. The
    children's wrappers are forgotten, so their finalisers do not delete them again.
    """
    children = participant_children(participant)
    participant.__del__()  # dds_delete: the participant and all its children
    for entity in children:
        Entity._entities.pop(entity._ref, None)


class DdsRuntime(Runtime):
    """A ROS-2-compatible node over Cyclone DDS, one participant per node."""

    backend = 'dds'

    def __init__(self, node_name: str, namespace: str = '/', parameters: Optional[Dict] = None,
                 domain_id: Optional[int] = None, remaps: Sequence[RemapRule] = (),
                 parameter_services: bool = True):
        super().__init__(node_name, namespace, parameters, remaps)
        self.domain_id = domain_id_from_env() if domain_id is None else domain_id
        self.participant = DomainParticipant(self.domain_id,
                                             qos=Qos(Policy.Userdata(b'enclave=/;')))
        self._waitset = WaitSet(self.participant)
        self._guard = GuardCondition(self.participant)
        self._waitset.attach(self._guard)
        self._topics: Dict[Tuple[str, type], Topic] = {}
        self._readers: List[Tuple[DataReader, Callable]] = []
        self._reader_gids: List[bytes] = []
        self._writer_gids: List[bytes] = []
        info_qos = ros_qos(QosProfile(transient_local=True, depth=1),
                           PARTICIPANT_ENTITIES_INFO_HASH, writer=True)
        self._info_writer = DataWriter(
            self.participant,
            Topic(self.participant, 'ros_discovery_info', ParticipantEntitiesInfo),
            qos=info_qos)
        self._announce()
        if parameter_services:
            from pf_ros.runtime.dds_parameters import ParameterServices
            ParameterServices(self)

    # graph ----------------------------------------------------------------------------
    def _announce(self) -> None:
        """Publish this node and its endpoints on ``ros_discovery_info``."""
        def gid(raw: bytes) -> Gid:
            return Gid(data=list(raw[:16]))

        node = NodeEntitiesInfo(
            node_namespace=self.namespace, node_name=self.node_name,
            reader_gid_seq=[gid(g) for g in self._reader_gids],
            writer_gid_seq=[gid(g) for g in self._writer_gids])
        self._info_writer.write(ParticipantEntitiesInfo(
            gid=gid(self.participant.guid.bytes), node_entities_info_seq=[node]))

    def _topic(self, name: str, cls: type) -> Topic:
        key = (name, cls)
        if key not in self._topics:
            self._topics[key] = Topic(self.participant, name, cls)
        return self._topics[key]

    # endpoints ------------------------------------------------------------------------
    def create_publisher(self, topic: str, qos: QosProfile = DEFAULT_QOS,
                         msg_type: str = STRING) -> Publisher:
        name = self.resolve_topic_name(topic)
        cls, type_hash = message_type(msg_type)
        writer = DataWriter(self.participant, self._topic('rt' + name, cls),
                            qos=ros_qos(qos, type_hash, writer=True))
        self._writer_gids.append(writer.guid.bytes)
        self._announce()
        return _DdsPub(writer, name, cls, self.logger)

    def create_subscription(self, topic: str, callback: Callable[[Any], None],
                            qos: QosProfile = DEFAULT_QOS, msg_type: str = STRING) -> DataReader:
        name = self.resolve_topic_name(topic)
        cls, type_hash = message_type(msg_type)
        reader = DataReader(self.participant, self._topic('rt' + name, cls),
                            qos=ros_qos(qos, type_hash, writer=False))
        if cls is String:
            self._attach(reader, lambda s: callback(s.data), String)
        else:
            self._attach(reader, lambda s: callback(dds_types.to_dict(s)), cls)
        return reader

    def _attach(self, reader: DataReader, on_sample: Callable, cls: type) -> None:
        cond = ReadCondition(reader, SampleState.Any | ViewState.Any | InstanceState.Any)
        self._waitset.attach(cond)
        self._readers.append((reader, on_sample, cls, cond))
        self._reader_gids.append(reader.guid.bytes)
        self._announce()

    def create_service(self, name: str, callback: TriggerCallback) -> bool:
        """
        Offer a std_srvs/Trigger service.

        Return a std_srvs/Trigger server that rmw_cyclonedds clients (``ros2 service call``
        with Cyclone) can call.
        """
        def handle(req: TriggerRequest) -> Dict:
            ok, message = callback()
            return {'success': bool(ok), 'message': str(message)}

        self.serve(name, TriggerRequest, TriggerResponse, TRIGGER_REQUEST_HASH,
                   TRIGGER_RESPONSE_HASH, handle)
        return True

    def serve(self, name: str, req_cls: type, rep_cls: type, req_hash: str, rep_hash: str,
              handler: Callable[[object], Dict]) -> None:
        """
        Serve ``name`` in rmw_cyclonedds' request/reply layout.

        Serve ``name`` in rmw_cyclonedds' layout: ``handler(request)`` gives the reply's
        body fields; the ``{guid, seq}`` header is echoed. A handler that fails is logged
        and counted (no reply, as a crashed ROS service would not answer either).
        """
        svc = self.resolve_service_name(name)
        reader = DataReader(self.participant, self._topic('rq' + svc + 'Request', req_cls),
                            qos=ros_qos(QosProfile(), req_hash, writer=False))
        writer = DataWriter(self.participant, self._topic('rr' + svc + 'Reply', rep_cls),
                            qos=ros_qos(QosProfile(), rep_hash, writer=True))
        self._writer_gids.append(writer.guid.bytes)

        def on_request(req: object) -> None:
            body = handler(req)
            writer.write(rep_cls(client_guid=req.client_guid & U64, sequence=req.sequence,
                                 **body))

        self._attach(reader, on_request, req_cls)

    # execution ------------------------------------------------------------------------
    def request_shutdown(self) -> None:
        super().request_shutdown()
        try:
            self._guard.set(True)
        except Exception:  # noqa: B902 - best effort from a signal handler
            pass

    def spin_once(self, timeout_s: float = 0.1) -> None:
        wait = min(timeout_s, self._run_timers())
        if wait > 0:
            self._waitset.wait(duration(seconds=wait))
        for reader, on_sample, cls, _ in self._readers:
            for sample in reader.take(N=256):
                if isinstance(sample, cls):
                    self._guarded(on_sample, sample)

    def wait_for_subscribers(self, pub: Publisher, n: int = 1, timeout_s: float = 5.0) -> bool:
        """Block until ``pub`` has ``n`` matched subscriptions (discovery), or time out."""
        deadline = time.monotonic() + timeout_s
        while pub.matched() < n and time.monotonic() < deadline:
            time.sleep(0.01)
        return pub.matched() >= n

    def shutdown(self) -> None:
        self._stopped = True
        self._readers = []
        self._topics = {}
        participant, self.participant = self.participant, None
        if participant is not None:
            delete_participant(participant)
