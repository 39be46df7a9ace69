"""
Declared parameters: their descriptors and ROS 2's strict type and range rules.

A :class:`ParamSpec` is what ``rcl_interfaces/msg/ParameterDescriptor`` says of a parameter
(type from the default, description, range, read-only), plus a list of allowed values that
ROS can only state in ``additional_constraints``. :func:`check` applies the rules rclpy
applies to an override or a ``ros2 param set``: the value's type must be the declared one
(``1`` is not a double, ``[0]`` is not a double array), a number must lie in its range, a
choice must be one of its values. Every refusal is a ``ValueError`` whose text is the reason.
"""
from collections.abc import Sequence
from dataclasses import dataclass
import math
from typing import Any, Optional, Tuple

# rcl_interfaces/msg/ParameterType
NOT_SET, BOOL, INTEGER, DOUBLE, STRING = 0, 1, 2, 3, 4
BYTE_ARRAY, BOOL_ARRAY, INTEGER_ARRAY, DOUBLE_ARRAY, STRING_ARRAY = 5, 6, 7, 8, 9
TYPE_NAMES = {NOT_SET: 'not set', BOOL: 'bool', INTEGER: 'integer', DOUBLE: 'double',
              STRING: 'string', BYTE_ARRAY: 'byte array', BOOL_ARRAY: 'bool array',
              INTEGER_ARRAY: 'integer array', DOUBLE_ARRAY: 'double array',
              STRING_ARRAY: 'string array'}
_SCALAR_OF = {BOOL_ARRAY: BOOL, INTEGER_ARRAY: INTEGER, DOUBLE_ARRAY: DOUBLE,
              STRING_ARRAY: STRING}


@dataclass(frozen=True)
class ParamSpec:
    """
    A parameter's default and descriptor.

    ``low``/``high`` give the range of an integer or double (both ends included);
    ``choices`` the allowed strings; ``read_only`` parameters are fixed after start-up.
    """

    default: Any
    description: str = ''
    read_only: bool = True
    low: Optional[float] = None
    high: Optional[float] = None
    choices: Tuple[str, ...] = ()
    constraints: str = ''

    @property
    def param_type(self) -> int:
        """Return the ROS parameter type of the default."""
        return type_of(self.default)

    def additional_constraints(self) -> str:
        """Return the descriptor's free-text constraints (choices included)."""
        parts = [self.constraints] if self.constraints else []
        if self.choices:
            parts.append('one of: ' + ', '.join(self.choices))
        return '; '.join(parts)


def type_of(value: Any) -> int:
    """Return the ROS parameter type of a Python value (NOT_SET for None or a mixed list)."""
    if value is None:
        return NOT_SET
    if isinstance(value, bool):
        return BOOL
    if isinstance(value, int):
        return INTEGER
    if isinstance(value, float):
        return DOUBLE
    if isinstance(value, str):
        return STRING
    if isinstance(value, (bytes, bytearray)):
        return BYTE_ARRAY
    if isinstance(value, Sequence) or hasattr(value, 'tolist'):
        items = list(value.tolist() if hasattr(value, 'tolist') else value)
        kinds = {type_of(v) for v in items}
        for array, scalar in _SCALAR_OF.items():
            if kinds == {scalar}:
                return array
    return NOT_SET


def check(name: str, value: Any, spec: ParamSpec) -> Any:
    """``value`` if it is a valid value of the parameter, else ValueError with the reason."""
    want = spec.param_type
    got = type_of(value)
    if want in _SCALAR_OF and got == NOT_SET and hasattr(value, '__len__') \
            and not isinstance(value, str) and len(value) == 0:
        got = want  # an empty list fits any array type
    if got != want:
        hint = ''
        if want == DOUBLE and got == INTEGER:
            hint = f' (write {value}.0)'
        elif want == DOUBLE_ARRAY and got == INTEGER_ARRAY:
            hint = ' (write each element with a decimal point, e.g. [0.0, 4.0])'
        raise ValueError(f'parameter {name}: expected a {TYPE_NAMES[want]}, got '
                         f'{TYPE_NAMES[got]} {value!r}{hint}')
    if want in _SCALAR_OF:
        value = list(value.tolist() if hasattr(value, 'tolist') else value)
    if want == DOUBLE and not math.isfinite(value):
        raise ValueError(f'parameter {name}: {value} is not a finite number')
    if want == DOUBLE_ARRAY and not all(math.isfinite(v) for v in value):
        raise ValueError(f'parameter {name}: {value} holds a number that is not finite')
    if want in (INTEGER, DOUBLE):
        if spec.low is not None and value < spec.low or spec.high is not None \
                and value > spec.high:
            raise ValueError(f'parameter {name}: {value} is outside [{spec.low}, {spec.high}]')
    if spec.choices and value not in spec.choices:
        raise ValueError(f'parameter {name}: {value!r} is not one of {list(spec.choices)}')
    return value
