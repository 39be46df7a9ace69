"""
The common_interfaces messages the nodes publish, as ROS 2 puts them on DDS.

``std_msgs/msg/Float64MultiArray``, ``sensor_msgs/msg/JointState`` and
``diagnostic_msgs/msg/DiagnosticArray`` (with their nested types), XCDR1, type names
``<pkg>::msg::dds_::<Name>_``. The port carries these messages as plain dicts shaped like the
ROS message (the layout ``rosidl_runtime_py.set_message_fields`` takes); :func:`to_struct` and
:func:`to_dict` convert.

Note: no ``from __future__ import annotations`` here (cyclonedds-python issue 305).
"""
import dataclasses
from dataclasses import dataclass
from typing import Any, Dict, Tuple

import cyclonedds.idl as idl
import cyclonedds.idl.types as types

from pf_ros.runtime.typehash import MESSAGE_HASHES


@dataclass
class Time(idl.IdlStruct, typename='builtin_interfaces::msg::dds_::Time_'):
    """builtin_interfaces/msg/Time."""

    sec: types.int32
    nanosec: types.uint32


@dataclass
class Header(idl.IdlStruct, typename='std_msgs::msg::dds_::Header_'):
    """std_msgs/msg/Header."""

    stamp: Time
    frame_id: str


@dataclass
class MultiArrayDimension(idl.IdlStruct, typename='std_msgs::msg::dds_::MultiArrayDimension_'):
    """std_msgs/msg/MultiArrayDimension."""

    label: str
    size: types.uint32
    stride: types.uint32


@dataclass
class MultiArrayLayout(idl.IdlStruct, typename='std_msgs::msg::dds_::MultiArrayLayout_'):
    """std_msgs/msg/MultiArrayLayout."""

    dim: types.sequence[MultiArrayDimension]
    data_offset: types.uint32


@dataclass
class Float64MultiArray(idl.IdlStruct, typename='std_msgs::msg::dds_::Float64MultiArray_'):
    """std_msgs/msg/Float64MultiArray."""

    layout: MultiArrayLayout
    data: types.sequence[types.float64]


@dataclass
class JointState(idl.IdlStruct, typename='sensor_msgs::msg::dds_::JointState_'):
    """sensor_msgs/msg/JointState."""

    header: Header
    name: types.sequence[str]
    position: types.sequence[types.float64]
    velocity: types.sequence[types.float64]
    effort: types.sequence[types.float64]


@dataclass
class KeyValue(idl.IdlStruct, typename='diagnostic_msgs::msg::dds_::KeyValue_'):
    """diagnostic_msgs/msg/KeyValue."""

    key: str
    value: str


@dataclass
class DiagnosticStatus(idl.IdlStruct, typename='diagnostic_msgs::msg::dds_::DiagnosticStatus_'):
    """diagnostic_msgs/msg/DiagnosticStatus (``level`` is a ROS ``byte``: an octet)."""

    level: types.uint8
    name: str
    message: str
    hardware_id: str
    values: types.sequence[KeyValue]


@dataclass
class DiagnosticArray(idl.IdlStruct, typename='diagnostic_msgs::msg::dds_::DiagnosticArray_'):
    """diagnostic_msgs/msg/DiagnosticArray."""

    header: Header
    status: types.sequence[DiagnosticStatus]


#: ROS type name -> (IdlStruct class, RIHS01 hash)
TYPES: Dict[str, Tuple[type, str]] = {
    name: (cls, MESSAGE_HASHES[name]) for name, cls in (
        ('std_msgs/msg/Float64MultiArray', Float64MultiArray),
        ('sensor_msgs/msg/JointState', JointState),
        ('diagnostic_msgs/msg/DiagnosticArray', DiagnosticArray),
    )}


def _sequence_of(tp: Any) -> Any:
    """Return the element type of a cyclonedds ``sequence[...]`` annotation, else None."""
    for meta in getattr(tp, '__metadata__', ()):
        if isinstance(meta, types.sequence):
            return meta.subtype
    return None


def _is_struct(tp: Any) -> bool:
    return isinstance(tp, type) and issubclass(tp, idl.IdlStruct)


def _nested(cls: type) -> Dict[str, Any]:
    """Field name -> nested IdlStruct class (or a 1-tuple of it for a sequence)."""
    out: Dict[str, Any] = {}
    for f in dataclasses.fields(cls):
        tp = cls.__annotations__[f.name]
        if _is_struct(tp):
            out[f.name] = tp
        elif _is_struct(_sequence_of(tp)):
            out[f.name] = (_sequence_of(tp),)
    return out


def to_struct(cls: type, data: Dict[str, Any]) -> Any:
    """Return a message dict as the IdlStruct ``cls`` (missing fields: zero values, as ROS)."""
    nested = _nested(cls)
    kwargs = {}
    for f in dataclasses.fields(cls):
        value = data.get(f.name)
        sub = nested.get(f.name)
        if isinstance(sub, tuple):
            kwargs[f.name] = [to_struct(sub[0], v) for v in (value or [])]
        elif sub is not None:
            kwargs[f.name] = to_struct(sub, value or {})
        elif value is None:
            tp = cls.__annotations__[f.name]
            kwargs[f.name] = ([] if _sequence_of(tp) is not None else
                              '' if tp is str else 0)
        else:
            kwargs[f.name] = list(value) if isinstance(value, tuple) else value
    return cls(**kwargs)


def to_dict(struct: Any) -> Dict[str, Any]:
    """Return an IdlStruct message as a plain dict."""
    out = {}
    for f in dataclasses.fields(struct):
        value = getattr(struct, f.name)
        if isinstance(value, idl.IdlStruct):
            value = to_dict(value)
        elif isinstance(value, list):
            value = [to_dict(v) if isinstance(v, idl.IdlStruct) else v for v in value]
        out[f.name] = value
    return out
