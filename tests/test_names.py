"""ROS 2 names on the dds and local backends, checked against the rules of the rcl docs.

Expansion: the design article "Topic and Service name mapping to DDS" and
rcl_expand_topic_name (relative, absolute, private ``~``, ``{node}`` / ``{ns}``). Remapping:
rcl_remap_topic_name's documentation ("given node_name trudy, namespace /ns, and rule
foo:=~/bar the names in the rule are expanded to /ns/foo:=/ns/trudy/bar"; "only the first
remap rule that matches is used: foo:=bar bar:=baz remaps foo to bar and not baz"), node-name
prefixes, ``__node`` / ``__ns``, and ``rostopic://`` / ``rosservice://``.
"""
import contextlib
import subprocess
import sys
import warnings

import pytest

from pf_ros.runtime import make_runtime, names
from pf_ros.runtime.local import LocalBus, spin_all
from pf_ros.runtime.params import parse_args


@pytest.mark.parametrize('name,expected', [
    ('ping', '/my_ns/ping'),
    ('/ping', '/ping'),
    ('~', '/my_ns/my_node'),
    ('~/ping', '/my_ns/my_node/ping'),
    ('pf/status', '/my_ns/pf/status'),
    ('{node}', '/my_ns/my_node'),
    ('{ns}/ping', '/my_ns/ping'),
    ('{namespace}/ping', '/my_ns/ping'),
    ('/{node}/ping', '/my_node/ping'),
])
def test_expansion(name, expected):
    assert names.expand(name, 'my_node', '/my_ns') == expected


def test_expansion_at_the_root():
    assert names.expand('ping', 'n', '/') == '/ping'
    assert names.expand('~/save', 'learner', '/') == '/learner/save'


@pytest.mark.parametrize('bad', ['', '/', 'a//b', 'a/', '1abc', 'a b', 'a/~', '~x', 'a-b',
                                 '{bogus}/x'])
def test_invalid_names_refused(bad):
    with pytest.raises(ValueError):
        names.expand(bad, 'n', '/ns')


def rules(*texts):
    return [names.parse_remap(t) for t in texts]


def test_rcl_documented_examples():
    rs = rules('foo:=~/bar')
    assert names.resolve('foo', rs, 'trudy', '/ns') == '/ns/trudy/bar'
    assert names.resolve('/foo', rs, 'trudy', '/ns') == '/foo'  # the rule means /ns/foo
    rs = rules('foo:=bar', 'bar:=baz')
    assert names.resolve('foo', rs, 'n', '/') == '/bar'  # first match only
    assert names.resolve('bar', rs, 'n', '/') == '/baz'


def test_node_prefix_and_kind():
    rs = rules('learner:pf/status:=st', 'rosservice://~/save:=~/store')
    assert names.resolve('pf/status', rs, 'learner', '/') == '/st'
    assert names.resolve('pf/status', rs, 'executor', '/') == '/pf/status'
    assert names.resolve('~/save', rs, 'learner', '/', service=True) == '/learner/store'
    assert names.resolve('~/save', rs, 'learner', '/') == '/learner/save'  # topic untouched


def test_node_and_namespace_rules():
    rs = rules('executor:__node:=exe', '__ns:=/robot2', '__name:=other')
    assert names.node_name(rs, 'executor') == 'exe'
    assert names.node_name(rs, 'learner') == 'other'
    assert names.node_namespace(rs, 'learner', '/') == '/robot2'


#: rules a Jazzy rcl refuses (its command-line parser, or the node it would create), seen there
RCL_REFUSES = ['foo', 'foo:=', ':=bar', '*:=bar', 'a/**:=b', '__log:=x', 'foo:=1bad',
               'bad-node:foo:=bar', '__ns:=/a//b', '{node}/a:=b', 'pf/status:={ns}/moved',
               'pf/status:=/a/{node}', '__ns:=rel', '__ns:=/a/', '~:=/me', 'learner:~:=/me',
               'pf/status:=~', 'rosservice://~/save:=~', 'rostopic://learner:pf/status:=/t',
               '*:__node:=q', '__node:=9x']


