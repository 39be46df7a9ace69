"""Standard interfaces beside the JSON protocol.

/diagnostics from every node, the learner's utility estimate (Float64MultiArray), robot_description
and JointState from the humanoid executor; their DDS wire format and type hashes (the published
Jazzy ones).
"""
import itertools
import struct

import pytest

from pf_msgs_py import Candidate, Status
from pf_ros import standard_msgs
from pf_ros.graph import TOPICS, TYPES
from pf_ros.runtime import latched, typehash
from pf_ros.runtime.local import LocalBus, LocalRuntime, spin_all

#: published RIHS01 hashes (rosidl_generator_c *__description.c of Jazzy builds)
PUBLISHED = {
    'std_msgs/msg/Float64MultiArray':
        'RIHS01_1025ddc6b9552d191f89ef1a8d2f60f3d373e28b283d8891ddcc974e8c55397f',
    'sensor_msgs/msg/JointState':
        'RIHS01_a13ee3a330e346c9d87b5aa18d24e11690752bd33a0350f11c5882bc9179260e',
    'diagnostic_msgs/msg/DiagnosticArray':
        'RIHS01_5a8a36efb05fb25070fa0fb3810290c0e6cd4862b54a8fb975a1ee8dc55a333e',
    'std_msgs/msg/Header':
        'RIHS01_f49fb3ae2cf070f793645ff749683ac6b06203e41c891e17701b1cb597ce6a01',
}


def test_type_hashes_are_the_published_ones():
    for name in ('std_msgs/msg/Float64MultiArray', 'sensor_msgs/msg/JointState',
                 'diagnostic_msgs/msg/DiagnosticArray'):
        assert typehash.MESSAGE_HASHES[name] == PUBLISHED[name], name
    assert typehash.rihs01(typehash.HEADER, [typehash.TIME]) == PUBLISHED['std_msgs/msg/Header']


def test_dds_wire_format_and_endpoint_hashes():
    pytest.importorskip('cyclonedds')
    from cyclonedds.core import Policy
    from pf_ros.runtime import dds_types as D
    from pf_ros.runtime.dds import message_type, ros_qos
    from pf_ros.runtime.port import DEFAULT_QOS
    for name, expected in PUBLISHED.items():
        if name == 'std_msgs/msg/Header':
            continue
        cls, type_hash = message_type(name)
        assert type_hash == expected
        assert cls.__idl_typename__ == name.replace('/msg/', '::msg::dds_::') + '_'
        qos = ros_qos(DEFAULT_QOS, type_hash, writer=True)
        assert qos[Policy.Userdata].data == f'typehash={expected};'.encode()
    # Float64MultiArray by hand (XCDR1, little endian): dim seq, label, sizes, offset, data
    msg = standard_msgs.utility_estimate([0.5], [0.25])
    body = (struct.pack('<I', 2)
            + struct.pack('<I', 12) + b'mean_spread\0' + struct.pack('<II', 2, 2)
            + struct.pack('<I', 8) + b'feature\0' + struct.pack('<II', 1, 1)
            + struct.pack('<I', 0) + struct.pack('<I', 2) + struct.pack('<dd', 0.5, 0.25))
    assert D.to_struct(D.Float64MultiArray, msg).serialize() == b'\x00\x01\x00\x00' + body
    # DiagnosticArray: header, one status whose level is an octet right after the length
    diag = standard_msgs.diagnostics(Status(node='n', state='idle'), '/n', 1.5)
    raw = D.to_struct(D.DiagnosticArray, diag).serialize()
    assert raw[:25] == (b'\x00\x01\x00\x00' + struct.pack('<iI', 1, 500_000_000)  # stamp
                        + struct.pack('<I', 1) + b'\0' + b'\0\0\0'  # frame_id '', padding
                        + struct.pack('<I', 1) + bytes([standard_msgs.OK]))  # 1 status, level
    assert D.to_dict(D.DiagnosticArray.deserialize(raw)) == diag


