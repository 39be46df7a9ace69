"""The dds backend: ROS 2 wire conventions, checked independently, and real two-process traffic.

The XCDR1 bytes are built here by hand from the CDR rules (encapsulation header 00 01 00 00
= CDR little endian; uint32 length including the NUL; the bytes; the NUL; each primitive
aligned to its size, 8-byte types to 8 in XCDR1) and compared with what the backend sends.
"""
import struct
import subprocess
import sys
import textwrap
import time

import pytest

pytest.importorskip('cyclonedds')

from pf_ros.runtime import typehash  # noqa: E402
from pf_ros.runtime.dds import (  # noqa: E402
    DdsRuntime, participant_children, ParticipantEntitiesInfo, ros_qos, String, string_payload,
    TriggerResponse,
)
from pf_ros.runtime.port import DEFAULT_QOS, LATCHED_QOS  # noqa: E402

pytestmark = pytest.mark.usefixtures('dds_domain')


def cdr_string(body: bytes, offset: int) -> bytes:
    """Return a CDR string at body offset ``offset``: aligned uint32 length (with NUL), bytes."""
    pad = (-offset) % 4
    return b'\0' * pad + struct.pack('<I', len(body) + 1) + body + b'\0'


@pytest.mark.parametrize('text', ['', 'a', 'hi', 'new', 'four', 'h\u00e9llo \u2713',
                                  '{"schema":"pf_msgs/Query","version":1}' * 3])
def test_string_payload_is_ros2_xcdr1(text):
    body = text.encode('utf-8')
    expected = b'\x00\x01\x00\x00' + cdr_string(body, 0)
    assert string_payload(text) == expected
    assert String.deserialize(expected).data == text


def test_trigger_response_alignment_is_xcdr1():
    """Check the layout guid u64 @0, seq i64 @8, bool @16, pad, string length @20."""
    msg = TriggerResponse(client_guid=0x0102030405060708, sequence=-2, success=True,
                          message='ok')
    expected = (b'\x00\x01\x00\x00' + struct.pack('<Qq?', msg.client_guid, -2, True)
                + cdr_string(b'ok', 17))
    assert msg.serialize() == expected


def test_type_names_and_hashes():
    assert String.__idl_typename__ == 'std_msgs::msg::dds_::String_'
    assert (ParticipantEntitiesInfo.__idl_typename__
            == 'rmw_dds_common::msg::dds_::ParticipantEntitiesInfo_')
    # published Jazzy hashes: our RIHS01 implementation reproduces them
    assert typehash.STRING_HASH == ('RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db128802174350'
                                    '3259e948f6b1a18')
    assert typehash.rihs01(typehash.TIME) == (
        'RIHS01_b106235e25a4c5ed35098aa0a61a3ee9c9b18d197f398b0e4206cea9acf9c197')
    assert typehash.PARTICIPANT_ENTITIES_INFO_HASH == (
        'RIHS01_91a0593bacdcc50ea9bdcf849a938b128412cc1ea821245c663bcd26f83c295e')
    # what a Jazzy rclpy Trigger service (rmw_cyclonedds) sends in its request reader's USER_DATA
    assert typehash.TRIGGER_REQUEST_HASH == (
        'RIHS01_d010825374ce8918e72bfd826c82603e60f45419e932ea976f807b74a863a199')
    assert typehash.TRIGGER_RESPONSE_HASH == (
        'RIHS01_2d946c21e2fc3f1e9ca6986a8191d85fcc70097a8bb7771a053564bc47009cdf')
    assert typehash.TRIGGER_HASH == (  # std_srvs/srv/Trigger.json of a Jazzy build
        'RIHS01_eeff2cd6fa5ad9d27cdf4dec64818317839b62f212a91e6b5304b634b2062c5f')


