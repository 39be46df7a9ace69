"""
ROS 2 command line and YAML parameter files, parsed the same way for every backend.

Understood: ``--ros-args`` followed by ``-p name:=value`` / ``--param name:=value``,
``--params-file FILE``, ``-r``/``--remap`` rules (``from:=to``, ``node:from:=to``,
``__node:=NAME``, ``__ns:=/NS``; see ``names.py``), ``--log-level ...`` (ignored), closed by
``--``; outside ``--ros-args``: ``--transport auto|rclpy|dds|local`` (also the env
var ``PF_TRANSPORT``). Values after ``:=`` are YAML, as in ROS (``3`` is an int, ``true`` a
bool, ``[1, 2]`` a list). Parameter files are ``node: {ros__parameters: {...}}``; a key is
a node name as rcl reads it: relative to the root (``learner`` is ``/learner`` only), ``*`` one
name, ``/**`` any namespace (``/**/learner``: every learner), anything else refused; the keys
that match apply in file order, the later winning, as in rclpy. Nested maps flatten to ``a.b``.
"""
from dataclasses import dataclass, field
import os
import re
from typing import Any, Dict, List, Optional, Sequence

import yaml

from pf_ros.runtime.names import parse_remap, RemapRule, TOKEN

TRANSPORTS = ('auto', 'rclpy', 'dds', 'local')
#: ROS arguments with a value that only rcl's logging or security use: kept, not applied here
WITH_VALUE = ('--log-level', '--enclave', '-e', '--log-config-file', '--log-file-name')


@dataclass
class RosArgs:
    """What the command line asks of a node."""

    node_name: Optional[str] = None
    namespace: Optional[str] = None
    params: Dict[str, Any] = field(default_factory=dict)
    params_files: List[str] = field(default_factory=list)
    transport: str = 'auto'
    rest: List[str] = field(default_factory=list)
    ros_args: List[str] = field(default_factory=list)
    remaps: List[RemapRule] = field(default_factory=list)


#: how deep parameter names may nest in a file (a.b.c...)
MAX_DEPTH = 32


def _flatten(prefix: str, data: Dict[str, Any], out: Dict[str, Any], depth: int = 0) -> None:
    if depth > MAX_DEPTH:
        raise ValueError(f'parameter {prefix!r:.80} nests deeper than {MAX_DEPTH} levels')
    for key, value in data.items():
        name = f'{prefix}.{key}' if prefix else str(key)
        if isinstance(value, dict):
            _flatten(name, value, out, depth + 1)
        else:
            out[name] = value


#: a parameter file's node key, as rcl accepts it: names of letters, digits and underscores (not
#: starting with a digit), ``*`` or ``**``, separated by single slashes
_NODE_KEY = re.compile(rf'/?(\*\*?|{TOKEN.pattern})(/(\*\*?|{TOKEN.pattern}))*')


def _key_matches(key: str, node_name: str, namespace: str) -> bool:
    """Whether a parameter file's node key names this node, as rclpy matches it."""
    fq = (namespace.rstrip('/') + '/' + node_name) if namespace != '/' else '/' + node_name
    name = key if key.startswith('/') else '/' + key
    pattern = re.escape(name).replace(r'/\*', r'(/\w+)').replace(r'\*', '*')
    return re.fullmatch(pattern, fq, re.ASCII) is not None