def test_diagnostics_carry_state_and_rejection_counters():
    st = Status(node='learner', state='waiting_answer', task='gridworld',
                rejected={'preference:unknown_query': 2}, rejected_total=2,
                last_rejection='preference:unknown_query: #9')
    (status,) = standard_msgs.diagnostics(st, '/r2/learner', 10.25)['status']
    assert status['level'] == standard_msgs.WARN and status['name'] == '/r2/learner'
    values = {kv['key']: kv['value'] for kv in status['values']}
    assert values['state'] == 'waiting_answer' and values['rejected_total'] == '2'
    assert values['rejected/preference:unknown_query'] == '2'
    ok = standard_msgs.diagnostics(Status(node='n', state='idle'), '/n', 0.0)['status'][0]
    assert ok['level'] == standard_msgs.OK


def test_every_node_publishes_diagnostics_and_the_learner_its_utility():
    from pf_ros.feedback_node import FeedbackNode
    from pf_ros.learner_node import LearnerNode
    from pf_sim_bridge.executor_node import ExecutorNode
    bus = LocalBus()
    rts = {n: LocalRuntime(n, bus, parameters=p) for n, p in (
        ('executor', {'n_triplets': 300}),
        ('learner', {'n_samples': 200, 'restarts': 2, 'max_steps': 3}),
        ('feedback', {}), ('probe', {}))}
    nodes = [ExecutorNode(rts['executor']), LearnerNode(rts['learner']),
             FeedbackNode(rts['feedback'])]
    diags, utility = [], []
    probe = rts['probe']
    probe.create_subscription(TOPICS['diagnostics'][0], diags.append,
                              msg_type=TYPES['diagnostics'])
    probe.create_subscription(TOPICS['utility'][0], utility.append, latched(1),
                              msg_type=TYPES['utility'])
    assert spin_all(list(rts.values()), lambda: nodes[1].core.status().n_answers >= 2,
                    timeout_s=60)
    assert {d['status'][0]['name'] for d in diags} >= {'/executor', '/learner', '/feedback'}
    (dim_rows, dim_cols) = utility[-1]['layout']['dim']
    assert (dim_rows['size'], dim_cols['size']) == (2, 25)
    st = nodes[1].core.status()
    assert utility[-1]['data'] == pytest.approx(st.w_mean + st.w_spread)


def test_humanoid_executor_publishes_robot_description_and_joint_states(tmp_path):
    from pf_sim_bridge.executor_node import ExecutorNode
    bus = LocalBus()
    rt = LocalRuntime('executor', bus, parameters={'task': 'nao_lattice13', 'n_triplets': 3})
    probe = LocalRuntime('probe', bus)
    node = ExecutorNode(rt)
    try:
        urdf, joints = [], []
        probe.create_subscription(TOPICS['robot_description'][0], urdf.append, latched(1))
        probe.create_subscription(TOPICS['joint_states'][0], joints.append,
                                  msg_type=TYPES['joint_states'])
        assert spin_all([rt, probe], lambda: urdf, timeout_s=60)
        assert urdf[0].startswith('<?xml') and '<robot' in urdf[0]
        world = node.core.world
        cand = Candidate(policy_id=0, task='nao_lattice13',
                         actions=[int(a) for a in world.intended_policy()])
        ticks = itertools.count()  # a control tick every 10 ms, however fast this machine
        node.core.recorder.clock = lambda: 0.01 * next(ticks)  # simulates
        node.publish_all(node.core.on_candidate(cand, 0.0))  # held until the learner names it
        node.publish_all(node.core.on_learner_status(
            Status(node='learner', state='waiting_demonstration', pending_policy_id=0), 0.1))
        spin_all([rt, probe], lambda: False, max_rounds=3)
        assert len(joints) >= 5
        names = joints[0]['name']
        assert len(names) == 26 and len(joints[0]['position']) == 26
        stamps = [j['header']['stamp']['sec'] + j['header']['stamp']['nanosec'] * 1e-9
                  for j in joints]
        gaps = [b - a for a, b in zip(stamps, stamps[1:])]
        assert min(gaps) >= 1.0 / 30 - 1e-6  # steady: never faster than the rate
    finally:
        node.close()
