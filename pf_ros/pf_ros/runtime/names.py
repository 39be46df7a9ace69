"""
ROS 2 names: validation, expansion and remapping, as rcl does them (dds and local backends).

Follows the ROS 2 design article "Topic and Service name mapping to DDS" / "Remapping Names"
and rcl's ``rcl_expand_topic_name`` / ``rcl_remap_*``:

- a name is relative (``pf/status``: under the node's namespace), absolute (``/diagnostics``)
  or private (``~`` or ``~/save``: under the node's fully qualified name); ``{node}``, ``{ns}``
  and ``{namespace}`` are substituted;
- a remap rule is ``[node_name:][rostopic://|rosservice://]from:=to``; ``from`` and ``to``
  are expanded with the node's name and namespace, a rule applies to a name when the
  expanded ``from`` equals the expanded name, rules are tried in command-line order and the
  first that matches wins; a rule with a node-name prefix applies to that node only;
- ``__node:=`` (alias ``__name:=``) and ``__ns:=`` rename the node and move its namespace.

What rcl does not implement (wildcards ``*`` / ``**`` in a rule) or refuses (a substitution
in a rule, a relative or trailing-slash ``__ns``, ``~`` alone, a node prefix after the scheme)
is refused with a ``ValueError`` naming the rule, never ignored (checked against a Jazzy rclpy).
"""
from dataclasses import dataclass
import re
from typing import Optional, Sequence

#: one token of a ROS name (a node name, a namespace's or a topic's part), as rcl accepts it
TOKEN = re.compile(r'[A-Za-z_][A-Za-z0-9_]*')
_SUBSTITUTION = re.compile(r'\{([^}]*)\}')
#: a remap rule's node prefix (``learner:``), not a URL scheme's ``rostopic://``
_NODE_PREFIX = re.compile(r'([^:/]+):(?!//)')


@dataclass(frozen=True)
class RemapRule:
    """One ``-r`` rule of the command line."""

    node: Optional[str]   # only for this node name (None: every node)
    kind: str             # 'topic', 'service', 'both', 'node' or 'namespace'
    match: str            # the name to match (unexpanded), '' for node / namespace rules
    replacement: str


def validate_node_name(name: str) -> str:
    """Return a valid node name: a token of letters, digits and underscores, no leading digit."""
    if not TOKEN.fullmatch(name or ''):
        raise ValueError(f'invalid node name {name!r}: letters, digits and underscores, '
                         'not starting with a digit')
    return name


def validate_namespace(namespace: str) -> str:
    """Return an absolute namespace (``/`` or ``/a/b``); a relative one gets a leading ``/``."""
    ns = namespace if namespace.startswith('/') else '/' + namespace
    if ns != '/':
        if ns.endswith('/'):
            ns = ns.rstrip('/')
        for token in ns[1:].split('/'):
            if not TOKEN.fullmatch(token):
                raise ValueError(f'invalid namespace {namespace!r}: token {token!r}')
    return ns


def _check_tokens(fq: str, original: str) -> str:
    if fq == '/':
        raise ValueError(f'invalid name {original!r}: a topic or service name cannot be /')
    if fq.endswith('/') or '//' in fq:
        raise ValueError(f'invalid name {original!r}: empty token')
    for token in fq[1:].split('/'):
        if not TOKEN.fullmatch(token):
            raise ValueError(f'invalid name {original!r}: token {token!r} (letters, digits and '
                             'underscores, not starting with a digit)')
    return fq


