"""
Versioned JSON codec of the suite's messages over ``std_msgs/msg/String``.

``encode(msg)`` gives the String's ``data`` (the schema's current version);
``decode(text, Type)`` reads the current or any earlier version of the schema (upgraded
step by step, see ``schemas.UPGRADES``), validates strictly and raises :class:`MessageError`
with a human-readable reason for anything that is not a well-formed message: not JSON, wrong
schema, unknown or newer version, missing or unknown fields, wrong types, NaN or infinite
numbers, out-of-range values.
"""
import dataclasses
import functools
import json
import math
import typing
from typing import Any, Callable, Dict, Tuple, Type, TypeVar

from pf_msgs_py import schemas
from pf_msgs_py.schemas import SCHEMA_NAMES, SCHEMA_VERSION, SCHEMAS, UPGRADES, VERSIONS

T = TypeVar('T')
MAX_TEXT = 4 * 1024 * 1024
#: Integers travel as ROS int64.
MAX_INT = 2 ** 63 - 1


class MessageError(ValueError):
    """A message failed to decode or validate; ``reason`` is a short machine-usable key."""

    def __init__(self, reason: str, detail: str = ''):
        self.reason = reason
        self.detail = detail
        super().__init__(f'{reason}: {detail}' if detail else reason)


def schema_name(msg_or_type: Any) -> str:
    """Return the schema name (e.g. ``pf_msgs/Query``) of a message or message type."""
    cls = msg_or_type if isinstance(msg_or_type, type) else type(msg_or_type)
    return SCHEMA_NAMES[cls]


def _header(msg: Any) -> Dict[str, Any]:
    name = schema_name(msg)
    return {'schema': name, 'version': VERSIONS[name]}


def to_dict(msg: Any) -> Dict[str, Any]:
    """Return the message as a JSON-ready dict with its ``schema`` and ``version``."""
    return dict(_header(msg), **dataclasses.asdict(msg))


def encode(msg: Any) -> str:
    """Validate ``msg`` and return it as compact JSON text."""
    validate(msg)
    return json.dumps(dict(_header(msg), **_body(msg)), separators=(',', ':'), allow_nan=False)


def _check(value: Any, tp: Any, where: str) -> Any:
    """Check ``value`` against the annotation ``tp``; return it normalised (ints to float)."""
    return _checker(tp)(value, where)


Checker = Callable[[Any, str], Any]


def _check_bool(value: Any, where: str) -> bool:
    if not isinstance(value, bool):
        raise MessageError('wrong_type', f'{where} must be true or false')
    return value