@pytest.mark.parametrize('rule', RCL_REFUSES)
def test_what_rcl_refuses_is_refused(rule):
    with pytest.raises(ValueError):
        names.parse_remap(rule)


#: rule sets whose names rcl and this module must resolve alike
RULE_SETS = [[], ['__ns:=/s1'], ['__node:=lrn'], ['learner:__node:=lrn', '__ns:=/a/b'],
             ['other:__node:=zzz'], ['pf/status:=/global/status'], ['/pf/status:=st'],
             ['rostopic://pf/query:=q2', 'rosservice://~/save:=/save_all'],
             ['learner:pf/query:=q3'], ['lrn:pf/query:=q4', '__node:=lrn'],
             ['__node:=lrn', 'lrn:pf/query:=q5'], ['pf/query:=q6', 'pf/query:=q7'],
             ['~/save:=~/store', '__ns:=/x'], ['__ns:=/x', '/x/pf/score:=/y/score'],
             ['__name:=n2'], ['__ns:=/'], ['learner:rostopic://pf/status:=/t'],
             ['pf/status:=~/x'], ['~/x:=y'], ['learner:__ns:=/q'], ['/pf/status:=~/mine']]


def test_names_resolve_as_rclpy_resolves_them(rclpy_context):
    """Runs only where ROS 2 Jazzy's rclpy imports: every rule set, topic and service name."""
    from rclpy.node import Node
    for rule in RCL_REFUSES:
        with contextlib.ExitStack() as stack:
            try:
                ctx = stack.enter_context(rclpy_context('-r', rule))
            except Exception:  # noqa: B902 (rcl's parse error: what this test expects)
                continue
            with pytest.raises(Exception), warnings.catch_warnings():  # noqa: B017
                warnings.simplefilter('ignore', RuntimeWarning)  # rclpy's, on the failed node
                Node('learner', context=ctx).destroy_node()  # then the node cannot be made
    for rule_set in RULE_SETS:
        with rclpy_context(*[a for r in rule_set for a in ('-r', r)]) as ctx:
            node = Node('learner', context=ctx)
            rs = rules(*rule_set)
            name = names.node_name(rs, 'learner')
            ns = names.node_namespace(rs, 'learner', '/')
            assert (name, ns) == (node.get_name(), node.get_namespace()), rule_set
            for topic in ('pf/status', 'pf/query', 'pf/score', '/diagnostics', '~/save', '~/x',
                          'learner/a', 'lrn/a', '~'):
                assert names.resolve(topic, rs, name, ns) == node.resolve_topic_name(topic)
                assert names.resolve(topic, rs, name, ns, service=True) == \
                    node.resolve_service_name(topic), (rule_set, topic)
            node.destroy_node()


def test_command_line_remaps_reach_the_local_backend():
    bus = LocalBus()
    a, _ = make_runtime('talker', ['--transport', 'local', '--ros-args', '-r', '__ns:=/r2',
                                   '-r', 'chatter:=/shared/chat'], bus=bus)
    b, _ = make_runtime('listener', ['--transport', 'local'], bus=bus)
    assert (a.node_name, a.namespace) == ('talker', '/r2')
    assert a.resolve_topic_name('pf/status') == '/r2/pf/status'
    got = []
    b.create_subscription('/shared/chat', got.append)
    a.create_publisher('chatter').publish('hi')
    assert spin_all([a, b], lambda: got == ['hi'], timeout_s=5)
    assert a.create_service('~/save', lambda: (True, 'ok'))
    assert bus.call('/r2/talker/save') == (True, 'ok')


def test_bare_rule_without_r_is_refused():
    with pytest.raises(ValueError, match='unknown ROS argument'):
        parse_args(['--ros-args', 'foo:=bar'])


def test_a_bad_remap_stops_a_node_with_exit_2():
    code = ('import sys; from pf_ros.feedback_node import main; '
            'sys.exit(main(["--transport", "local", "--ros-args", "-r", "pf/*:=x"]))')
    proc = subprocess.run([sys.executable, '-P', '-c', code], capture_output=True, text=True,
                          timeout=60)
    assert proc.returncode == 2 and 'wildcards are not supported' in proc.stderr
    assert 'Traceback' not in proc.stderr