def test_qos_matches_rclpy_defaults():
    from cyclonedds.core import Policy
    q = ros_qos(DEFAULT_QOS, typehash.STRING_HASH, writer=True)
    assert isinstance(q[Policy.Reliability], Policy.Reliability.Reliable)
    assert q[Policy.History] == Policy.History.KeepLast(10)
    assert q[Policy.Durability] == Policy.Durability.Volatile
    assert q[Policy.Userdata].data == b'typehash=' + typehash.STRING_HASH.encode() + b';'
    assert q[Policy.WriterDataLifecycle] == Policy.WriterDataLifecycle(autodispose=False)
    lq = ros_qos(LATCHED_QOS, typehash.STRING_HASH, writer=False)
    assert lq[Policy.Durability] == Policy.Durability.TransientLocal
    assert lq[Policy.History] == Policy.History.KeepLast(1)


def test_graph_announcement_and_enclave():
    """Announce the node where `ros2 node list` reads it.

    Participant USER_DATA enclave=/; and ros_discovery_info naming the node and its endpoints
    (what `ros2 node list` reads).
    """
    from cyclonedds.core import Policy, Qos
    from cyclonedds.domain import DomainParticipant
    from cyclonedds.sub import DataReader
    from cyclonedds.topic import Topic
    from cyclonedds.util import duration

    rt = DdsRuntime('graph_probe', namespace='/ns')
    pub = rt.create_publisher('/pf/x')
    rt.create_subscription('rel', lambda d: None)
    dp = DomainParticipant(rt.domain_id)
    reader = DataReader(dp, Topic(dp, 'ros_discovery_info', ParticipantEntitiesInfo),
                        qos=Qos(Policy.Reliability.Reliable(duration(seconds=1)),
                                Policy.Durability.TransientLocal, Policy.History.KeepLast(1)))
    found = None
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline and not found:
        for info in reader.take(N=10):
            if bytes(info.gid.data) == rt.participant.guid.bytes:
                found = info
        time.sleep(0.05)
    assert found is not None
    # (the builtin participant reader of cyclonedds-python 11 crashes, so read our own QoS)
    assert rt.participant.get_qos()[Policy.Userdata].data == b'enclave=/;'
    node = found.node_entities_info_seq[0]
    assert (node.node_namespace, node.node_name) == ('/ns', 'graph_probe')
    assert pub.writer.guid.bytes in [bytes(g.data) for g in node.writer_gid_seq]
    assert len(node.reader_gid_seq) == 1 + 6  # and the 6 parameter services' requests
    rt.shutdown()


def test_in_process_pub_sub_and_latched_late_joiner():
    a = DdsRuntime('a')
    b = DdsRuntime('b')
    latched = a.create_publisher('/pf/test_latched', LATCHED_QOS)
    latched.publish('first')
    latched.publish('last')
    got = []
    b.create_subscription('/pf/test_latched', got.append, LATCHED_QOS)
    assert b.spin(until=lambda: got, timeout_s=10)
    time.sleep(0.2)
    b.spin_once(0.1)
    assert got == ['last']  # KEEP_LAST 1: the late joiner gets the latest only
    a.shutdown()
    b.shutdown()


def test_shutdown_deletes_every_entity_of_the_node_at_once_and_no_other():
    from cyclonedds.core import Entity

    a = DdsRuntime('a')
    b = DdsRuntime('b')
    pub = a.create_publisher('/pf/test_gone')
    b.create_subscription('/pf/test_gone', lambda d: None)
    mine, theirs = participant_children(a.participant), participant_children(b.participant)
    assert len(mine) >= 4 and len(theirs) >= 4  # topics, readers, writers, waitset, guard
    a.shutdown()
    assert a.participant is None
    assert not [e for e in mine if e._ref in Entity._entities]  # deleted now, not at exit
    assert [e._ref for e in participant_children(b.participant)] == [e._ref for e in theirs]
    got = []
    b2 = b.create_publisher('/pf/test_still')
    b.create_subscription('/pf/test_still', got.append)
    assert b.wait_for_subscribers(b2, timeout_s=10)
    b2.publish('here')
    assert b.spin(until=lambda: got, timeout_s=10) and got == ['here']
    said = []
    pub.logger = type('Log', (), {'warning': staticmethod(said.append)})
    pub.publish('after')  # a node's publisher after shutdown: not delivered, no exception
    assert pub.undelivered == 1 and 'the node has shut down' in said[0], said
    b.shutdown()


