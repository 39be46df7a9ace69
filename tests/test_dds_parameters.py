"""The ROS 2 parameter services on the dds backend, called as `ros2 param` calls them.

The client here speaks rmw_cyclonedds' wire format (rq/<node>/<service>Request, the
{guid, seq} header in the payload, rcl_interfaces type names); the type hashes are the
published Jazzy ones (from rosidl-generated rcl_interfaces sources).
"""
import time

import pytest

pytest.importorskip('cyclonedds')

from pf_ros.runtime import dds_parameters as D  # noqa: E402
from pf_ros.runtime import parameters as P  # noqa: E402
from pf_ros.runtime import typehash  # noqa: E402
from pf_ros.runtime.dds import DdsRuntime, ros_qos  # noqa: E402
from pf_ros.runtime.port import DEFAULT_QOS  # noqa: E402

PUBLISHED = {  # rosidl_generator_c *__description.c of rcl_interfaces (Jazzy)
    'ParameterValue': 'RIHS01_115fc089a387e23c7ecd3525c9189c379109119d6ab82e8dfbde0fdf6a7f9b68',
    'Parameter': 'RIHS01_ddfe6442cffc462317adb5c92536a7b6dd55858c5c3e1e328165a6b73c2831af',
    'ParameterDescriptor':
        'RIHS01_52175dbfda6c51153101d33d2a9da05743f66f02d5ab2ca9ec4709b46b73d704',
    'FloatingPointRange':
        'RIHS01_e6af23a23c177fee5f3075c8b1e435162a9b63c863d78c06017460b49684262d',
    'IntegerRange': 'RIHS01_f7b7fdc0f65f07702e099218e13288c3963bcb9345bde78b560e6cd19800fc5a',
    'ListParameters_Request':
        'RIHS01_a1b0b5d6b967a5b8ac5bc8563c3ea678f349e312a6a4967227c5a96bc5ce38df',
    'ListParameters_Response':
        'RIHS01_31b937b82de3612426be79f231e386259f97e8dc843e3f2845288b4bfa296bdd',
    'DescribeParameters_Request':
        'RIHS01_05dd1c2bc87dec2627105c8070d6f9725c781a4f2ab852975bf105462b82b644',
    'DescribeParameters_Response':
        'RIHS01_ad6747319613c6131589e062e095b469a46cc764f7d0f12a001a49e6cd893995',
    'GetParameterTypes_Request':
        'RIHS01_87d7ec5ef545d4daa289d500025d31fb2437bc8b8365ca367161c4dac4be33fd',
}


pytestmark = pytest.mark.usefixtures('dds_domain')


def test_type_hashes_are_the_published_ones():
    t = typehash
    assert t.rihs01(t.PARAMETER_VALUE) == PUBLISHED['ParameterValue']
    assert t.rihs01(t.PARAMETER, [t.PARAMETER_VALUE]) == PUBLISHED['Parameter']
    assert t.rihs01(t.PARAMETER_DESCRIPTOR, [t.FLOATING_POINT_RANGE, t.INTEGER_RANGE]) == \
        PUBLISHED['ParameterDescriptor']
    assert t.rihs01(t.FLOATING_POINT_RANGE) == PUBLISHED['FloatingPointRange']
    assert t.rihs01(t.INTEGER_RANGE) == PUBLISHED['IntegerRange']
    for srv in ('ListParameters', 'DescribeParameters'):
        req, rep = t.PARAMETER_SERVICE_HASHES[srv]
        assert (req, rep) == (PUBLISHED[srv + '_Request'], PUBLISHED[srv + '_Response'])
    assert t.PARAMETER_SERVICE_HASHES['GetParameterTypes'][0] == \
        PUBLISHED['GetParameterTypes_Request']


def test_type_names():
    assert D.ParameterValue.__idl_typename__ == 'rcl_interfaces::msg::dds_::ParameterValue_'
    assert D.SetParametersRequest.__idl_typename__ == \
        'rcl_interfaces::srv::dds_::SetParameters_Request_'