def _check_int(value: Any, where: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        else:
            raise MessageError('wrong_type', f'{where} must be an integer')
    if not -MAX_INT <= value <= MAX_INT:
        raise MessageError('out_of_range', f'{where} must fit in 64 bits')
    return value


def _check_float(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise MessageError('wrong_type', f'{where} must be a number')
    if not math.isfinite(value):
        raise MessageError('not_finite', f'{where} is {value}')
    return float(value)


def _check_str(value: Any, where: str) -> str:
    if not isinstance(value, str):
        raise MessageError('wrong_type', f'{where} must be a string')
    return value


def _plain_ints(value: list) -> bool:
    return all(type(v) is int for v in value) and (
        not value or -MAX_INT <= min(value) and max(value) <= MAX_INT)


def _plain_floats(value: list) -> bool:
    return all(type(v) is float for v in value) and all(map(math.isfinite, value))


#: Lists whose every element is already what its check returns, told in one pass (a policy
#: table is thousands of ints); anything else goes element by element, for the error's index.
_PLAIN = {int: _plain_ints, float: _plain_floats,
          str: lambda value: all(type(v) is str for v in value)}


@functools.lru_cache(maxsize=None)
def _checker(tp: Any) -> Checker:
    """Return the check of annotation ``tp`` (built once per annotation)."""
    origin = typing.get_origin(tp)
    if origin is typing.Union:
        inner = _checker(next(a for a in typing.get_args(tp) if a is not type(None)))
        return lambda value, where: None if value is None else inner(value, where)
    if origin in (list, typing.List):
        (item,) = typing.get_args(tp)
        inner, plain = _checker(item), _PLAIN.get(item)

        def check_list(value: Any, where: str) -> list:
            if not isinstance(value, list):
                raise MessageError('wrong_type', f'{where} must be a list')
            if plain is not None and plain(value):
                return list(value)
            return [inner(v, f'{where}[{i}]') for i, v in enumerate(value)]
        return check_list
    if origin in (dict, typing.Dict):
        inner = _checker(typing.get_args(tp)[1])

        def check_dict(value: Any, where: str) -> dict:
            if not isinstance(value, dict):
                raise MessageError('wrong_type', f'{where} must be an object')
            return {str(k): inner(v, f'{where}.{k}') for k, v in value.items()}
        return check_dict
    scalar = {bool: _check_bool, int: _check_int, float: _check_float, str: _check_str}
    if tp in scalar:
        return scalar[tp]
    raise TypeError(f'unsupported annotation {tp!r}')


def _semantic(msg: Any) -> None:
    """Value checks beyond types, per schema."""
    def nonneg(name: str) -> None:
        v = getattr(msg, name)
        if v is not None and v < 0:
            raise MessageError('out_of_range', f'{name} must be >= 0, got {v}')

    for name in ('policy_id', 'query_id', 'new_policy_id', 'best_policy_id', 'iteration',
                 'open_query_id', 'pending_policy_id', 'last_answer_id',
                 'length', 'n_states', 'n_actions', 'n_queries', 'n_answers', 'request_id'):
        if hasattr(msg, name):
            nonneg(name)
    if isinstance(msg, (schemas.Candidate, schemas.BestPolicy)):
        if msg.kind not in schemas.POLICY_KINDS:
            raise MessageError('bad_value', f'kind must be one of {schemas.POLICY_KINDS}')
        if msg.kind == 'tabular' and (not msg.actions or min(msg.actions) < 0):
            raise MessageError('bad_value', 'a tabular policy needs non-negative actions')
        if msg.kind == 'vector' and not msg.params:
            raise MessageError('bad_value', 'a vector policy needs params')
    if isinstance(msg, schemas.Score) and msg.subject not in schemas.SCORE_SUBJECTS:
        raise MessageError('bad_value', f'subject must be one of {schemas.SCORE_SUBJECTS}')
    if isinstance(msg, schemas.Transitions) and msg.state_features:
        if len(msg.state_features) != msg.n_states:
            raise MessageError('wrong_dimension', 'state_features needs one row per state')
        if len({len(r) for r in msg.state_features}) != 1:
            raise MessageError('wrong_dimension', 'state_features rows differ in length')
    if isinstance(msg, schemas.Demonstration) and not msg.features:
        raise MessageError('bad_value', 'features must not be empty')
    if isinstance(msg, schemas.Demonstration):
        for i, t in enumerate(msg.transitions):
            if len(t) != 3 or min(t) < 0:
                raise MessageError('bad_value', f'transitions[{i}] must be [s, a, s_next] >= 0')
    if isinstance(msg, (schemas.Candidate, schemas.BestPolicy)):
        nonneg('steps')
        if msg.steps and len(msg.actions) % msg.steps:
            raise MessageError('wrong_dimension', f'{len(msg.actions)} actions do not make '
                                                  f'{msg.steps} rows')
    if isinstance(msg, schemas.Status) and msg.progress is not None \
            and not 0.0 <= msg.progress <= 1.0:
        raise MessageError('out_of_range', f'progress must be in [0, 1], got {msg.progress}')
    if isinstance(msg, schemas.Transitions):
        for i, t in enumerate(msg.triplets):
            if len(t) != 3:
                raise MessageError('bad_value', f'triplets[{i}] must be [s, a, s_next]')
            s, a, s2 = t
            if not (0 <= s < msg.n_states and 0 <= s2 < msg.n_states
                    and 0 <= a < msg.n_actions):
                raise MessageError('out_of_range', f'triplets[{i}] = {t} outside the world')
    if isinstance(msg, (schemas.Preference, schemas.Feedback)):
        if msg.winner not in schemas.WINNERS + (schemas.UNDO,):
            raise MessageError('bad_value',
                               f'winner must be one of {schemas.WINNERS + (schemas.UNDO,)}')
    if isinstance(msg, schemas.Preference):
        if msg.source not in schemas.SOURCES:
            raise MessageError('bad_value', f'source must be one of {schemas.SOURCES}')
        nonneg('latency_s')
    if isinstance(msg, schemas.Command) and msg.command not in schemas.COMMANDS:
        raise MessageError('bad_value', f'command must be one of {schemas.COMMANDS}')


def from_dict(data: Dict[str, Any], cls: Type[T]) -> T:
    """
    Build and validate a message of type ``cls`` from a decoded dict.

    Build and validate a message of type ``cls`` from a decoded dict (schema fields optional
    here; use :func:`decode` for wire text).
    """
    hints, fields = _fields_of(cls)
    unknown = sorted(set(data) - set(fields) - {'schema', 'version'})
    if unknown:
        raise MessageError('unknown_field', ', '.join(unknown))
    kwargs = {}
    for name, f in fields.items():
        if name not in data:
            if (f.default is dataclasses.MISSING
                    and f.default_factory is dataclasses.MISSING):
                raise MessageError('missing_field', name)
            continue
        kwargs[name] = _check(data[name], hints[name], name)
    msg = cls(**kwargs)
    _semantic(msg)
    return msg


@functools.lru_cache(maxsize=None)
def _fields_of(cls: type) -> Tuple[Dict[str, Any], Dict[str, dataclasses.Field]]:
    """Return a message type's annotations and fields (read once per type)."""
    return typing.get_type_hints(cls), {f.name: f for f in dataclasses.fields(cls)}


def _body(msg: Any) -> Dict[str, Any]:
    """Return the message's fields, not copied (for reading only: checks, JSON)."""
    return {name: getattr(msg, name) for name in _fields_of(type(msg))[1]}


def validate(msg: Any) -> None:
    """Raise :class:`MessageError` if ``msg`` (a dataclass instance) is not valid."""
    from_dict(_body(msg), type(msg))


def _parse(text: Any) -> Dict[str, Any]:
    if isinstance(text, (bytes, bytearray)):
        try:
            text = text.decode('utf-8')
        except UnicodeDecodeError as exc:
            raise MessageError('not_utf8', str(exc)) from None
    if not isinstance(text, str):
        raise MessageError('wrong_type', 'payload must be text')
    if len(text) > MAX_TEXT:
        raise MessageError('too_large', f'{len(text)} characters')

    def no_constants(name: str) -> None:
        raise MessageError('not_finite', f'JSON constant {name}')

    try:
        data = json.loads(text, parse_constant=no_constants)
    except MessageError:
        raise
    except (ValueError, RecursionError) as exc:
        raise MessageError('not_json', str(exc)[:120]) from None
    if not isinstance(data, dict):
        raise MessageError('not_object', 'a message is a JSON object')
    return data


def decode(text: Any, cls: Type[T]) -> T:
    """Decode wire text as a message of type ``cls``; raise :class:`MessageError` if not."""
    data = _parse(text)
    expected = SCHEMA_NAMES[cls]
    name = data.get('schema')
    if name != expected:
        raise MessageError('wrong_schema', f'expected {expected}, got {name!r}')
    return from_dict(upgrade(data, expected), cls)


def upgrade(data: Dict[str, Any], name: str) -> Dict[str, Any]:
    """Return a decoded body of any supported version of schema ``name`` as its current one."""
    version = data.get('version')
    current = VERSIONS[name]
    if isinstance(version, bool) or not isinstance(version, int) \
            or not SCHEMA_VERSION <= version <= current:
        raise MessageError('wrong_version', f'{name} version {version!r}, supported '
                                            f'{SCHEMA_VERSION}..{current}')
    while version < current:
        step = UPGRADES[(name, version)]  # schemas.py has one per bump (tested)
        try:
            data = step(data)
        except KeyError as exc:
            raise MessageError('unknown_field', f'{exc.args[0]} (new in version '
                                                f'{version + 1} of {name})') from None
        version += 1
    return dict(data, version=current)


def decode_any(text: Any) -> Any:
    """Decode wire text whatever its (known) schema."""
    data = _parse(text)
    cls = SCHEMAS.get(data.get('schema'))
    if cls is None:
        raise MessageError('wrong_schema', f'unknown schema {data.get("schema")!r}')
    return decode(text, cls)