def expand(name: str, node_name: str, namespace: str = '/') -> str:
    """Return the fully qualified form of a topic or service name (rcl_expand_topic_name)."""
    if not name:
        raise ValueError('a topic or service name cannot be empty')
    ns = validate_namespace(namespace)
    ns_prefix = '' if ns == '/' else ns
    node_fq = ns_prefix + '/' + node_name

    def substitute(m: 're.Match[str]') -> str:
        key = m.group(1)
        if key == 'node':
            return node_name
        if key in ('ns', 'namespace'):
            return ns_prefix
        raise ValueError(f'invalid name {name!r}: unknown substitution {{{key}}}')

    text = _SUBSTITUTION.sub(substitute, name)
    if '~' in text[1:]:
        raise ValueError(f'invalid name {name!r}: ~ may only start a name')
    if text == '~':
        fq = node_fq
    elif text.startswith('~/'):
        fq = node_fq + text[1:]
    elif text.startswith('~'):
        raise ValueError(f'invalid name {name!r}: ~ must be followed by /')
    elif text.startswith('/'):
        fq = text
    else:
        fq = ns_prefix + '/' + text
    return _check_tokens(fq, name)


def parse_remap(rule: str) -> RemapRule:
    """One ``-r`` argument as rcl reads it; ValueError for what rcl would refuse."""
    lhs, sep, rhs = rule.partition(':=')
    if not sep or not lhs or not rhs:
        raise ValueError(f'remap rule {rule!r}: expected from:=to')
    node: Optional[str] = None
    kind = 'both'
    prefix = _NODE_PREFIX.match(lhs)
    if prefix:
        node, lhs = validate_node_name(prefix.group(1)), lhs[prefix.end():]
    for scheme, k in (('rostopic://', 'topic'), ('rosservice://', 'service')):
        if lhs.startswith(scheme):
            lhs, kind = lhs[len(scheme):], k
            break
    if ':' in lhs:
        raise ValueError(f'remap rule {rule!r}: expected [node:][rostopic://|rosservice://]'
                         'from:=to (a node prefix goes first)')
    if '*' in lhs or '*' in rhs:
        raise ValueError(f'remap rule {rule!r}: wildcards are not supported (rcl does not '
                         'implement them either); give the full name')
    if '{' in lhs + rhs or '}' in lhs + rhs:
        raise ValueError(f'remap rule {rule!r}: substitutions ({{node}}, {{ns}}) are for names '
                         'in code; rcl refuses them in a remap rule')
    if lhs in ('__node', '__name'):
        return RemapRule(node, 'node', '', validate_node_name(rhs))
    if lhs == '__ns':
        if not rhs.startswith('/') or (rhs != '/' and rhs.endswith('/')):
            raise ValueError(f'remap rule {rule!r}: __ns takes an absolute namespace such as '
                             '/robot (no trailing /), as rcl requires')
        return RemapRule(node, 'namespace', '', validate_namespace(rhs))
    if '~' in (lhs, rhs):
        raise ValueError(f'remap rule {rule!r}: ~ alone is the node itself, not a topic or '
                         'service name (~/name is one)')
    if lhs.startswith('__'):
        raise ValueError(f'remap rule {rule!r}: unknown special name {lhs!r} '
                         '(known: __node, __name, __ns)')
    # check both sides now, so that a bad rule stops the node at start-up
    expand(lhs, 'node', '/')
    expand(rhs, 'node', '/')
    return RemapRule(node, kind, lhs, rhs)


def node_name(rules: Sequence[RemapRule], name: str) -> str:
    """Return the node's name after ``__node`` rules (first match wins)."""
    for r in rules:
        if r.kind == 'node' and r.node in (None, name):
            return r.replacement
    return name


def node_namespace(rules: Sequence[RemapRule], name: str, namespace: str) -> str:
    """Return the node's namespace after ``__ns`` rules (``name`` is the node's original name)."""
    for r in rules:
        if r.kind == 'namespace' and r.node in (None, name):
            return r.replacement
    return validate_namespace(namespace)


def resolve(name: str, rules: Sequence[RemapRule], node: str, namespace: str,
            service: bool = False) -> str:
    """Expand ``name`` for the node, then apply the first matching remap rule."""
    fq = expand(name, node, namespace)
    wanted = ('both', 'service') if service else ('both', 'topic')
    for r in rules:
        if r.kind not in wanted or r.node not in (None, node):
            continue
        if expand(r.match, node, namespace) == fq:
            return expand(r.replacement, node, namespace)
    return fq
