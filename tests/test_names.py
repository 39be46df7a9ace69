"""ROS 2 names on the dds and local backends, checked against the rules of the rcl docs.

Expansion: the design article "Topic and Service name mapping to DDS" and
rcl_expand_topic_name (relative, absolute, private ``~``, ``{node}`` / ``{ns}``). Remapping:
rcl_remap_topic_name's documentation ("given node_name trudy, namespace /ns, and rule
foo:=~/bar the names in the rule are expanded to /ns/foo:=/ns/trudy/bar"; "only the first
remap rule that matches is used: foo:=bar bar:=baz remaps foo to bar and not baz"), node-name
prefixes, ``__node`` / ``__ns``, and ``rostopic://`` / ``rosservice://``.
"""
import subprocess
import sys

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
    rs = rules('executor:__node:=exe', '__ns:=robot2', '__name:=other')
    assert names.node_name(rs, 'executor') == 'exe'
    assert names.node_name(rs, 'learner') == 'other'
    assert names.node_namespace(rs, 'learner', '/') == '/robot2'


@pytest.mark.parametrize('rule', ['foo', 'foo:=', ':=bar', '*:=bar', 'a/**:=b', '__log:=x',
                                  'foo:=1bad', 'bad-node:foo:=bar', '__ns:=/a//b'])
def test_what_rcl_refuses_is_refused(rule):
    with pytest.raises(ValueError):
        names.parse_remap(rule)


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