class Client:
    """A Cyclone-style service client of one node's parameter services."""

    def __init__(self, server, node='/pnode', domain_id=None):
        """``server``: a DdsRuntime of this process to spin, or None (another process)."""
        from cyclonedds.domain import DomainParticipant
        from cyclonedds.pub import DataWriter
        from cyclonedds.sub import DataReader
        from cyclonedds.topic import Topic
        self.server = server
        self.dp = DomainParticipant(server.domain_id if server else domain_id)
        self.ends = {}
        self.seq = 0
        deadline = time.monotonic() + 10
        for name, (srv, req_cls, rep_cls) in D.ParameterServices.SERVICES.items():
            req_hash, rep_hash = typehash.PARAMETER_SERVICE_HASHES[srv]
            w = DataWriter(self.dp, Topic(self.dp, f'rq{node}/{name}Request', req_cls),
                           qos=ros_qos(DEFAULT_QOS, req_hash, writer=True))
            r = DataReader(self.dp, Topic(self.dp, f'rr{node}/{name}Reply', rep_cls),
                           qos=ros_qos(DEFAULT_QOS, rep_hash, writer=False))
            while (not w.get_matched_subscriptions() or not r.get_matched_publications()) \
                    and time.monotonic() < deadline:
                time.sleep(0.01)
            self.ends[name] = (w, r, req_cls, rep_cls)

    def call(self, name, **body):
        w, r, req_cls, rep_cls = self.ends[name]
        self.seq += 1
        guid = 0x1122334455667788
        w.write(req_cls(client_guid=guid, sequence=self.seq, **body))
        deadline = time.monotonic() + 10
        while time.monotonic() < deadline:
            if self.server is not None:
                self.server.spin_once(0.05)
            else:
                time.sleep(0.02)
            for rep in r.take(N=5):
                if isinstance(rep, rep_cls):
                    assert (rep.client_guid & 0xFFFFFFFFFFFFFFFF, rep.sequence) == \
                        (guid, self.seq)
                    return rep
        raise AssertionError(f'no reply from {name}')


def test_list_get_set_describe_types_over_the_wire():
    rt = DdsRuntime('pnode', parameters={'gain': 0.5})
    rt.declare_parameter('gain', 0.25, P.ParamSpec(0.25, 'a live gain', read_only=False,
                                                   low=0.0, high=1.0))
    rt.declare_parameter('task', 'grid', P.ParamSpec('grid', 'start-up only',
                                                     choices=('grid', 'nao')))
    rt.declare_parameter('scales', [0.0, 4.0], P.ParamSpec([0.0, 4.0], 'scales'))
    applied = []
    rt.add_on_set_parameter(lambda n, v: applied.append((n, v)))
    client = Client(rt)
    try:
        listed = client.call('list_parameters', prefixes=[], depth=0)
        assert sorted(listed.result.names) == ['gain', 'scales', 'task']
        got = client.call('get_parameters', names=['gain', 'task', 'scales', 'nope'])
        assert [D.from_value(v) for v in got.values] == [0.5, 'grid', [0.0, 4.0], None]
        kinds = client.call('get_parameter_types', names=['gain', 'task', 'scales', 'nope'])
        assert list(kinds.types) == [P.DOUBLE, P.STRING, P.DOUBLE_ARRAY, P.NOT_SET]
        desc = client.call('describe_parameters', names=['gain', 'task'])
        gain, task = desc.descriptors
        assert (gain.type, gain.description, gain.read_only) == (P.DOUBLE, 'a live gain', False)
        assert (gain.floating_point_range[0].from_value,
                gain.floating_point_range[0].to_value) == (0.0, 1.0)
        assert task.read_only and 'one of: grid, nao' in task.additional_constraints

        def set_(name, value):
            rep = client.call('set_parameters',
                              parameters=[D.Parameter(name=name, value=D.to_value(value))])
            (result,) = rep.results
            return result.successful, result.reason

        assert set_('gain', 0.75) == (True, '')
        assert rt.get_parameter('gain') == 0.75 and applied == [('gain', 0.75)]
        ok, why = set_('gain', 1)  # an integer for a double, as `ros2 param set ... 1`
        assert not ok and 'expected a double' in why
        ok, why = set_('gain', 3.0)
        assert not ok and 'outside' in why
        ok, why = set_('task', 'nao')
        assert not ok and 'read-only' in why
        ok, why = set_('nope', 1.0)
        assert not ok and 'not declared' in why
        assert rt.get_parameter('gain') == 0.75 and rt.get_parameter('task') == 'grid'

        def set_atomically(*pairs):
            rep = client.call('set_parameters_atomically', parameters=[
                D.Parameter(name=n, value=D.to_value(v)) for n, v in pairs])
            return rep.result.successful, rep.result.reason

        # all or none: one refused value leaves the others unapplied
        ok, why = set_atomically(('gain', 0.25), ('task', 'nao'))
        assert not ok and 'read-only' in why and rt.get_parameter('gain') == 0.75
        assert set_atomically(('gain', 0.25)) == (True, '') and rt.get_parameter('gain') == 0.25
    finally:
        rt.shutdown()