CHILD = textwrap.dedent("""
    import sys
    from pf_ros.runtime.dds import DdsRuntime
    rt = DdsRuntime('echo')
    pub = rt.create_publisher('/pf/test_pong')
    rt.create_subscription('/pf/test_ping', lambda d: pub.publish('pong:' + d))
    print('ready', flush=True)
    rt.spin(timeout_s=30)
""")


def test_two_processes_round_trip(tmp_path):
    proc = subprocess.Popen([sys.executable, '-c', CHILD], cwd=str(tmp_path),
                            stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == 'ready'
        rt = DdsRuntime('ping')
        got = []
        rt.create_subscription('/pf/test_pong', got.append)
        pub = rt.create_publisher('/pf/test_ping')
        assert rt.wait_for_subscribers(pub, timeout_s=10)
        deadline = time.monotonic() + 10
        while not got and time.monotonic() < deadline:  # until both directions matched
            pub.publish('hello')
            rt.spin(until=lambda: got, timeout_s=0.2)
        rt.spin(timeout_s=0.3)
        assert got and set(got) == {'pong:hello'}
        got.clear()
        for i in range(20):  # sequential round trips (a burst would overflow KEEP_LAST 10)
            pub.publish(f'{i}')
            assert rt.spin(until=lambda: len(got) > i, timeout_s=10)
        assert got == [f'pong:{i}' for i in range(20)]
        rt.shutdown()
    finally:
        proc.terminate()
        proc.wait(timeout=10)


def test_trigger_service_cyclone_style_request_reply():
    """Answer an rmw_cyclonedds-style Trigger client.

    A Trigger server answers an rmw_cyclonedds-style client: request on rq/<name>Request, reply
    on rr/<name>Reply, {guid, seq} echoed.
    """
    from cyclonedds.domain import DomainParticipant
    from cyclonedds.pub import DataWriter
    from cyclonedds.sub import DataReader
    from cyclonedds.topic import Topic
    from pf_ros.runtime.dds import TriggerRequest

    server = DdsRuntime('svc_node')
    calls = []
    assert server.create_service('/svc_node/reset', lambda: (calls.append(1) or True, 'done'))
    dp = DomainParticipant(server.domain_id)
    req_w = DataWriter(dp, Topic(dp, 'rq/svc_node/resetRequest', TriggerRequest),
                       qos=ros_qos(DEFAULT_QOS, typehash.TRIGGER_REQUEST_HASH, writer=True))
    rep_r = DataReader(dp, Topic(dp, 'rr/svc_node/resetReply', TriggerResponse),
                       qos=ros_qos(DEFAULT_QOS, typehash.TRIGGER_RESPONSE_HASH, writer=False))
    deadline = time.monotonic() + 10
    while not req_w.get_matched_subscriptions() and time.monotonic() < deadline:
        time.sleep(0.01)
    while not rep_r.get_matched_publications() and time.monotonic() < deadline:
        time.sleep(0.01)
    guid = 0xFEDCBA9876543210
    req_w.write(TriggerRequest(client_guid=guid, sequence=7,
                               structure_needs_at_least_one_member=0))
    replies = []
    while not replies and time.monotonic() < deadline:
        server.spin_once(0.05)
        replies = [r for r in rep_r.take(N=5) if isinstance(r, TriggerResponse)]
    assert calls == [1]
    (reply,) = replies
    assert (reply.client_guid & 0xFFFFFFFFFFFFFFFF, reply.sequence) == (guid, 7)
    assert reply.success and reply.message == 'done'
    server.shutdown()