def load_params_file(path: str, node_name: str, namespace: str = '/') -> Dict[str, Any]:
    """Parameters for ``node_name`` from a ROS 2 YAML file (the matching keys in file order)."""
    with open(path, encoding='utf-8') as fh:
        try:
            data = yaml.safe_load(fh) or {}
        except (yaml.YAMLError, UnicodeDecodeError) as exc:
            raise ValueError(f'{path}: not valid YAML: {exc}') from None
        except RecursionError:
            raise ValueError(f'{path}: not a parameter file (nested too deep)') from None
    if not isinstance(data, dict):
        raise ValueError(f'{path}: a parameter file is a mapping of node names')
    out: Dict[str, Any] = {}
    for key, body in data.items():
        if not isinstance(key, str) or not _NODE_KEY.fullmatch(key):
            raise ValueError(f'{path}: {key!r} is not a node name rcl accepts (names of '
                             "letters, digits and '_', '*' or '/**', between single slashes)")
        if not isinstance(body, dict) or 'ros__parameters' not in body:
            raise ValueError(f'{path}: {key!r} has no ros__parameters')
        params = body['ros__parameters'] or {}
        if not isinstance(params, dict):
            raise ValueError(f'{path}: {key!r}: ros__parameters must be a mapping of names, '
                             f'got {type(params).__name__}')
        if _key_matches(key, node_name, namespace):
            try:
                _flatten('', params, out)
            except ValueError as exc:
                raise ValueError(f'{path}: {key!r}: {exc}') from None
    return out


def parse_value(text: str) -> Any:
    """Return a ``-p name:=value`` value, read as YAML like ROS does."""
    try:
        return yaml.safe_load(text)
    except yaml.YAMLError:
        return text


def parse_args(argv: Optional[Sequence[str]]) -> RosArgs:
    """Split ``argv`` (without the program name) into a :class:`RosArgs`."""
    args = list(argv or [])
    out = RosArgs(transport=os.environ.get('PF_TRANSPORT', 'auto') or 'auto')
    i = 0
    in_ros = False
    while i < len(args):
        a = args[i]
        if a == '--ros-args':
            in_ros = True
            out.ros_args.append(a)
        elif in_ros and a == '--':
            in_ros = False
            out.ros_args.append(a)
        elif in_ros and a in ('-p', '--param') and i + 1 < len(args):
            name, sep, value = args[i + 1].partition(':=')
            if not sep:
                raise ValueError(f'-p expects name:=value, got {args[i + 1]!r}')
            out.params[name] = parse_value(value)
            out.ros_args += [a, args[i + 1]]
            i += 1
        elif in_ros and a == '--params-file' and i + 1 < len(args):
            out.params_files.append(args[i + 1])
            out.ros_args += [a, args[i + 1]]
            i += 1
        elif in_ros and a in ('-r', '--remap') and i + 1 < len(args):
            rule = parse_remap(args[i + 1])
            out.remaps.append(rule)
            if rule.kind == 'node' and rule.node is None and out.node_name is None:
                out.node_name = rule.replacement
            elif rule.kind == 'namespace' and rule.node is None and out.namespace is None:
                out.namespace = rule.replacement
            out.ros_args += [a, args[i + 1]]
            i += 1
        elif in_ros and a in WITH_VALUE and i + 1 < len(args):
            out.ros_args += [a, args[i + 1]]
            i += 1
        elif in_ros and a in ('-p', '--param', '--params-file', '-r', '--remap'):
            raise ValueError(f'{a} expects an argument')
        elif in_ros and a.startswith('-'):
            out.ros_args.append(a)  # flags such as --disable-stdout-logs: nothing to do here
        elif in_ros:
            raise ValueError(f'unknown ROS argument {a!r} (a remap needs -r before it)')
        elif a == '--transport' and i + 1 < len(args):
            out.transport = args[i + 1]
            i += 1
        elif a.startswith('--transport='):
            out.transport = a.split('=', 1)[1]
        else:
            out.rest.append(a)
        i += 1
    if out.transport not in TRANSPORTS:
        raise ValueError(f'--transport must be one of {TRANSPORTS}, got {out.transport!r}')
    return out


def resolve_parameters(ros: RosArgs, node_name: str, namespace: str = '/') -> Dict[str, Any]:
    """Return the overrides for a node: parameter files in order, then ``-p`` values."""
    merged: Dict[str, Any] = {}
    for path in ros.params_files:
        merged.update(load_params_file(path, node_name, namespace))
    merged.update(ros.params)
    return merged