def test_set_parameters_atomically_has_the_jazzy_hashes():
    """The sixth service, which rclpy's parameter client (``ros2 param``) waits for too."""
    assert typehash.PARAMETER_SERVICE_HASHES['SetParametersAtomically'] == (
        'RIHS01_db0bd950ed5ed867a0e90b225e44dea382d762c0762ff3e0ee842190042a59e5',
        'RIHS01_31b1a38c5b0b9d893ee24da45f69638f4561c78461d82d52750f429b534502b8')


def test_learner_competence_is_live_and_the_rest_refuses():
    """The learner node on the dds backend: competence changes the core's M_A."""
    from pf_ros.learner_node import LearnerNode
    rt = DdsRuntime('learner', parameters={'n_samples': 100})
    node = LearnerNode(rt)
    try:
        assert rt.set_parameter('competence', 0.5) == (True, '')
        assert node.core.config.competence == 0.5
        ok, why = rt.set_parameter('competence', 0.0)
        assert not ok and 'start-up' in why and node.core.config.competence == 0.5
        ok, why = rt.set_parameter('n_samples', 50)
        assert not ok and 'read-only' in why
        ok, why = rt.set_parameter('competence', 1)
        assert not ok and 'expected a double' in why
    finally:
        node.close()
        rt.shutdown()


def test_a_feedback_process_answers_ros2_param_over_the_wire(tmp_path):
    """`ros2 param set /feedback competence 0.5` as a Cyclone-based client sends it."""
    import os
    import subprocess
    import sys
    proc = subprocess.Popen([sys.executable, '-m', 'pf_ros.feedback_node', '--transport', 'dds',
                             '--ros-args', '-r', '__ns:=/pt'], cwd=str(tmp_path),
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            env=dict(os.environ))
    try:
        from pf_ros.runtime.dds import domain_id_from_env
        client = Client(None, node='/pt/feedback', domain_id=domain_id_from_env())
        listed = client.call('list_parameters', prefixes=[], depth=0)
        assert sorted(listed.result.names) == ['competence', 'learner', 'mode', 'quit_wait_s',
                                               'render_dir', 'seed']
        rep = client.call('set_parameters', parameters=[
            D.Parameter(name='competence', value=D.to_value(0.5)),
            D.Parameter(name='mode', value=D.to_value('topic'))])
        (live, fixed) = rep.results
        assert live.successful and not fixed.successful and 'read-only' in fixed.reason
        got = client.call('get_parameters', names=['competence', 'mode'])
        assert [D.from_value(v) for v in got.values] == [0.5, 'scripted']
        (mode,) = client.call('describe_parameters', names=['mode']).descriptors
        assert mode.read_only
        assert 'one of: scripted, topic, terminal' in mode.additional_constraints
    finally:
        proc.terminate()
        assert proc.wait(timeout=20) == 0, proc.stderr.read()
